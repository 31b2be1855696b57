"""The ``pmp-pin`` command line, in-process: the run contract and the corpus of bad configs.

Every case of ``tests/bad_configs/`` (see its README) must exit 2 with one line on stderr naming the
case file, the key path and what is wrong, and write nothing. The contract tests run small planar
configs end to end.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import PLANAR_URDF, ROOT, STANDING, one_error_line

import pmp_pin
from pmp_pin import runner
from pmp_pin.cli import main
from pmp_pin.config import load_config

CASES = ROOT / "tests" / "bad_configs"
CASE_FILES = sorted(CASES.glob("[0-9]*_*.yaml"))

METRIC_KEYS = (
    "final_error_m",
    "path_max_deviation_m",
    "com_min_margin_m",
    "rom_min_margin_rad",
    "foot_max_drift_m",
    "reached",
    "wall_time_s",
    "q_peak_nm",
)
ADAPTATION_KEYS = (
    "q_peak_initial_nm",
    "q_peak_adapted_nm",
    "adaptation_steps",
    "cvec_initial",
    "cvec_adapted",
)
TRAJECTORY_KEYS = ("t", "q", "tau", "p_ee", "p_target", "com")
QUIET = ["--no-html", "--no-plots", "--quiet"]

PLANAR = {
    "urdf": str(PLANAR_URDF),
    "end_effector": "hand_tip",
    "task_axes": ["y", "z"],
    "posture": dict(STANDING),
}


def planar_config(tmp_path: Path, name: str = "fast", **sections) -> Path:
    """A short planar reach (0.14 m in 0.3 s) written to ``tmp_path/<name>.yaml``."""
    data = {
        "name": name,
        "robot": PLANAR,
        "support": {"com_interval": [-0.05, 0.25], "com_frame": "pelvis_center"},
        "task": {"offset": [0.1, -0.1], "duration": 0.3},
        **sections,
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def read_case(path: Path) -> dict:
    """The expectations in a case file's header comments."""
    lines = path.read_text().splitlines()
    assert lines and lines[0].startswith("# expect: "), f"{path.name}: first line is '# expect:'"
    key, _, fragment = lines[0][len("# expect: ") :].partition(": ")
    assert key and fragment, f"{path.name}: '# expect: <key.path>: <fragment>'"
    case = {"key": key, "fragments": [fragment], "command": "validate"}
    for line in lines[1:]:
        if line.startswith("# also: "):
            case["fragments"].append(line[len("# also: ") :])
        elif line.startswith("# command: "):
            case["command"] = line[len("# command: ") :].strip()
        elif not line.startswith("#"):
            break
    return case


def test_the_corpus_is_large_and_well_formed():
    assert len(CASE_FILES) >= 35
    numbers = [p.name.split("_")[0] for p in CASE_FILES]
    assert len(set(numbers)) == len(numbers), "case numbers must be unique"
    for path in CASE_FILES:
        case = read_case(path)
        assert case["command"] in ("validate", "run"), path.name
    urdfs = {p.name for p in (CASES / "urdf").glob("*.urdf")}
    assert {"malformed.urdf", "cycle.urdf", "duplicate_link.urdf"} <= urdfs
    assert {"negative_mass.urdf", "inertia_not_pd.urdf"} <= urdfs


@pytest.mark.parametrize("path", CASE_FILES, ids=[p.stem for p in CASE_FILES])
def test_bad_config_gives_one_clear_line(path, tmp_path, capsys, monkeypatch):
    case = read_case(path)
    monkeypatch.chdir(tmp_path)  # a default runs/<name> folder would appear here
    out = tmp_path / "out"
    args = [case["command"], str(path)]
    if case["command"] == "run":
        args += ["--out", str(out), *QUIET]
    assert main(args) == 2
    line = one_error_line(capsys)
    prefix = f"pmp-pin: error: {path}: {case['key']}: "
    assert line.startswith(prefix), f"\n{line}\nshould start with\n{prefix}"
    message = line[len(prefix) :]
    for fragment in case["fragments"]:
        assert fragment in message, f"\n{message}\nshould contain\n{fragment}"
    assert list(tmp_path.iterdir()) == [], "a failed command wrote files"


