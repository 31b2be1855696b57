"""Hostile input: YAML bombs, runs without end, diverging integrators, models that cannot move or
weigh nothing, and bad arguments to the Python API.

Each refusal is a ``PmpError`` subclass (exit 2 and one line from the CLI) that names the key or the
argument; none is a hang, a ``RecursionError`` or a bare ``ValueError`` from the package's code.
The config-level cases also live in the bad-config corpus (``tests/bad_configs/70-87``).
"""

import ast
import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import PLANAR_URDF, ROOT, STANDING, non_finite_values

import pmp_pin as pp
from pmp_pin import budget
from pmp_pin.cli import main
from pmp_pin.config import (
    MAX_CONFIG_BYTES,
    MAX_YAML_DEPTH,
    MAX_YAML_NODES,
    from_dict,
    load_config,
    read_yaml,
)
from pmp_pin.errors import LimitError
from pmp_pin.kernels import largest_abs
from pmp_pin.output import to_jsonable, write_json

QUIET = ["--no-html", "--no-plots", "--quiet"]
PLANAR = {
    "urdf": str(PLANAR_URDF),
    "end_effector": "hand_tip",
    "task_axes": ["y", "z"],
    "posture": {"ankle": 84, "knee": 15, "hip": -5, "lumbar": -5, "shoulder": -110, "elbow": 80},
}
BASE = {
    "robot": PLANAR,
    "support": {"com_interval": [-0.05, 0.25]},
    "task": {"offset": [0.1, -0.1], "duration": 0.5},
}
BASE_YAML = yaml.safe_dump(BASE, sort_keys=False)


# ---------------------------------------------------------------------- YAML bombs
def _bomb(levels: int = 9, width: int = 9) -> str:
    lines = [f"  a0: &a0 [{', '.join(['x'] * width)}]"]
    for i in range(1, levels):
        lines.append(f"  a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]")
    return "description:\n" + "\n".join(lines) + "\n"


def _alias_tower() -> str:  # few values, but each alias nests the last one 30 levels deeper
    lines = ["  l0: &l0 " + "[" * 30 + "]" * 30]
    for i in range(1, 5):
        lines.append(f"  l{i}: &l{i} " + "[" * 30 + f"*l{i - 1}" + "]" * 30)
    return "description:\n" + "\n".join(lines) + "\n"


# (case, text appended to a valid config, key of the error, fragment of its message)
BOMBS = [
    ("alias_bomb_9x9", _bomb(), "description.a4[1]", "more than 20000 values once its aliases"),
    ("alias_recursive", "description: &r [*r]\n", "description[0]", "a recursive structure"),
    (
        "alias_tower",
        _alias_tower(),
        "description.l3[0][0][0][0]",
        "alias *l2 nests values more than 100",
    ),
    (
        "list_20000_deep",
        "description: " + "[" * 20000 + "]" * 20000 + "\n",
        "description" if yaml.__with_libyaml__ else "description[0][0][0][0][0]",  # where seen
        "nest more than 100 levels deep",
    ),
    (
        "block_list_150_deep",
        "description:\n" + "".join("  " * i + "-\n" for i in range(1, 151)),
        "description[0][0][0][0][0]",
        "nest more than 100 levels deep",
    ),
    (
        "mapping_150_deep",
        "description: " + "{a: " * 150 + "1" + "}" * 150 + "\n",
        "description.a.a.a.a.a",
        "nest more than 100 levels deep",
    ),
    ("integer_5000_digits", "name: " + "9" * 5000 + "\n", "name", "an integer of 5000 characters"),
    ("hex_5000_digits", "name: 0x" + "f" * 5000 + "\n", "name", "an integer of 5002 characters"),
    ("tagged_int_5000", "name: !!int " + "7" * 5000 + "\n", "name", "an integer of 5000 chara"),
    ("sexagesimal_int", "name: " + ":".join(["59"] * 300) + "\n", "name", "an integer of 899 char"),
    ("integer_beyond_float", "name: 1" + "0" * 309 + "\n", "name", "lies beyond the float range"),
    (
        "too_many_values",
        "description: [" + ", ".join(["1"] * 25000) + "]\n",
        "description[19959]",
        "more than 20000 values",
    ),
    ("impossible_date", "description: 2001-13-45\n", "description", "month must be in 1..12"),
    ("file_too_large", "#" * MAX_CONFIG_BYTES + "\n", "<top>", "larger than 256 KiB"),
]


