"""The paper's composer on 3D humanoids: configs/humanoids/*.yaml, run as a user would.

Each config runs in full (all its reaches, 1-1.5 s of motion at the default 5 ms step); only the
Talos adaptation is shortened to 3 steps here (the config asks for 15), which still must lower the
peak torque.
"""

import functools

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT

import pmp_pin as pp
from pmp_pin.config import load_config
from pmp_pin.runner import run

HUMANOIDS = ROOT / "configs" / "humanoids"
LEGS_AND_TRUNK = ("knee", "leg_left_4", "leg_right_4", "torso_2", "waist_pitch", "torso_pitch")


SHIPPED = sorted(HUMANOIDS.glob("*.yaml"))
"""Every shipped humanoid config."""
DEMONSTRATIONS: dict[str, str] = {
    "talos_self_collision/off": "the self-collision field off: the hand passes through the left hip",
}
"""Plans of ``configs/humanoids/`` kept infeasible on purpose, ``"config/variant": why``
(``config/-`` without variants). Such a config says so in a comment, and docs/method.md and
docs/collision.md list it; this test checks they stay infeasible (dynamically, or through the body
or an obstacle: a negative distance), so the list cannot go stale."""
DISTANCES = ("self_collision_min_distance_m", "obstacle_min_distance_m")
"""The distance metrics of the fields that keep geometries apart (present when the field is)."""


def passes_through(m: dict) -> bool:
    """Whether a plan takes the robot through itself or an obstacle (a negative distance)."""
    return any(m.get(key) is not None and m[key] < 0 for key in DISTANCES)


@functools.cache
def shipped_run(path):
    """The result of a shipped config, run once per test session."""
    return run(load_config(path), progress=False)


@pytest.fixture(scope="module", params=["talos", "g1", "icub"])
def reaches(request):
    return request.param, shipped_run(HUMANOIDS / f"{request.param}_reach.yaml")


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_every_shipped_humanoid_plan_is_dynamically_feasible(path):
    # Their CoM walls leave room for the centre of pressure (support.margin: auto, or wider where a
    # reach drags the body sideways) and their start postures neither drift in the relaxation nor
    # load a free arm's shoulder near its limit; an adaptation takes the dynamic constraints where
    # a contact drives the null space (talos_table). Measured: ZMP >= 6.9 mm inside the soles,
    # effort <= 0.85 of the limits, |F_t| / F_n <= 0.12, every contact split inside the cones; the
    # distance fields keep >= 10 mm.
    assert len(SHIPPED) >= 4
    result = shipped_run(path)
    for name, r in (result.variants or {"-": result}).items():
        m = r.metrics
        where = f"{path.stem}/{name}"
        assert m["reached"] and m["com_min_margin_m"] > 0 and m["rom_min_margin_rad"] > 0, where
        if where in DEMONSTRATIONS:
            assert not m["dynamically_feasible"] or passes_through(m), (
                f"{where} is feasible: update DEMONSTRATIONS"
            )
            continue
        assert m["dynamically_feasible"], (where, m["dynamic_violations"])
        assert m["contact_infeasible_samples"] == 0 and m["limiting"] is None, where
        assert m["zmp_min_margin_m"] > 0 and m["effort_max_ratio"] < 1, where
        for key in DISTANCES:
            assert m.get(key) is None or m[key] > 0.005, (where, key, m.get(key))


