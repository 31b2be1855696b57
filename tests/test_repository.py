"""The repository's own contract: lint clean, README commands are the ones CI runs."""

import re
import subprocess
import sys

import pytest
from conftest import ROOT


@pytest.mark.parametrize("args", [["check", "."], ["format", "--check", "."]])
def test_ruff_is_clean(args):
    result = subprocess.run(
        [sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_mypy_is_clean():
    # The package ships py.typed: its annotations must hold ([tool.mypy] in pyproject.toml).
    result = subprocess.run(
        [sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_readme_quick_start_has_the_two_commands_ci_reads():
    readme = (ROOT / "README.md").read_text()
    for marker in ("quickstart:main", "quickstart:test"):
        block = re.search(rf"<!-- {marker} -->\s*```bash\n(.+?)\n```", readme)
        assert block, marker
        assert "pip install" in block.group(1) and block.group(1).count("\n") == 0
    assert "quickstart:test" in (ROOT / ".ci" / "run").read_text()


def _make_results():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_results", ROOT / "tools" / "make_results.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_results"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_the_results_page_is_up_to_date():
    """docs/results.md is what tools/make_results.py computes from these sources.

    Its ``--check`` runs the four figure configs and the closest-to-paper scenario (no figures),
    reads the committed sweep tables and compares the page it would write with the committed one
    (~10 s): numbers and verdicts, not the provenance lines (digest, date, run times).
    """
    result = subprocess.run(
        [sys.executable, "tools/make_results.py", "--check"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr


def test_the_page_check_tells_a_changed_number_from_another_cpus_rounding():
    mr = _make_results()
    page = (ROOT / "docs" / "results.md").read_text()
    assert "| 208.1 -> 62.3 |" in page
    assert mr.compare_pages(page, page) == []
    assert mr.compare_pages(page, page.replace("| 208.1 -> 62.3 |", "| 208.1 -> 62.4 |")) == []
    assert mr.compare_pages(page, page.replace("| 208.1 -> 62.3 |", "| 208.1 -> 64.3 |"))
    assert mr.compare_pages(page, page.replace("**NOT reproduced**", "reproduced", 1))
    stale = page.replace(mr.DIGEST_LINE.format(mr.sources_digest()), "- sources: digest `0`")
    assert mr.compare_pages(page, stale) == []  # the environment is not compared
    assert re.search(r"- sources: digest `[0-9a-f]{16}`", page)  # provenance: which sources