@pytest.fixture(scope="module")
def bomb_results(tmp_path_factory):
    """Every bomb validated in one subprocess (a hang must not hang the suite): name -> stderr."""
    folder = tmp_path_factory.mktemp("bombs")
    for name, extra, _, _ in BOMBS:
        (folder / f"{name}.yaml").write_text(BASE_YAML + extra)
    script = textwrap.dedent(
        f"""
        import contextlib, io, sys, time
        from pmp_pin.cli import main
        for name in {[b[0] for b in BOMBS]!r}:
            print("start", name, flush=True)
            err = io.StringIO()
            start = time.perf_counter()
            with contextlib.redirect_stderr(err):
                code = main(["validate", r"{folder}/" + name + ".yaml"])
            took = time.perf_counter() - start
            print("done", name, code, f"{{took:.3f}}", repr(err.getvalue()), flush=True)
        """
    )
    try:  # generous: each case takes well under a second; the bugs were hangs of minutes
        proc = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, timeout=60, cwd=ROOT
        )
    except subprocess.TimeoutExpired as exc:
        started = [ln for ln in (exc.stdout or b"").decode().splitlines() if ln.startswith("start")]
        pytest.fail(f"validating the bombs hung; last started: {started[-1:]}")
    assert proc.returncode == 0, proc.stderr
    results = {}
    for line in proc.stdout.splitlines():
        if line.startswith("done "):
            _, name, code, took, err = line.split(" ", 4)
            results[name] = (int(code), float(took), ast.literal_eval(err))
    return folder, results


@pytest.mark.parametrize(("name", "extra", "key", "fragment"), BOMBS, ids=[b[0] for b in BOMBS])
def test_a_yaml_bomb_is_refused_at_once_naming_its_key(bomb_results, name, extra, key, fragment):
    folder, results = bomb_results
    code, took, err = results[name]
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err, err
    prefix = f"pmp-pin: error: {folder / name}.yaml: {key}: "
    assert err.startswith(prefix), err[:300]
    assert fragment in err, err[:300]
    assert len(err) < 400  # one readable line, not a dump of the value
    assert took < 20.0, f"{name} took {took:.1f} s"  # a guard against a hang, not a benchmark


@pytest.mark.parametrize(
    "name", ["alias_bomb_9x9", "alias_tower", "mapping_150_deep", "integer_5000_digits"]
)
def test_the_pure_python_parser_gives_the_same_refusals(name, monkeypatch):
    from pmp_pin import config_yaml

    text = BASE_YAML + next(b[1] for b in BOMBS if b[0] == name)
    messages = []
    for fast in (config_yaml._FastLoader, None):  # libyaml when installed, then without it
        monkeypatch.setattr(config_yaml, "_FastLoader", fast)
        with pytest.raises(LimitError) as err:
            read_yaml(text, "x.yaml")
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def test_limits_leave_room_for_every_shipped_config():
    for path in sorted((ROOT / "configs").rglob("*.yaml")):
        text = path.read_text()
        assert len(text.encode()) < MAX_CONFIG_BYTES / 50, path
        load_config(path)  # none near the YAML limits


def test_nesting_at_the_limit_is_read_and_one_more_level_is_not():
    inside = "[" * (MAX_YAML_DEPTH - 1) + "]" * (MAX_YAML_DEPTH - 1)
    assert read_yaml(f"a: {inside}\n", "x")["a"] is not None  # 1 mapping + 99 lists = 100
    with pytest.raises(LimitError, match="100 levels"):
        read_yaml(f"a: [{inside}]\n", "x")


def test_aliases_are_fine_below_the_value_budget():
    # 9 + 81 + 729 + 6561 values (and the keys): an anchor reused is counted once per use
    data = read_yaml(_bomb(levels=4), "x")
    assert len(data["description"]["a3"]) == 9 and data["description"]["a3"][0][0][0][0] == "x"
    with pytest.raises(LimitError, match=f"more than {MAX_YAML_NODES} values"):
        read_yaml(_bomb(levels=5), "x")  # 59049 more


