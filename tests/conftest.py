"""Shared fixtures: the paper's planar body and floating-base humanoids."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pmp_pin as pp

ROOT = Path(__file__).resolve().parents[1]
PLANAR_URDF = ROOT / "urdf" / "planar7.urdf"
JOINTS = ("ankle", "knee", "hip", "lumbar", "shoulder", "elbow", "wrist")
# The natural standing posture of the paper configs (configs/paper/*.yaml): upright, arm forward.
STANDING = {
    "ankle": 86,
    "knee": 15,
    "hip": -5,
    "lumbar": -5,
    "shoulder": -130,
    "elbow": 110,
    "wrist": 0,
}
SUPPORT = (-0.05, 0.25)
TALOS_LOCKED = ["gripper_left_joint", "gripper_right_joint", "head_1_joint", "head_2_joint"]
TALOS_ROBOT = {  # a config's robot: section for Talos, grippers and head locked
    "example_robot_data": "talos",
    "end_effector": "gripper_right_base_link",
    "locked_joints": TALOS_LOCKED,
}


@pytest.fixture(scope="session")
def planar():
    return pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", task_axes="yz", posture=STANDING)


@pytest.fixture(scope="session")
def humanoid():
    """Pinocchio's sample humanoid: a free-flyer root and 28 revolute joints with limits."""
    model = pin.buildSampleModelHumanoid()
    q = pin.neutral(model)
    q[2] = 1.0
    return pp.Robot.from_model(model, "rarm_effector_body", q_reference=q, name="sample_humanoid")


@pytest.fixture(scope="session")
def talos():
    return pp.Robot.from_example_robot_data(
        "talos",
        TALOS_ROBOT["end_effector"],
        locked_joints=TALOS_LOCKED,
    )


def random_q(robot, rng, inside=0.9):
    """A random configuration with the limited joints inside ``inside`` of their range."""
    model = robot.model
    q = robot.q0.copy()
    ranges = pp.joint_ranges(robot)
    mid = 0.5 * (ranges.lower + ranges.upper)
    half = 0.5 * inside * ranges.width
    q[ranges.idx_q] = mid + half * rng.uniform(-1, 1, len(mid))
    if robot.floating_base:
        dq = np.zeros(model.nv)
        dq[:6] = rng.normal(scale=0.1, size=6)
        q = pin.integrate(model, q, dq)
    return q


def non_finite_values(path: Path) -> list[str]:
    """Where a JSON file holds NaN or an infinity (as a JSON token or as the strings the writer
    once used), as key paths; ``["<not JSON: ...>"]`` when it does not parse."""
    import json

    found: list[str] = []

    def token(name):
        found.append(f"<{name} token>")
        return 0.0

    try:
        data = json.loads(path.read_text(), parse_constant=token)
    except ValueError as exc:
        return [f"<not JSON: {exc}>"]
    todo = [(data, "")]
    while todo:
        value, where = todo.pop()
        if isinstance(value, dict):
            todo.extend((v, f"{where}.{k}") for k, v in value.items())
        elif isinstance(value, list):
            todo.extend((v, f"{where}[{i}]") for i, v in enumerate(value))
        elif isinstance(value, str) and value.strip().lower() in ("nan", "inf", "-inf", "infinity"):
            found.append(where or "<top>")
    return found


@pytest.fixture(scope="session", autouse=True)
def metrics_files_are_strict_json(tmp_path_factory):
    """After the suite: every ``metrics.json`` / ``summary.json`` it wrote holds only finite
    numbers (the run contract); a failure is reported at the teardown of the last test."""
    yield
    base = tmp_path_factory.getbasetemp()
    bad = {}
    for path in sorted(base.rglob("*.json")):
        if path.name in ("metrics.json", "summary.json"):
            problems = non_finite_values(path)
            if problems:
                bad[str(path.relative_to(base))] = problems[:5]
    assert not bad, f"metrics files with NaN or infinity: {bad}"


def one_error_line(capsys) -> str:
    """The single stderr line of a failed command (and check there is no traceback)."""
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    return lines[0]


def numeric_gradient(robot, field, state, q, t=0.0, h=1e-6):
    """dU/dq of ``field``'s potential at time ``t`` [s], by central differences along each tangent
    direction through ``pin.integrate`` (``state`` is left at ``q``)."""
    grad = np.zeros(robot.nv)
    for k in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[k] = h
        up = field.potential(state.update(pin.integrate(robot.model, q, dq)), t)
        down = field.potential(state.update(pin.integrate(robot.model, q, -dq)), t)
        grad[k] = (up - down) / (2 * h)
    state.update(q)
    return grad