# Cases caught before planning fail `run` with the same line as `validate`, and leave no folder.
RUN_TOO = [
    "05_top_level_list",
    "07_unknown_task_key",
    "12_empty_robot_section",
    "23_duration_negative",
    "36_unknown_posture_joint",
    "40_unknown_robot",
    "46_urdf_cycle",
    "52_start_outside_support",
    "54_adaptation_unknown_group_joint",
    "91_mesh_parent_escape",
]


@pytest.mark.parametrize("name", RUN_TOO)
def test_run_fails_like_validate_and_writes_nothing(name, tmp_path, capsys):
    path = CASES / f"{name}.yaml"
    assert main(["validate", str(path)]) == 2
    expected = one_error_line(capsys)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), *QUIET]) == 2
    assert one_error_line(capsys) == expected
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- small commands
def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"pmp-pin {pmp_pin.__version__}"


def test_robots_lists_the_humanoids(capsys):
    assert main(["robots"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in lines]
    assert {"talos", "g1", "icub"} <= set(names)
    assert names == sorted(names)
    marks = dict(zip(names, lines, strict=True))
    for name in ("talos", "g1", "icub"):
        assert "humanoid" in marks[name] and "tested here" in marks[name], marks[name]


def test_validate_the_paper_config(capsys):
    assert main(["validate", str(ROOT / "configs" / "paper" / "fig3.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("fig3: ok (planar7: fixed base, nq=7, nv=7, 7 actuated dofs")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        ([], "usage"),
        (["run"], "pmp-pin: error: the following arguments are required: config"),
        (["frobnicate"], "pmp-pin: error: argument COMMAND: invalid choice: 'frobnicate'"),
        (["validate", "no/such/file.yaml"], "pmp-pin: error: no/such/file.yaml: config file"),
    ],
)
def test_usage_errors_exit_2(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err
    if argv:
        assert len(err.splitlines()) == 1


def test_set_overrides_values(tmp_path, capsys):
    path = planar_config(tmp_path)
    args = ["validate", str(path), "--set", "name=renamed", "--set", "task.offset=[0.05, -0.05]"]
    assert main(args) == 0
    assert capsys.readouterr().out.startswith("renamed: ok (planar7")
    config = load_config(path, ["task.duration=0.4", "fields.com={gain: 300}"])
    assert config.spec.task.duration == 0.4
    assert config.spec.task.offset == [0.1, -0.1]  # the rest of task: is kept
    assert config.spec.fields.com.gain == 300.0  # a value is YAML: a mapping works


@pytest.mark.parametrize(
    ("override", "key", "fragment"),
    [
        ("task.duration=-1", "task.duration", "must be > 0 s, got -1"),
        ("task.duration", "--set", "needs key.path=value, got 'task.duration'"),
        ("tsk.duration=1", "tsk", "unknown key 'tsk' (did you mean 'task'?)"),
        ("task.offset=[1,", "task.offset", "value '[1,' is not valid YAML"),
        ("robot.urdf.x=1", "robot.urdf.x", "robot.urdf is not a mapping"),
    ],
)
def test_bad_set_exits_2(override, key, fragment, tmp_path, capsys):
    path = planar_config(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--set", override, *QUIET]) == 2
    line = one_error_line(capsys)
    assert line.startswith(f"pmp-pin: error: {path}: {key}: ")
    assert fragment in line
    assert not out.exists()


# ---------------------------------------------------------------------- runs
@pytest.fixture(scope="module")
def fast_run(tmp_path_factory):
    """One planar run with 2 adaptation steps, figures on, scene off."""
    tmp = tmp_path_factory.mktemp("fast")
    path = planar_config(tmp, adaptation={"steps": 15})
    out = tmp / "out"
    argv = ["run", str(path), "--out", str(out), "--no-html", "--quiet"]
    argv += ["--set", "adaptation.steps=2", "--set", "adaptation.workers=1"]
    code = main(argv)
    return code, out


def test_run_writes_the_contract_files(fast_run):
    code, out = fast_run
    assert code == 0
    assert (out / "metrics.json").is_file()
    assert (out / "trajectory.npz").is_file()
    assert (out / "config.yaml").is_file()
    assert (out / "figures").is_dir()
    assert not (out / "scene.html").exists()  # --no-html
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".")] == []


def test_run_metrics_have_the_contract_keys(fast_run):
    _, out = fast_run
    metrics = json.loads((out / "metrics.json").read_text())
    for key in METRIC_KEYS + ADAPTATION_KEYS:
        assert key in metrics, key
    assert metrics["reached"] is True
    assert metrics["final_error_m"] <= 1e-3
    assert metrics["foot_max_drift_m"] is None  # fixed base: no held feet
    assert metrics["com_min_margin_m"] > 0
    assert 1 <= metrics["adaptation_steps"] <= 2
    assert metrics["cvec_initial"] == [1.0] * 7
    assert len(metrics["cvec_adapted"]) == 7
    assert metrics["q_peak_adapted_nm"] == metrics["q_peak_nm"]
    assert metrics["q_peak_adapted_nm"] <= metrics["q_peak_initial_nm"]
    assert math.isfinite(metrics["wall_time_s"]) and metrics["wall_time_s"] > 0


def test_run_trajectory_has_the_contract_arrays(fast_run):
    _, out = fast_run
    with np.load(out / "trajectory.npz") as npz:
        for key in TRAJECTORY_KEYS:
            assert key in npz, key
        n = len(npz["t"])
        assert npz["q"].shape == (n, 7)
        assert npz["tau"].shape == (n, 7)  # the actuated joints
        assert npz["p_ee"].shape == npz["p_target"].shape == (n, 2)
        assert npz["com"].shape == (n, 3)
        assert np.all(np.diff(npz["t"]) > 0)
        assert np.linalg.norm(npz["p_ee"][-1] - npz["p_target"][-1]) <= 1e-3


def test_run_config_yaml_is_resolved_and_holds_the_overrides(fast_run, capsys):
    _, out = fast_run
    saved = yaml.safe_load((out / "config.yaml").read_text())
    assert saved["adaptation"]["steps"] == 2
    assert saved["fields"]["focal"]["stiffness"] == 2000.0  # defaults are written out
    assert Path(saved["robot"]["urdf"]).is_absolute()
    assert main(["validate", str(out / "config.yaml")]) == 0  # reproducible from anywhere
    capsys.readouterr()


def test_unreachable_target_is_not_an_error(tmp_path, capsys):
    path = planar_config(tmp_path, "far", task={"target": [3.0, 0.0], "duration": 0.3})
    out = tmp_path / "far_out"
    assert main(["run", str(path), "--out", str(out), "--no-html", "--no-plots"]) == 0
    assert capsys.readouterr().err == ""
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["reached"] is False
    assert metrics["final_error_m"] > 1.0
    assert metrics["limiting"] is not None


def test_variants_get_one_folder_each_and_a_summary(tmp_path, capsys):
    variants = [
        {"name": "near", "task": {"offset": [0.05, -0.05]}},
        {"name": "far", "task": {"offset": [0.15, -0.1]}, "compliance": [1, 1, 1, 1, 2, 2, 2]},
    ]
    path = planar_config(tmp_path, "suite", variants=variants)
    out = tmp_path / "suite_out"
    assert main(["run", str(path), "--out", str(out), *QUIET]) == 0
    for name in ("near", "far"):
        for file in ("metrics.json", "trajectory.npz", "config.yaml"):
            assert (out / name / file).is_file(), f"{name}/{file}"
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary) == ["near", "far"]
    table = (out / "summary.md").read_text()
    runs = {name: json.loads((out / name / "metrics.json").read_text()) for name in summary}
    for name, metrics in runs.items():
        # the summary holds each variant's own numbers, and its table shows them
        assert {"final_error_m", "path_max_deviation_m", "q_peak_nm"} <= set(summary[name])
        assert summary[name] == {k: metrics[k] for k in summary[name]}
        row = next(line for line in table.splitlines() if line.startswith(f"| {name} |"))
        assert f"| {1000 * metrics['final_error_m']:.2f} |" in row
        assert f"| {1000 * metrics['path_max_deviation_m']:.2f} |" in row
    near, far = runs["near"], runs["far"]
    assert near["reached"] and near["final_error_m"] <= near["reach_tolerance_m"]
    # a farther target with more compliant arms: another plan, not a copy of the first
    assert far["distance_m"] > near["distance_m"] and far["q_peak_nm"] != near["q_peak_nm"]
    saved = yaml.safe_load((out / "far" / "config.yaml").read_text())
    assert saved["compliance"] == [1, 1, 1, 1, 2, 2, 2]
    assert saved["task"]["duration"] == 0.3  # inherited from the base


def test_internal_error_exits_1_with_one_line(tmp_path, capsys, monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(runner, "run_scenario", boom)
    monkeypatch.delenv("PMP_PIN_DEBUG", raising=False)
    path = planar_config(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), *QUIET]) == 1
    line = one_error_line(capsys)
    assert line == (
        "pmp-pin: internal error: RuntimeError: boom second line "
        "(set PMP_PIN_DEBUG=1 for a traceback)"
    )
    assert not out.exists()


def test_rerun_replaces_the_folder_and_a_failed_run_keeps_it(tmp_path, capsys):
    path = planar_config(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "stale.txt").write_text("from an older run")
    assert main(["run", str(path), "--out", str(out), *QUIET]) == 2  # no run wrote it
    assert (out / "stale.txt").exists()
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(out), "--force", *QUIET]) == 0
    assert not (out / "stale.txt").exists()
    first = (out / "metrics.json").read_text()
    leftovers = [p.name for p in tmp_path.iterdir() if p.name not in ("out", "fast.yaml")]
    assert leftovers == []
    diverging = ["--set", "integrator={method: euler, dt: 0.005}"]
    assert main(["run", str(path), "--out", str(out), *diverging, *QUIET]) == 2
    assert "integration diverged" in one_error_line(capsys)
    assert (out / "metrics.json").read_text() == first  # the old run is untouched
    leftovers = [p.name for p in tmp_path.iterdir() if p.name not in ("out", "fast.yaml")]
    assert leftovers == []