def test_config_data_built_in_code_is_checked_without_recursion():
    deep: list = []
    for _ in range(5000):
        deep = [deep]
    with pytest.raises(LimitError, match="nest more than 100 levels") as err:
        from_dict({**BASE, "description": deep})
    assert err.value.key.startswith("description[0]")
    loop: dict = dict(BASE)
    loop["description"] = loop  # a mapping that contains itself
    with pytest.raises(pp.ConfigError):
        from_dict(loop)
    with pytest.raises(pp.ConfigError, match="integer"):
        from_dict({**BASE, "task": {**BASE["task"], "duration": 10**400}})


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("name=" + "9" * 5000, "an integer of 5000 characters"),
        ("description=" + "[" * 200 + "]" * 200, "nest more than 100 levels deep"),
        ("description=2001-13-45", "month must be in 1..12"),
    ],
)
def test_set_values_are_read_with_the_same_limits(override, fragment, capsys):
    assert main(["validate", str(ROOT / "configs/paper/fig3.yaml"), "--set", override]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err and "internal error" not in err
    assert f": {override.split('=')[0]}: value " in err


# ---------------------------------------------------------------------- runs without end
@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        (["task.duration=1e6"], "task.duration"),
        (["integrator.dt=1e-9"], "integrator.dt"),
        (["task.settle=1e9"], "task.settle"),
        (["task.duration=2000"], "task.duration"),  # 4e5 steps, but 2e5 samples at 10 ms
        (
            ["integrator={method: euler, dt: 1e-4, record_dt: 1e-4}", "task.duration=20"],
            "integrator.record_dt",
        ),
        (["adaptation={steps: 1000}", "integrator={method: euler, dt: 1e-4}"], "adaptation.steps"),
        (["adaptation={steps: 100, dt: 1e-6}"], "adaptation.dt"),
    ],
)
def test_a_run_too_long_is_refused_by_validate_and_run_naming_the_key(
    overrides, key, tmp_path, capsys
):
    config = tmp_path / "long.yaml"
    config.write_text(BASE_YAML)
    sets = [a for o in overrides for a in ("--set", o)]
    assert main(["validate", str(config), *sets]) == 2
    line = capsys.readouterr().err
    assert line.startswith(f"pmp-pin: error: {config}: {key}: ") and line.count("\n") == 1, line
    assert "above the limit of" in line
    assert main(["run", str(config), "--out", str(tmp_path / "out"), *QUIET, *sets]) == 2
    assert capsys.readouterr().err == line  # refused before planning, with the same line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.yaml"]


def test_a_set_key_path_nested_too_deep_is_refused(tmp_path, capsys):
    config = tmp_path / "ok.yaml"
    config.write_text(BASE_YAML)
    assert main(["validate", str(config), "--set", "description" + ".a" * 5000 + "=1"]) == 2
    err = capsys.readouterr().err
    assert f"{config}: description.a.a.a.a.a: mappings and lists nest more than 100" in err


def test_max_steps_raises_the_limit_for_a_run_that_needs_it(tmp_path, capsys):
    config = tmp_path / "long.yaml"
    config.write_text(BASE_YAML)
    long = ["--set", "integrator={method: euler, dt: 1e-7}"]  # ~5e6 steps for the 0.5 s
    assert main(["validate", str(config), *long]) == 2
    assert "--max-steps N" in capsys.readouterr().err
    assert main(["validate", str(config), *long, "--max-steps", "1e7"]) == 0
    assert main(["validate", str(config), "--max-steps", "100"]) == 2  # and lowers it
    assert "above the limit of 1e+02" in capsys.readouterr().err
    assert main(["validate", str(config), "--max-steps", "0.5"]) == 2
    assert "--max-steps" in capsys.readouterr().err
    with pytest.raises(LimitError, match="integration steps"):
        load_config(config, ["integrator.dt=1e-8"])
    assert load_config(config, ["integrator.dt=1e-8"], max_steps=10**8).max_steps == 10**8


def test_the_step_and_sample_estimates_bound_what_a_plan_takes(planar, monkeypatch):
    # relaxation included, the estimate bounds what simulate() takes, and is at most a few steps
    # above it when the relaxation runs its whole flow (a drift tolerance of 0 is never met)
    import importlib

    simulate_module = importlib.import_module("pmp_pin.simulate")  # not the function

    for full in (False, True):
        if full:
            monkeypatch.setattr(simulate_module, "RELAX_TORQUE_SHARE", 0.0)
            monkeypatch.setattr(simulate_module, "RELAX_TORQUE_FLOOR", 0.0)
        for method, dt, record_dt in (("implicit", 5e-3, 1e-2), ("euler", 1e-4, 1e-3)):
            composer = _composer(planar, 0.4)
            integ = pp.Integrator(method, dt)
            traj = pp.simulate(composer, 0.4, integ, settle=0.1, record_dt=record_dt)
            taken = traj.steps + 2 + traj.relaxation.steps  # the step before and after the motion
            estimate = budget.plan_steps(0.4, 0.1, dt)
            assert taken <= estimate, (method, taken, estimate)
            assert not full or estimate <= taken + 3, (method, taken, estimate)
            assert budget.plan_samples(0.4, 0.1, dt, record_dt) == len(traj.t)


def test_simulate_refuses_a_plan_above_its_max_steps(planar):
    composer = _composer(planar, 0.5)
    with pytest.raises(LimitError) as err:
        pp.simulate(composer, 0.5, pp.Integrator("euler", 1e-4), max_steps=1000)
    assert err.value.key == "integrator.dt" and "above the limit of 1e+03" in str(err.value)
    with pytest.raises(LimitError) as err:
        pp.simulate(composer, 1e7)
    assert err.value.key == "duration"
    with pytest.raises(LimitError, match="samples"):
        pp.simulate(composer, 600.0, record_dt=1e-3)  # 1.2e5 steps, each a sample


