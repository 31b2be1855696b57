"""Property tests over random tasks (hypothesis): finite, inside the limits, balanced, reached.

The reachable region the tasks are drawn from (documented in docs/robustness.md):

planar body
    start posture: the paper configs' standing posture with every joint moved by up to +-8 deg
    (inside its range, CoM at least 2 cm inside the foot); target 0.05-0.30 m away, between -135 deg
    (backward-down) and -30 deg (forward-down), at most the paper's average speed (d <= 0.43 m/s x T);
    load 0-40 kg in the hand; duration 0.5-2 s.
Talos
    start posture: configs/humanoids/talos_reach.yaml with each right-arm joint moved by up to
    +-5 deg; right-hand offset x in [0, 0.3] m, y in [-0.25, 0.05] m, z in [-0.3, 0.05] m (scaled to
    0.05-0.43 m/s x T); duration 0.5-2 s; both soles held.

Each example is generated from one integer seed; a failure message names it, and
``planar_task(seed)`` / ``talos_task(seed)`` replay it. Examples are derandomised so CI runs the same
210 tasks every time (160 planar, 50 Talos).
"""

import numpy as np
import pytest
from conftest import PLANAR_URDF, ROOT, STANDING, SUPPORT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pmp_pin as pp
from pmp_pin.config import load_config
from pmp_pin.runner import plan
from pmp_pin.scenario import build_scenario, load_robot

SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

_PLANAR = pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", task_axes="yz", posture=STANDING)


def planar_task(seed: int):
    """A random planar task: (robot, composer, duration), drawn from ``seed`` alone."""
    rng = np.random.default_rng(seed)
    base = _PLANAR
    while True:  # draw until the start posture's CoM is 2 cm inside the foot
        q = base.q0 + np.radians(rng.uniform(-8, 8, 7))
        q = np.clip(q, base.model.lowerPositionLimit + 0.05, base.model.upperPositionLimit - 0.05)
        load, duration = rng.uniform(0, 40), rng.uniform(0.5, 2.0)
        distance = min(rng.uniform(0.05, 0.30), 0.43 * duration)
        angle = np.radians(rng.uniform(-135, -30))
        robot = base.with_start(q).with_load(load)
        com_y = pp.RobotState(robot).com[1]
        if SUPPORT[0] + 0.02 < com_y < SUPPORT[1] - 0.02:
            break
    fields = [
        pp.FocalField(robot, duration, offset=distance * np.array([np.cos(angle), np.sin(angle)])),
        pp.RomField(robot),
        pp.ComField(robot, pp.Support.interval(1, *SUPPORT), frame="pelvis_center"),
    ]
    return robot, pp.Composer(robot, fields, pp.compliance_vector(robot)), duration


def check(seed, traj, metrics, rom, *, drift=None):
    where = f"seed={seed}"
    for arr in (traj.q, traj.v, traj.a, traj.p_ee, traj.com):
        assert np.all(np.isfinite(arr)), where
    beyond = (-rom.ranges.margins(traj.q) / rom.delta).max()  # in wall lengths
    assert beyond <= 1.0, f"{where}: a joint went {beyond:.2f} wall lengths beyond its limit"
    assert metrics["com_min_margin_m"] >= 0, f"{where}: CoM left the support"
    assert metrics["reached"], f"{where}: final error {1000 * metrics['final_error_m']:.2f} mm"
    if drift is not None:
        assert metrics["foot_max_drift_m"] <= drift, where


@settings(max_examples=160, **SETTINGS)
@given(seed=st.integers(0, 2**32 - 1))
def test_random_planar_tasks(seed):
    robot, composer, duration = planar_task(seed)
    traj = pp.simulate(composer, duration)
    metrics = pp.reach_metrics(traj, pp.joint_ranges(robot))
    check(seed, traj, metrics, composer.field("rom"))


@pytest.fixture(scope="module")
def talos_setup():
    config = load_config(ROOT / "configs" / "humanoids" / "talos_reach.yaml").variant("forward")
    return config, load_robot(config)


def talos_task(seed: int, config, robot):
    """A random Talos task (scenario) from a seed."""
    rng = np.random.default_rng(seed)
    duration = rng.uniform(0.5, 2.0)
    offset = np.array([rng.uniform(0.0, 0.3), rng.uniform(-0.25, 0.05), rng.uniform(-0.3, 0.05)])
    norm = np.linalg.norm(offset)
    offset *= np.clip(norm, 0.05, 0.43 * duration) / max(norm, 1e-9)
    raw = config.resolved()
    raw["task"]["offset"] = offset.tolist()
    raw["task"]["duration"] = duration
    from pmp_pin.config import from_dict

    q0 = robot.q0.copy()
    for k in range(1, 8):
        joint = robot.model.joints[robot.joint_id(f"arm_right_{k}_joint")]
        q0[joint.idx_q] += np.radians(rng.uniform(-5, 5))
    q0 = np.clip(q0, robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
    return build_scenario(from_dict(raw), robot.with_start(q0))


@settings(max_examples=50, **SETTINGS)
@given(seed=st.integers(0, 2**32 - 1))
def test_random_talos_tasks(seed, talos_setup):
    config, robot = talos_setup
    scenario = talos_task(seed, config, robot)
    p = plan(scenario)
    check(seed, p.trajectory, p.metrics, scenario.composer.field("rom"), drift=0.5e-3)
    assert np.all(np.isfinite(p.torques.tau)), f"seed={seed}"