def test_out_that_is_a_file_is_bad_input(tmp_path, capsys):
    path = planar_config(tmp_path)
    out = tmp_path / "taken"
    out.write_text("not a folder")
    assert main(["run", str(path), "--out", str(out), *QUIET]) == 2
    line = one_error_line(capsys)
    assert line == f"pmp-pin: error: --out: {out} exists and is not a folder (use another --out)"
    assert out.read_text() == "not a folder"


def test_a_suite_says_each_variant_as_it_finishes_and_writes_an_index(
    tmp_path, capsys, monkeypatch
):
    variants = [
        {"name": "near", "task": {"offset": [0.05, -0.05]}},
        {"name": "far", "task": {"offset": [0.15, -0.1]}},
    ]
    path = planar_config(tmp_path, "paced", variants=variants)
    printed_before = []
    plan_one = runner.run_scenario

    def planning(scenario, **kwargs):
        printed_before.append(capsys.readouterr().out)  # what the user saw before this variant
        return plan_one(scenario, **kwargs)

    monkeypatch.setattr(runner, "run_scenario", planning)
    out = tmp_path / "paced_out"
    assert main(["run", str(path), "--out", str(out), "--no-plots"]) == 0
    rest = capsys.readouterr().out
    assert printed_before[0] == "" and printed_before[1].startswith("near: reached=True")
    assert rest.startswith("far: reached=") and rest.rstrip().endswith(f"wrote {out}")
    index = (out / "scene.html").read_text()
    assert "<title>paced — pmp_pin</title>" in index
    assert 'href="near/scene.html"' in index and 'href="far/scene.html"' in index
    # pmp-pin view titles the index with the config's name, not the folder's
    assert main(["view", str(out), "--out", str(tmp_path / "again" / "scene.html")]) == 0
    assert "<title>paced — pmp_pin</title>" in (tmp_path / "again" / "scene.html").read_text()