# ---------------------------------------------------------------------- divergence
def _composer(robot, duration, stiffness=2000.0):
    fields = [
        pp.FocalField(robot, duration, offset=np.array([0.1, -0.1]), stiffness=stiffness),
        pp.RomField(robot),
        pp.ComField(robot, pp.Support.interval(1, -0.05, 0.25)),
    ]
    return pp.Composer(robot, fields, np.ones(robot.nv))


@pytest.fixture(scope="module")
def leaning():
    """The planar body of the paper configs' posture (the corpus' cases): near its CoM wall."""
    return pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", task_axes="yz", posture=PLANAR["posture"])


@pytest.mark.parametrize("dt", [0.001, 0.005, 0.02])
def test_rk4_reports_divergence_like_every_method(leaning, dt):
    robot = leaning
    with pytest.raises(pp.DivergenceError) as err:  # not ZeroDivisionError from a stage
        pp.simulate(_composer(robot, 0.5), 0.5, pp.Integrator("rk4", dt))
    assert err.value.key == "integrator.dt"
    message = str(err.value)
    assert f"rk4, dt = {dt:g} s" in message and "driven by field" in message
    assert "use a smaller integrator.dt" in message


def test_a_divergence_during_the_motion_names_its_step(planar):
    composer = _composer(planar, 0.5)
    with pytest.raises(pp.DivergenceError) as err:
        pp.simulate(composer, 0.5, pp.Integrator("euler", 2e-3), relax_start=False)
    details = err.value.details
    step, steps = details["step"]
    assert 1 <= step <= steps == 250 and details["method"] == "euler" and details["dt"] == 2e-3
    assert f"step {step} of 250 (euler, dt = 0.002 s)" in str(err.value)
    assert math.isclose(details["t"], (step - 1) * 2e-3, abs_tol=1e-12)


def test_an_overflowing_stiffness_is_blamed_on_its_field_at_the_runs_dt(planar):
    with pytest.raises(pp.DivergenceError) as err:
        pp.simulate(_composer(planar, 0.5, stiffness=1e308), 0.5, pp.Integrator("implicit", 5e-3))
    message = str(err.value)
    assert "driven by field 'focal' (its stiffness is not finite)" in message
    assert "(the run's integrator: implicit, dt = 0.005 s)" in message
    assert "relaxing the start posture" in message and "smaller integrator.dt" not in message


def test_a_nan_start_posture_says_so_naming_the_joint(planar):
    q = planar.q0.copy()
    q[planar.model.joints[planar.joint_id("elbow")].idx_q] = np.nan
    with pytest.raises(pp.TaskError, match="q0 is not finite at joint 'elbow'"):
        pp.simulate(_composer(planar, 0.5), 0.5, q0=q)
    with pytest.raises(pp.ModelError, match="start posture is not finite at joint 'elbow'"):
        planar.with_start(q)


def test_kernels_do_not_hide_nan_or_divide_by_zero(planar):
    assert math.isnan(largest_abs(np.array([np.nan, 1.0])))
    assert math.isnan(largest_abs(np.array([1.0, np.nan, 0.5])))
    assert largest_abs(np.array([-3.0, 2.0])) == 3.0
    rom = pp.RomField(planar)
    q = planar.q0.copy()
    q[rom.ranges.idx_q[0]] = rom.ranges.lower[0] - 50.0  # exp((q - mid) / D) underflows to 0
    tau = rom.torque(pp.RobotState(planar).update(q), 0.0)  # no ZeroDivisionError
    assert tau[rom.ranges.idx_v[0]] == np.inf  # pushed back up, infinitely hard


# ---------------------------------------------------------------------- models that cannot move
BAD_URDFS = ROOT / "tests" / "bad_configs" / "urdf"


def test_a_massless_model_is_refused_at_load():
    with pytest.raises(pp.ModelError, match=r"massless\.urdf: the links that move weigh 0 kg"):
        pp.Robot.from_urdf(BAD_URDFS / "massless.urdf", "hand_tip")
    model = pin.buildSampleModelManipulator()
    for i in range(1, model.njoints):
        model.inertias[i] = pin.Inertia.Zero()
    with pytest.raises(pp.ModelError, match="weigh 0 kg"):
        pp.Robot.from_model(model, "effector_body")


def test_a_model_without_actuated_joints_says_exactly_that():
    with pytest.raises(pp.ModelError, match="no actuated joints: every joint is fixed"):
        pp.Robot.from_urdf(BAD_URDFS / "fixed_only.urdf", "hand_tip")
    with pytest.raises(pp.ModelError, match="no actuated joints: only the floating base moves"):
        pp.Robot.from_urdf(BAD_URDFS / "fixed_only.urdf", "hand_tip", floating_base=True)
    joints = list(STANDING)
    with pytest.raises(pp.ModelError, match=f"no actuated joints: locking {', '.join(joints)}"):
        pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", locked_joints=joints)


