"""README.md's measured numbers are rendered from generated JSON (tools/make_readme.py)."""

import importlib.util
import sys

from conftest import ROOT


def readme_tool():
    spec = importlib.util.spec_from_file_location("make_readme", ROOT / "tools/make_readme.py")
    tool = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("make_readme", tool)
    spec.loader.exec_module(tool)
    return tool


def test_the_readme_numbers_are_those_of_the_generated_data(capsys):
    # A hand edit of a number between markers, or a results.json / results page regenerated
    # without running tools/make_readme.py, fails here.
    assert readme_tool().main(["--check"]) == 0, capsys.readouterr().err


def test_a_number_edited_by_hand_makes_the_readme_stale(tmp_path, capsys):
    tool = readme_tool()
    text = (ROOT / "README.md").read_text()
    begin = text.index("<!-- begin:browser-tolerance -->")
    edited = text[:begin] + text[begin:].replace("1e-06", "1.1e-07", 1)
    readme = tmp_path / "README.md"
    readme.write_text(edited)
    assert tool.main(["--check", "--readme", str(readme)]) == 1
    assert readme.read_text() == edited  # --check writes nothing
    assert tool.main(["--readme", str(readme)]) == 0 and readme.read_text() == text
    readme.write_text(text.replace("<!-- end:speed -->", ""))  # a block lost: not silently skipped
    assert tool.main(["--check", "--readme", str(readme)]) == 1
    assert "no block speed" in capsys.readouterr().err


def test_blocks_render_the_benchmark_keys_and_na_for_missing_ones():
    tool = readme_tool()
    bench = {
        "planar": {
            "fast": {"seconds": 0.0047, "ratio_to_floor": 2.94},
            "speedup_vs_reference": 26.2,
        },
        "adaptation": {"all_cores": {"seconds": 0.2, "steps": 7, "evaluations": 41}},
        "pink": {"pink_1ms": {"seconds": 0.39, "feet_drift_mm": 0.021}},
        "viewer": {"fig3": {"motion_s": 1.0, "frames": 51, "page_mb": 0.8977, "export_s": 0.024}},
    }
    results = {
        "paper": {"fig3_reduction_pct": 66.9},
        "figures": {
            "fig3": {"fig3": {"reduction_pct": 70.1}},
            "fig4": {"a": {"reduction_pct": 32.3}, "b": {"reduction_pct": 77.7}},
            "fig5": {"c": {"reduction_pct": 40.0}},
        },
    }
    s = tool.Sources(bench, results, 1e-6)
    speed = tool.speed(s)
    assert "| 4.7 ms | 26× faster" in speed and "2.9× the Pinocchio kernel floor" in speed
    assert "(7 steps, 41 plans) | 200 ms |" in speed  # the steps the descent took, not 15
    assert "at 1 ms 390 ms (feet drift 0.02 mm)" in speed
    assert "at our 5 ms step n/a (feet drift n/a)" in speed  # not measured: said so
    assert "1.0 s, 51 frames | 0.90 MB / n/a | 24 ms |" in tool.viewer(s)
    assert tool.fig3(s) == "the adaptation lowers Q_peak by 70 % (paper −67 %)"
    assert tool.variants(s) == "drops by 32 % or more"
    results["figures"]["fig6"] = {"d": {"reduction_pct": None}}  # a variant not adapted
    assert tool.variants(s) == "drops by n/a"
    empty = tool.Sources(None, None, None)
    for block in tool.BLOCKS.values():
        assert "n/a" in block(empty)


def test_the_performance_page_is_the_rendering_of_the_benchmark_results(capsys):
    # docs/performance.md is rendered from benchmarks/results.json; a hand edit of the page, or a
    # change of its rendering committed without `run_benchmarks.py --render`, fails here.
    spec = importlib.util.spec_from_file_location(
        "run_benchmarks", ROOT / "benchmarks/run_benchmarks.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["--check"]) == 0, capsys.readouterr().out