def test_write_run_reports_each_output_it_writes(tmp_path):
    from pmp_pin.output import progress_steps, write_run
    from pmp_pin.runner import run

    variants = [{"name": "a"}, {"name": "b", "task": {"offset": [0.05, -0.05]}}]
    result = run(load_config(planar_config(tmp_path, "told", variants=variants)), progress=False)
    told = []
    write_run(result, tmp_path / "told_out", html=False, progress=lambda n, what: told.append(what))
    assert told == ["a: figures", "b: figures", "comparison figures"]
    assert len(told) == progress_steps(result, html=False)
    assert progress_steps(result) == 6  # figures and a page per variant, and the suite's


def test_a_reach_that_was_only_late_is_limited_by_time_and_settle_lets_it_arrive():
    # Fig. 3 with a soft focal spring (30 N/m) misses the 1 mm tolerance by 43 um: the range walls
    # oppose half of the pull's power there, so they would hold the hand at ~0.55 mm, inside it
    from pmp_pin.cli import run_line
    from pmp_pin.runner import run

    fig3 = ROOT / "configs/paper/fig3.yaml"
    late = run(load_config(fig3, ["adaptation=null", "fields.focal.stiffness=30"]), progress=False)
    m = late.metrics
    assert not m["reached"] and 1.0e-3 < m["final_error_m"] < 1.1e-3
    assert m["limiting"] == "time" and m["com_min_margin_m"] > 0.01
    line = run_line("fig3", m)
    assert "limited by time (the hand was still converging: task.settle: " in line
    settle = m["settle_needed_s"]
    assert 0.01 <= settle <= 0.1  # measured: 0.03
    arrived = run(
        load_config(
            fig3, ["adaptation=null", "fields.focal.stiffness=30", f"task.settle={settle}"]
        ),
        progress=False,
    )
    assert arrived.metrics["reached"]  # the suggestion is enough