def test_metrics_json_is_strict_json_even_without_constraints(tmp_path):
    assert to_jsonable({"a": [np.inf, -np.inf, np.nan, np.float32(2.0)]}) == {
        "a": [None, None, None, 2.0]
    }
    write_json(tmp_path / "x.json", {"margin": np.inf})
    assert json.loads((tmp_path / "x.json").read_text()) == {"margin": None}
    # no support: every adaptation step's CoM margin is infinite
    config = tmp_path / "free.yaml"
    config.write_text(
        yaml.safe_dump({**BASE, "support": None, "adaptation": {"steps": 1}}, sort_keys=False)
    )
    assert main(["run", str(config), "--out", str(tmp_path / "out"), *QUIET]) == 0
    path = tmp_path / "out" / "metrics.json"
    assert non_finite_values(path) == []  # what conftest checks of every metrics file at the end
    metrics = json.loads(path.read_text(), parse_constant=_refuse)
    assert metrics["com_min_margin_m"] is None
    assert metrics["adaptation_history"][0]["com_margin"] is None


def _refuse(token):
    raise AssertionError(f"non-finite {token} in JSON")


def test_the_check_of_every_metrics_file_finds_what_the_old_writer_wrote(tmp_path):
    path = tmp_path / "old.json"  # not named metrics.json: the suite's own check would flag it
    path.write_text('{"a": NaN, "b": [1.0, "inf"], "c": {"d": "-inf"}, "e": "reach"}')
    assert sorted(non_finite_values(path)) == [".b[1]", ".c.d", "<NaN token>"]
    path.write_text('{"a": [1.0, null], "e": "reach"}')
    assert non_finite_values(path) == []


# ---------------------------------------------------------------------- the Python API
def _started(planar):
    composer = _composer(planar, 0.5)
    composer.start(planar.q0)
    return composer