def test_every_shipped_humanoid_config_is_executed_on_the_execution_page():
    # docs/execution.json is tools/make_execution.py's output (its --check re-runs the plans in
    # MuJoCo; tests re-run Fig. 3's): every shipped humanoid config has its plans there, and every
    # one stayed up on free feet, the demonstration too (MuJoCo has contact only at the soles).
    import importlib.util
    import json

    spec = importlib.util.spec_from_file_location(
        "make_execution", ROOT / "tools" / "make_execution.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    names = {path.resolve(): name for name, (path, extra) in tool.CONFIGS.items() if not extra}
    stored = json.loads((ROOT / "docs" / "execution.json").read_text())
    for path in SHIPPED:
        rows = [r for r in stored.values() if r["config"] == names[path.resolve()]]
        result = shipped_run(path)
        runs = result.variants or {result.name: result}
        assert {r["run"] for r in rows} == set(runs), path.stem
        for r in rows:
            assert not r["fell"], (path.stem, r["run"], r["plan"])
            if r["plan"] != "uniform Cvec":  # the reported plan: the page's is the test's
                m = runs[r["run"]].metrics
                assert r["dynamically_feasible"] == m["dynamically_feasible"], path.stem
                assert r["zmp_min_margin_m"] == pytest.approx(m["zmp_min_margin_m"], abs=2e-4)


def test_every_reach_meets_the_acceptance(reaches):
    robot, result = reaches
    assert set(result.variants) == {"forward", "sideways", "down", "low"}
    for name, r in result.variants.items():
        m = r.metrics
        where = f"{robot}/{name}"
        assert m["reached"] and m["final_error_m"] <= 1e-3, where
        assert m["foot_max_drift_m"] <= 0.5e-3, where
        assert m["com_min_margin_m"] > 0, where
        assert m["rom_min_margin_rad"] >= 0, where
        # a reach that arrived is limited only by what makes it dynamically infeasible
        assert m["limiting"] == (m["dynamic_violations"] or [None])[0], where
        traj = r.trajectory
        for arr in (traj.q, traj.v, traj.a, traj.com, r.torques.tau):
            assert np.all(np.isfinite(arr)), where
        assert r.torques.base_residual < 1e-6, where  # the feet carry the base wrench


def ground_force(robot, traj):
    """Total ground reaction [N] in world axes: RNEA's base rows (a force in the base frame)."""
    model = robot.model
    data = model.createData()
    out = np.zeros((len(traj.t), 3))
    for k in range(len(traj.t)):
        tau = pin.rnea(model, data, traj.q[k], traj.v[k], traj.a[k])
        pin.forwardKinematics(model, data, traj.q[k])
        out[k] = data.oMi[1].act(pin.Force(tau[:6])).linear
    return out


def test_no_braking_transient_where_a_wall_engages(reaches):
    # PMP is first order: a wall on the present state stops whatever runs into it within a few
    # wall lengths D (Talos's balance wall: 4 mm), decelerating by up to v^2 / (4 D). With the
    # paper's walls the CoM of `low` hit its wall at 0.49 m/s: 10 m/s^2 of braking in 50 ms, the
    # ground pushing sideways by |F_t| / F_n = 1.04 and the ankle roll at 464 N m; the low reaches of
    # G1 and iCub braked their waist and shoulder at 18-20 rad/s^2. With the walls on the capture
    # point (the default for robots held by their feet) every reach stays below (measured): 6.6
    # rad/s^2, |F_t| / F_n 0.11, F_z >= 0.92 M g; Talos low 126 N m with the feet's wrenches in
    # their cones (68 N m with a minimum-norm split; 385 N m in the cones with the paper's walls).
    robot, result = reaches
    for name, r in result.variants.items():
        where = f"{robot}/{name}"
        traj, model = r.trajectory, r.scenario.robot.model
        acc = np.abs(traj.a[:, r.scenario.robot.actuated_v_idx]).max()
        assert acc < 8.0, f"{where}: peak joint acceleration {acc:.1f} rad/s^2"
        force = ground_force(r.scenario.robot, traj)
        weight = pin.computeTotalMass(model) * np.linalg.norm(model.gravity.linear)
        ratio = np.hypot(force[:, 0], force[:, 1]) / force[:, 2]
        assert ratio.max() < 0.15, f"{where}: |F_t| / F_n = {ratio.max():.2f}"
        assert force[:, 2].min() > 0.85 * weight, where
    if robot == "talos":
        assert result.variants["low"].torques.q_peak < 140.0


def test_walls_look_ahead_by_the_capture_time_on_robots_held_by_their_feet():
    from pmp_pin.scenario import build_scenario

    config = load_config(HUMANOIDS / "talos_reach.yaml").variant("forward")
    sc = build_scenario(config)
    state = pp.RobotState(sc.robot)
    feet = np.mean([state.frame_position(sc.robot.frame_id(f)) for f in sc.feet], axis=0)
    expected = np.sqrt((state.com[2] - feet[2]) / 9.81)  # sqrt(h / g), h ~ 0.88 m
    assert sc.composer.field("com").lookahead == pytest.approx(expected, rel=1e-9)
    assert sc.composer.field("rom").lookahead == pytest.approx(expected, rel=1e-9)
    paper = build_scenario(load_config(ROOT / "configs" / "paper" / "fig3.yaml"))
    assert paper.composer.field("com").lookahead == 0.0  # the paper's planar body: its walls
    assert paper.composer.field("rom").lookahead == 0.0
    override = load_config(
        HUMANOIDS / "talos_reach.yaml", ["fields.com.lookahead=0.1", "fields.rom.lookahead=0"]
    ).variant("forward")
    sc = build_scenario(override)
    assert sc.composer.field("com").lookahead == 0.1 and sc.composer.field("rom").lookahead == 0.0
    auto = build_scenario(
        load_config(ROOT / "configs" / "paper" / "fig3.yaml", ["fields.com.lookahead=auto"])
    )
    assert 0.3 < auto.composer.field("com").lookahead < 0.33  # CoM ~1 m above the ankle


def test_the_low_reach_bends_the_knees_or_the_trunk(reaches):
    robot, result = reaches
    low = result.variants["low"].metrics["joint_travel_deg"]
    others = result.variants["forward"].metrics["joint_travel_deg"]
    bend = {j: abs(v) for j, v in low.items() if any(k in j for k in LEGS_AND_TRUNK)}
    assert bend, robot
    assert max(bend.values()) > 5.0, (robot, bend)  # [deg]
    # the forward reach hardly needs them
    assert max(bend.values()) > 2 * max(abs(others[j]) for j in bend), (robot, bend)


def test_code_path_is_the_planar_one(reaches):
    # One composer, the same field classes, a free-flyer found by type: no robot-specific branch.
    _, result = reaches
    sc = next(iter(result.variants.values())).scenario
    kinds = {type(f) for f in sc.composer.fields}
    assert kinds == {pp.FocalField, pp.RomField, pp.ComField, pp.FootAnchorField}
    assert sc.robot.floating_base and sc.support.dim == 2


def test_talos_torque_adaptation_per_joint_group_lowers_the_peak():
    config = load_config(HUMANOIDS / "talos_adapt.yaml", ["adaptation.steps=3"])
    result = run(config, progress=False)
    m = result.metrics
    assert m["adaptation_groups"] == ["legs", "torso", "right_arm", "left_arm"]
    assert len(m["cvec_adapted"]) == 4
    # Q_peak cannot fall below the static torque of the posture (56 N m at the knees); with the
    # balance walls looking ahead the uniform plan has no braking transient left (99 N m with the
    # feet's wrenches in their cones), and three steps remove a third of what the motion adds above
    # that floor (measured: 36 %), keeping the plan dynamically feasible (its constraints).
    floor = m["q_peak_static_nm"]
    assert m["q_peak_adapted_nm"] < m["q_peak_initial_nm"] - 0.3 * (m["q_peak_initial_nm"] - floor)
    assert m["dynamically_feasible"]
    assert m["reached"] and m["foot_max_drift_m"] < 0.5e-3 and m["com_min_margin_m"] > 0


def test_hand_orientation_target_through_the_same_attractor():
    # Off by default; here the right hand also turns 30 deg about its own z while reaching.
    config = load_config(
        HUMANOIDS / "talos_reach.yaml",
        ["variants=null", "task.orientation={rpy_deg: [0, 0, 30], stiffness: 200}"],
    )
    m = run(config, progress=False).metrics
    assert m["reached"] and m["orientation_error_deg"] < 0.5
    plain = run(load_config(HUMANOIDS / "talos_reach.yaml", ["variants=null"]), progress=False)
    assert "orientation_error_deg" not in plain.metrics


def test_fast_integrator_matches_the_reference_on_talos():
    # Explicit Euler at 0.1 ms is stable only with soft foot anchors: compare both with them.
    soft = ["variants=null", "fields.feet.stiffness=2000", "fields.feet.rotational_stiffness=200"]
    ref = run(
        load_config(
            HUMANOIDS / "talos_reach.yaml", [*soft, "integrator.method=euler", "integrator.dt=1e-4"]
        ),
        progress=False,
    )
    fast = run(load_config(HUMANOIDS / "talos_reach.yaml", soft), progress=False)
    tr, rt = fast.trajectory, ref.trajectory
    interp = np.column_stack([np.interp(tr.t, rt.t, rt.p_ee[:, k]) for k in range(3)])
    assert np.linalg.norm(tr.p_ee - interp, axis=1).max() < 0.5e-3
    assert abs(fast.torques.q_peak / ref.torques.q_peak - 1) < 0.01
    assert fast.metrics["final_error_m"] < 1e-3
    default = run(load_config(HUMANOIDS / "talos_reach.yaml", ["variants=null"]), progress=False)
    assert default.metrics["foot_max_drift_m"] < 0.05e-3  # stiff anchors, default integrator
