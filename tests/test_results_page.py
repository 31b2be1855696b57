"""docs/results.md states what MuJoCo did with Fig. 3's plans, from docs/execution.json."""

import importlib.util
import sys

from conftest import ROOT


def results_tool():
    spec = importlib.util.spec_from_file_location("make_results", ROOT / "tools/make_results.py")
    tool = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("make_results", tool)  # its dataclasses look their module up
    spec.loader.exec_module(tool)
    return tool


def test_results_page_reads_the_free_foot_execution_and_feasibility_of_fig3():
    # The execution numbers are tools/make_execution.py's; make_results.py reads them. A page
    # written before the executions were regenerated (or a hand edit) fails here.
    tool = results_tool()
    rows = tool.load_execution()
    sentence = tool.free_foot_execution(rows)
    page = (ROOT / "docs" / "results.md").read_text()
    assert sentence is not None and sentence in page
    uniform, adapted = rows["fig3 fig3: uniform Cvec"], rows["fig3 fig3: adapted Cvec"]
    assert uniform["fell"] and not adapted["fell"]  # measured: the uniform plan tips the foot
    assert "**tips over**" in sentence and "stays up" in sentence
    # the ZMP margins the page gives (from its own run) are those of the executed plans
    for row in (uniform, adapted):
        assert f"{1000 * row['zmp_min_margin_m']:+.1f} mm" in page
    assert uniform["zmp_min_margin_m"] < 0 < adapted["zmp_min_margin_m"]