NAN = float("nan")
PLANAR_MODEL = pin.buildSampleModelManipulator()
# (what, call(planar), error class, fragment of the message)
API_CASES = [
    (
        "simulate duration -1",
        lambda r: pp.simulate(_composer(r, 0.5), -1),
        pp.TaskError,
        "duration must be > 0 s, got -1",
    ),
    (
        "simulate duration 0",
        lambda r: pp.simulate(_composer(r, 0.5), 0),
        pp.TaskError,
        "duration must be > 0 s",
    ),
    (
        "simulate duration nan",
        lambda r: pp.simulate(_composer(r, 0.5), NAN),
        pp.TaskError,
        "duration must be a finite number",
    ),
    (
        "simulate duration text",
        lambda r: pp.simulate(_composer(r, 0.5), "1"),
        pp.TaskError,
        "duration must be a number [s], got '1'",
    ),
    (
        "simulate q0 nan",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, q0=np.full(r.nq, NAN)),
        pp.TaskError,
        "q0 is not finite at joint 'ankle'",
    ),
    (
        "simulate q0 short",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, q0=np.zeros(3)),
        pp.TaskError,
        "q0 must have shape (7,)",
    ),
    (
        "simulate settle -1",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, settle=-1),
        pp.TaskError,
        "settle must be >= 0 s",
    ),
    (
        "simulate t0 inf",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, t0=np.inf),
        pp.TaskError,
        "t0 must be a finite number",
    ),
    (
        "simulate record_dt 0",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, record_dt=0),
        pp.TaskError,
        "record_dt must be > 0 s",
    ),
    (
        "simulate integrator name",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, "rk4"),
        pp.TaskError,
        "integrator must be a pmp_pin.Integrator",
    ),
    (
        "simulate no composer",
        lambda r: pp.simulate(None, 0.5),
        pp.TaskError,
        "composer must be a pmp_pin.Composer",
    ),
    (
        "simulate relaxed",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, relaxed=5),
        pp.TaskError,
        "relaxed must be the relaxation",
    ),
    (
        "simulate relax_compliance",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, relax_compliance=np.ones(3)),
        pp.ModelError,
        "relax_compliance must have shape (7,)",
    ),
    (
        "simulate max_steps",
        lambda r: pp.simulate(_composer(r, 0.5), 0.5, max_steps=0),
        LimitError,
        "whole number of steps",
    ),
    (
        "Integrator dt -1",
        lambda r: pp.Integrator("euler", -1),
        pp.ConfigError,
        "integrator dt must be > 0 s",
    ),
    (
        "Integrator dt text",
        lambda r: pp.Integrator("euler", "x"),
        pp.ConfigError,
        "integrator dt must be a number",
    ),
    (
        "Integrator method",
        lambda r: pp.Integrator("rk45"),
        pp.ConfigError,
        "unknown integrator 'rk45' (did you mean 'rk4'?)",
    ),
    (
        "Integrator method number",
        lambda r: pp.Integrator(5),
        pp.ConfigError,
        "unknown integrator 5",
    ),
    (
        "MovingTarget duration 0",
        lambda r: pp.MovingTarget(np.zeros(2), np.ones(2), 0.0, 0.0),
        pp.TaskError,
        "duration must be > 0 s",
    ),
    (
        "MovingTarget shapes",
        lambda r: pp.MovingTarget(np.zeros(2), np.ones(3), 0.0, 1.0),
        pp.TaskError,
        "moving target goal must be 2 numbers",
    ),
    (
        "MovingTarget nan",
        lambda r: pp.MovingTarget(np.zeros(2), np.full(2, NAN), 0.0, 1.0),
        pp.TaskError,
        "must be finite",
    ),
    (
        "FocalField duration text",
        lambda r: pp.FocalField(r, "a", offset=np.zeros(2)),
        pp.ModelError,
        "duration must be a number",
    ),
    (
        "FocalField offset nan",
        lambda r: pp.FocalField(r, 1, offset=np.full(2, NAN)),
        pp.ModelError,
        "must be finite",
    ),
    (
        "FocalField offset length",
        lambda r: pp.FocalField(r, 1, offset=np.zeros(3)),
        pp.ModelError,
        "must be 2 numbers",
    ),
    (
        "FocalField stiffness inf",
        lambda r: pp.FocalField(r, 1, offset=np.zeros(2), stiffness=np.inf),
        pp.ModelError,
        "focal stiffness must be a finite number",
    ),
    (
        "FocalField unknown frame",
        lambda r: pp.FocalField(r, 1, offset=np.zeros(2), frame="hnad"),
        pp.ModelError,
        "unknown frame 'hnad'",
    ),
    (
        "FocalField axes",
        lambda r: pp.FocalField(r, 1, offset=np.zeros(2), axes=(5, 6)),
        pp.ModelError,
        "distinct world axes",
    ),
    (
        "FocalField segments and offset",
        lambda r: pp.FocalField(
            r, None, offset=np.zeros(2), segments=[pp.Segment(1.0, offset=np.zeros(2))]
        ),
        pp.ModelError,
        "give segments alone",
    ),
    (
        "FocalField segment length",
        lambda r: pp.FocalField(r, None, segments=[pp.Segment(1.0, offset=np.zeros(3))]),
        pp.ModelError,
        "segment 0 (one value per task axis) must be 2 numbers",
    ),
    (
        "Segment without goal",
        lambda r: pp.Segment(1.0),
        pp.TaskError,
        "exactly one of goal (absolute target) and offset",
    ),
    (
        "Segment duration 0",
        lambda r: pp.Segment(0.0, offset=np.zeros(2)),
        pp.TaskError,
        "segment duration must be > 0 s",
    ),
    (
        "Segment hold negative",
        lambda r: pp.Segment(1.0, offset=np.zeros(2), hold=-1.0),
        pp.TaskError,
        "segment hold must be >= 0 s",
    ),
    (
        "SequenceTarget no segments",
        lambda r: pp.SequenceTarget.build(np.zeros(2), [], 0.0),
        pp.TaskError,
        "a sequence needs at least one segment",
    ),
    (
        "SequenceTarget shapes",
        lambda r: pp.SequenceTarget.build(np.zeros(2), [pp.Segment(1.0, goal=np.ones(3))], 0.0),
        pp.TaskError,
        "segment 0 has 3 values, the start 2",
    ),
    (
        "GazeField zero axis",
        lambda r: pp.GazeField(r, frame="trunk", axis=[0, 0, 0], point=[1, 0, 1]),
        pp.ModelError,
        "gaze axis must not be zero",
    ),
    (
        "GazeField no point",
        lambda r: pp.GazeField(r, frame="trunk"),
        pp.ModelError,
        "give exactly one of point (a world point) and follow",
    ),
    (
        "GazeField unknown frame",
        lambda r: pp.GazeField(r, frame="head", point=[1, 0, 1]),
        pp.ModelError,
        "unknown frame 'head'",
    ),
    (
        "GazeField joints text",
        lambda r: pp.GazeField(r, frame="trunk", point=[1, 0, 1], joints="elbow"),
        pp.ModelError,
        "gaze joints must be a list of joint names, got 'elbow'",
    ),
    (
        "RomField gain inf",
        lambda r: pp.RomField(r, gain=np.inf),
        pp.ModelError,
        "rom gain must be a finite number",
    ),
    (
        "RomField joints text",
        lambda r: pp.RomField(r, joints="elbow"),
        pp.ModelError,
        "joints must be a list of names, got 'elbow'",
    ),
    (
        "ComField no support",
        lambda r: pp.ComField(r, None),
        pp.ModelError,
        "support must be a pmp_pin.Support",
    ),
    (
        "ComField gain text",
        lambda r: pp.ComField(r, pp.Support.interval(1, 0, 1), gain="a"),
        pp.ModelError,
        "com gain must be a number",
    ),
    (
        "FootAnchorField frames text",
        lambda r: pp.FootAnchorField(r, "hand_tip"),
        pp.ModelError,
        "must be a list of names",
    ),
    (
        "FootAnchorField frame",
        lambda r: pp.FootAnchorField(r, ["sole"]),
        pp.ModelError,
        "unknown frame 'sole'",
    ),
    (
        "Support.interval axis",
        lambda r: pp.Support.interval(7, 0, 1),
        pp.ModelError,
        "support axis must be a world axis",
    ),
    (
        "Support.interval text",
        lambda r: pp.Support.interval(1, "a", 1),
        pp.ModelError,
        "lower end must be a number",
    ),
    (
        "Support.polygon text",
        lambda r: pp.Support.polygon("abc"),
        pp.ModelError,
        "points must be [x, y] numbers",
    ),
    (
        "Support.polygon axes",
        lambda r: pp.Support.polygon([[0, 0], [1, 0], [0, 1]], axes=(0, 7)),
        pp.ModelError,
        "two distinct world axes",
    ),
    (
        "Composer compliance length",
        lambda r: pp.Composer(r, [], np.ones(3)),
        pp.ModelError,
        "compliance must have shape (7,)",
    ),
    (
        "Composer compliance nan",
        lambda r: pp.Composer(r, [], np.full(7, NAN)),
        pp.ModelError,
        "must be finite and >= 0",
    ),
    (
        "Composer fields",
        lambda r: pp.Composer(r, None, np.ones(7)),
        pp.ModelError,
        "fields must be a list of pmp_pin.Field",
    ),
    (
        "Composer field name",
        lambda r: _composer(r, 0.5).field("fcoal"),
        pp.ModelError,
        "no field 'fcoal' (did you mean 'focal'",
    ),
    (
        "Composer start nan",
        lambda r: _composer(r, 0.5).start(np.full(7, NAN)),
        pp.TaskError,
        "q is not finite at joint 'ankle'",
    ),
    (
        "Composer start short",
        lambda r: _composer(r, 0.5).start(np.zeros(3)),
        pp.TaskError,
        "q must have shape (7,)",
    ),
    (
        "Composer before start",
        lambda r: _composer(r, 0.5).linearize(0.0),
        pp.TaskError,
        "has not started",
    ),
    (
        "Composer state short",
        lambda r: _started(r).state.update(np.zeros(3)),
        pp.ModelError,
        "configuration must be 7 numbers",
    ),
    (
        "compliance_vector text",
        lambda r: pp.compliance_vector(r, "abc"),
        pp.ModelError,
        "compliance must be numbers",
    ),
    (
        "compliance_vector value",
        lambda r: pp.compliance_vector(r, {"elbow": "x"}),
        pp.ModelError,
        "compliance of 'elbow' must be a number",
    ),
    (
        "compliance_vector base",
        lambda r: pp.compliance_vector(r, None, base=[1, 2]),
        pp.ModelError,
        "base compliance needs one value or 6",
    ),
    ("joint_ranges text", lambda r: pp.joint_ranges(r, "elbow"), pp.ModelError, "unknown joint"),
    (
        "Robot urdf None",
        lambda r: pp.Robot.from_urdf(None, "hand_tip"),
        pp.ModelError,
        "urdf must be a file path",
    ),
    (
        "Robot package_dirs",
        lambda r: pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", package_dirs=5),
        pp.ModelError,
        "package_dirs must be a list of folders",
    ),
    (
        "Robot task_axes",
        lambda r: pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", task_axes=5),
        pp.ModelError,
        "task axes must be letters",
    ),
    (
        "Robot posture text",
        lambda r: pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", posture={"elbow": "x"}),
        pp.ModelError,
        "posture of joint 'elbow' must be a number",
    ),
    (
        "Robot posture list",
        lambda r: pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", posture=[1]),
        pp.ModelError,
        "posture must map joint names",
    ),
    (
        "Robot locked text",
        lambda r: pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", locked_joints="elbow"),
        pp.ModelError,
        "locked_joints must be a list of joint names",
    ),
    (
        "Robot example name",
        lambda r: pp.Robot.from_example_robot_data(5, "x"),
        pp.ModelError,
        "model name must be a string",
    ),
    (
        "Robot from_model",
        lambda r: pp.Robot.from_model(None, "x"),
        pp.ModelError,
        "model must be a pinocchio.Model",
    ),
    (
        "Robot reference nan",
        lambda r: pp.Robot.from_model(
            PLANAR_MODEL, "effector_body", q_reference=np.full(PLANAR_MODEL.nq, NAN)
        ),
        pp.ModelError,
        "reference posture is not finite at joint",
    ),
    ("Robot load text", lambda r: r.with_load("a"), pp.ModelError, "load must be a finite mass"),
    ("Robot start text", lambda r: r.with_start("abc"), pp.ModelError, "must be 7 numbers"),
    (
        "Robot geometry",
        lambda r: r.geometry("visuals"),
        pp.ModelError,
        "geometry kind must be 'visual' or 'collision'",
    ),
    (
        "RobotState robot",
        lambda r: pp.RobotState(None),
        pp.ModelError,
        "robot must be a pmp_pin.Robot",
    ),
    (
        "RobotState frame id",
        lambda r: pp.RobotState(r).frame_placement(99999),
        pp.ModelError,
        "frame id must be an int",
    ),
    (
        "load_config path",
        lambda r: pp.load_config(None),
        pp.ConfigError,
        "the config path must be a file path",
    ),
    (
        "load_config overrides",
        lambda r: pp.load_config(ROOT / "configs/paper/fig3.yaml", 5),
        pp.ConfigError,
        "overrides must be a list",
    ),
    (
        "run a path",
        lambda r: pp.run("configs/paper/fig3.yaml"),
        pp.ConfigError,
        "run needs a Config",
    ),
    (
        "reach_metrics",
        lambda r: pp.reach_metrics(None, pp.joint_ranges(r)),
        pp.TaskError,
        "reach_metrics needs a Trajectory",
    ),
    (
        "sweep config",
        lambda r: pp.sweep(None),
        pp.ConfigError,
        "the config path must be a file path, got None",
    ),
    (
        "torque_profile composer",
        lambda r: pp.torque_profile(None, None),
        pp.TaskError,
        "torque_profile needs the Composer that planned the motion, got NoneType",
    ),
    (
        "torque_profile trajectory",
        lambda r: pp.torque_profile(_composer(r, 0.5), "trajectory"),
        pp.TaskError,
        "torque_profile needs a Trajectory (simulate()), got str without t, q, v, a",
    ),
    (
        "OrientationField rpy_deg",
        lambda r: pp.OrientationField(r, 1.0, rpy_deg=[0.0, 0.0]),
        pp.ModelError,
        "rpy_deg must be 3 numbers",
    ),
    (
        "OrientationField stiffness",
        lambda r: pp.OrientationField(r, 1.0, rpy_deg=[0.0, 0.0, 10.0], stiffness=-1),
        pp.ModelError,
        "orientation stiffness must be > 0 N m/rad, got -1",
    ),
    (
        "SceneData.from_trajectory",
        lambda r: pp.SceneData.from_trajectory(None, "yz"),
        pp.PmpError,
        "SceneData.from_trajectory needs a Trajectory (simulate()), got NoneType without t, q",
    ),
]