def test_run_says_once_that_it_compiles_when_numba_compiles(tmp_path, capsys, monkeypatch):
    from pmp_pin import numba_cache

    plan_one = runner.run_scenario

    def compiling(scenario, **kwargs):
        numba_cache._tell()  # what a kernel missing the cache does (twice: told once)
        numba_cache._tell()
        return plan_one(scenario, **kwargs)

    monkeypatch.setattr(runner, "run_scenario", compiling)
    path = planar_config(tmp_path, "cold")
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-html", "--no-plots"]) == 0
    err = capsys.readouterr().err
    assert err == f"pmp-pin: {numba_cache.COMPILE_NOTICE}\n"
    assert numba_cache._notice[0] is None  # the command removed its callback
    assert main(["run", str(path), "--out", str(tmp_path / "q"), *QUIET]) == 0
    assert capsys.readouterr().err == ""  # --quiet says nothing


def test_commands_pause_the_garbage_collector_only_while_they_start(tmp_path, capsys):
    # cli._StartupGC pauses the cyclic collector for a command's start-up (imports, config) and
    # restores it as it was; in-process it never freezes (gc.freeze would keep the caller's
    # garbage cycles forever). A command that fails before it is set up restores it too.
    import gc

    from pmp_pin import cli

    frozen = gc.get_freeze_count()
    seen = []
    started = cli._StartupGC.started

    def spy(self):
        seen.append(gc.isenabled())
        started(self)

    cfg = planar_config(tmp_path)
    try:
        cli._StartupGC.started = spy
        for enabled in (True, False):
            (gc.enable if enabled else gc.disable)()
            seen.clear()
            assert main(["run", str(cfg), "--out", str(tmp_path / f"out{enabled}"), *QUIET]) == 0
            assert seen[0] is False and gc.isenabled() is enabled  # paused while starting
            assert main(["run", str(tmp_path / "missing.yaml")]) == 2
            assert gc.isenabled() is enabled
    finally:
        cli._StartupGC.started = started
        gc.enable()
    assert gc.get_freeze_count() == frozen
    capsys.readouterr()