@pytest.mark.parametrize(
    ("what", "call", "error", "fragment"), API_CASES, ids=[c[0] for c in API_CASES]
)
def test_the_python_api_refuses_bad_arguments_with_a_pmp_error(planar, what, call, error, fragment):
    with pytest.raises(pp.PmpError) as err:
        call(planar)
    assert isinstance(err.value, error), f"{type(err.value).__name__}: {err.value}"
    assert fragment in str(err.value)


def test_every_public_callable_of_the_api_is_covered():
    covered = " ".join(c[0] for c in API_CASES)
    skip = {"Config", "Field", "RunResult", "TorqueProfile", "Trajectory", "__version__"}  # data
    public = [n for n in pp.__all__ if n not in skip and not n.endswith("Error")]
    missing = [n for n in public if n not in covered.replace("Robot.", "Robot ")]
    assert not missing, f"no bad-argument case for {missing}"


# ---------------------------------------------------------------------- docs/robustness.md
def _robustness_tool():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_robustness", ROOT / "tools/make_robustness.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool


def test_docs_robustness_is_up_to_date(capsys):
    assert _robustness_tool().main(["--check"]) == 0, capsys.readouterr().out


def test_the_robustness_check_fails_on_a_stale_page_and_lists_new_cases(tmp_path, monkeypatch):
    tool = _robustness_tool()
    page = tmp_path / "robustness.md"
    page.write_text(tool.PAGE.read_text().replace(f"{budget.MAX_STEPS:,}", "1,000,000", 1))
    monkeypatch.setattr(tool, "PAGE", page)
    assert tool.main(["--check"]) == 1  # a limit copied by hand and then changed: stale
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    (corpus / "99_later_case.yaml").write_text(
        "# expect: task.duration: must be > 0 s, got -3\n"
        + yaml.safe_dump({**BASE, "task": {"offset": [0.1, -0.1], "duration": -3}})
    )
    monkeypatch.setattr(tool, "CORPUS", corpus)
    block = tool.refused_block()  # a case added later appears with the line it really gives
    assert "| `99_later_case.yaml` | `task.duration` | must be > 0 s, got -3 |" in block
