"""Several effectors, sequences and gaze (issue 17 items 1-3), through the composer and the YAML.

- A sequence's moving target is the sum of one minimum-jerk bell per segment, at rest at every
  boundary; the compiled attractor of several effectors (and of a sequence's PIECE rows) is the sum
  of each field alone and the closed form ``J^T F``.
- Talos reaches with both hands at once (``configs/humanoids/talos_bimanual.yaml``): both within
  1 mm, the head looking at the right hand; the planar body's via point has no velocity jump
  between its segments beyond the bells'.
- The gaze torque is ``-dU/dq`` of ``U = k (1 - a . u)`` (finite differences, Talos), its stiffness
  the exact derivative where the axis points at the point.
- Bad configs name their key (``task.effectors[1].frame``...) and exit 2.
"""

import copy

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import PLANAR_URDF, ROOT, STANDING, numeric_gradient, random_q

import pmp_pin as pp
from pmp_pin.cli import main
from pmp_pin.config import from_dict, load_config
from pmp_pin.fields.gaze import neck_joints
from pmp_pin.kernels.layout import KIND, PIECE
from pmp_pin.moving_target import MovingTarget, Segment, SequenceTarget, rho
from pmp_pin.output import write_run
from pmp_pin.runner import run
from pmp_pin.simulate import path_speed

CONFIGS = ROOT / "configs"
GRIPPERS = ["gripper_left_joint", "gripper_right_joint"]


# ---------------------------------------------------------------------- the sequence target
def test_a_sequence_is_the_sum_of_its_bells_and_rests_at_every_boundary():
    start = np.array([0.1, -0.2, 0.3])
    segments = [
        Segment(0.6, offset=np.array([0.2, 0.1, 0.0])),
        Segment(0.8, goal=np.array([0.5, 0.0, 0.1]), hold=0.25),
        Segment(0.5, offset=np.array([0.0, 0.0, 0.2])),
    ]
    seq = SequenceTarget.build(start, segments, t0=0.1)
    goals = [
        start + np.array([0.2, 0.1, 0.0]),
        np.array([0.5, 0.0, 0.1]),
        np.array([0.5, 0.0, 0.3]),
    ]
    np.testing.assert_allclose(seq.goals, goals, atol=1e-15)
    assert [p.t0 for p in seq.pieces] == pytest.approx([0.1, 0.7, 1.75])
    assert seq.ends == pytest.approx([0.7, 1.75, 2.25])
    assert seq.duration == pytest.approx(2.15)
    t = np.linspace(-0.2, 2.6, 701)
    expected = start + sum(
        np.outer(rho((t - t_i) / T), g - a)
        for a, g, t_i, T in zip(
            [start, *goals[:-1]], goals, [0.1, 0.7, 1.75], [0.6, 0.8, 0.5], strict=True
        )
    )
    np.testing.assert_allclose(seq.positions(t), expected, atol=1e-15)
    np.testing.assert_allclose([seq.position(x) for x in t], expected, atol=1e-15)
    h = 1e-6
    for boundary, goal in zip(
        [0.7, 1.5, 1.75, 2.25], [goals[0], goals[1], goals[1], goals[2]], strict=True
    ):
        np.testing.assert_allclose(seq.position(boundary), goal, atol=1e-15)
        np.testing.assert_allclose(seq.velocity(boundary), 0.0, atol=1e-15)
        # no kink either: the speed on both sides of a boundary vanishes like the bell's (t^2)
        left = (seq.position(boundary) - seq.position(boundary - h)) / h
        right = (seq.position(boundary + h) - seq.position(boundary)) / h
        assert np.abs(left).max() < 1e-9 and np.abs(right).max() < 1e-9
    # mid-segment: one bell, peaking at 1.875 d / T
    mid = 0.7 + 0.4
    d = np.linalg.norm(goals[1] - goals[0])
    assert np.linalg.norm(seq.velocity(mid)) == pytest.approx(1.875 * d / 0.8, rel=1e-12)
    assert seq.peak_speed == pytest.approx(max(1.875 * d / 0.8, 1.875 * 0.2 / 0.5))


def test_a_single_move_is_one_piece_of_itself():
    target = MovingTarget(np.zeros(2), np.array([0.3, -0.1]), 0.2, 1.0)
    assert target.pieces == (target,) and target.ends == [1.2]
    t = np.linspace(0.0, 1.5, 31)
    np.testing.assert_allclose(target.positions(t), [target.position(x) for x in t], atol=1e-16)


# ---------------------------------------------------------------------- compiled terms
@pytest.fixture(scope="module")
def planar():
    return pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", task_axes="yz", posture=STANDING)


@pytest.fixture(scope="module")
def talos_head():
    """Talos with its neck free (the shipped reach configs lock it)."""
    return pp.Robot.from_example_robot_data(
        "talos", "gripper_right_base_link", locked_joints=GRIPPERS
    )


def effector_fields(robot):
    """Two focal fields: the end-effector through a 3-segment sequence, and a second frame."""
    k = len(robot.task_axes)
    second = "elbow" if k == 2 else "gripper_left_base_link"
    hand = pp.FocalField(
        robot,
        None,
        segments=[
            Segment(0.4, offset=np.full(k, 0.05)),
            Segment(0.3, offset=np.r_[np.zeros(k - 1), 0.04], hold=0.1),
            Segment(0.5, offset=np.r_[-0.03, np.zeros(k - 1)]),
        ],
        stiffness=2000.0,
        name="focal",
    )
    other = pp.FocalField(
        robot, 0.8, offset=np.full(k, -0.03), stiffness=3000.0, frame=second, name="second"
    )
    return [hand, other]


@pytest.mark.parametrize("name", ["planar", "talos_head"])
def test_several_effectors_compile_to_the_sum_of_each_alone(name, request):
    robot = request.getfixturevalue(name)
    focals = effector_fields(robot)
    composer = pp.Composer(robot, [*focals, pp.RomField(robot)], pp.compliance_vector(robot))
    composer.start(robot.q0)
    ints = composer._program.ints
    assert (ints[:, KIND] == PIECE).sum() == 2  # the sequence's later segments
    alone = pp.RobotState(robot)
    rng = np.random.default_rng(5)
    for t in (0.05, 0.35, 0.42, 0.75, 0.8, 1.0, 1.4):  # inside segments, at boundaries, after
        q = robot.q0 if t < 0.1 else random_q(robot, rng, inside=0.3)
        composer.state.update(q)
        alone.update(q)
        tau, stiff = composer.linearize(t)
        rom_tau, rom_stiff = composer.field("rom").linearize(alone, t)
        sum_tau, sum_stiff = rom_tau.copy(), rom_stiff.copy()
        for f in focals:
            f_tau, f_stiff = f.linearize(alone, t)
            # the compiled attractor is J^T F of the closed-form target (saturated or not)
            jac = alone.frame_jacobian(f.frame_id)[list(f.axes)]
            np.testing.assert_allclose(f_tau, jac.T @ f.force(alone, t), rtol=0, atol=1e-10)
            sum_tau += f_tau
            sum_stiff += f_stiff
        np.testing.assert_allclose(tau, sum_tau, rtol=0, atol=1e-12 * np.abs(sum_tau).max())
        np.testing.assert_allclose(stiff, sum_stiff, rtol=0, atol=1e-12 * np.abs(sum_stiff).max())
    # at the start the targets sit on the frames: no pull
    focal_only = pp.Composer(robot, effector_fields(robot), pp.compliance_vector(robot))
    focal_only.start(robot.q0)
    assert np.abs(focal_only.linearize(0.0)[0]).max() < 1e-12


# ---------------------------------------------------------------------- bimanual Talos
@pytest.fixture(scope="module")
def bimanual():
    return run(load_config(CONFIGS / "humanoids" / "talos_bimanual.yaml"), progress=False)


def test_talos_reaches_with_both_hands_within_a_millimetre(bimanual):
    m = bimanual.metrics
    task = bimanual.config.spec.task
    per = m["effectors"]
    assert list(per) == [e.frame for e in task.effectors]
    for path, spec in zip(bimanual.trajectory.effectors, task.effectors, strict=True):
        e = per[path.frame]
        np.testing.assert_array_equal(path.goal, spec.target)  # each hand to its own target
        assert e["reached"] and e["limiting"] is None, path.frame
        # measured 0.015 mm (right) and 0.014 mm (left), lagging the target by < 0.6 mm
        assert e["final_error_m"] < 2e-4, path.frame
        assert np.linalg.norm(path.p[-1] - path.goal) == pytest.approx(e["final_error_m"])
        assert e["max_tracking_lag_m"] < 2e-3, path.frame
        assert e["distance_m"] > 0.25  # both hands travel (0.36 m, 0.28 m)
    for key in ("final_error_m", "path_max_deviation_m", "max_tracking_lag_m"):
        assert m[key] == max(e[key] for e in per.values()), key
    assert m["reached"] and m["limiting_effector"] is None
    # Reached: what limits it now is only dynamic (the first violation), if any.
    assert m["limiting"] == next(iter(m["dynamic_violations"]), None)
    assert m["foot_max_drift_m"] < 0.1e-3 and m["com_min_margin_m"] > 0.01
    assert bimanual.torques.base_residual < 1e-6
    # the head followed the right hand (measured 0.01 deg at the end, 0.5 deg at most)
    assert m["gaze_error_deg"] < 0.1
    assert m["gaze_max_error_deg"] < 3.0


def test_a_bimanual_run_folder_holds_each_effector(bimanual, tmp_path):
    import json

    folder = write_run(bimanual, tmp_path / "run", html=False, plots=False)
    metrics = json.loads((folder / "metrics.json").read_text())
    frames = [p.frame for p in bimanual.trajectory.effectors]
    assert set(metrics["effectors"]) == set(frames)
    assert metrics["effectors"][frames[1]]["final_error_m"] <= 1e-3
    arrays = np.load(folder / "trajectory.npz")
    n, k = len(bimanual.trajectory.t), 3
    assert list(arrays["effector_frames"]) == frames
    assert arrays["effector_p"].shape == (2, n, k)
    assert arrays["effector_p_target"].shape == (2, n, k)
    np.testing.assert_array_equal(arrays["effector_p"][0], arrays["p_ee"])
    np.testing.assert_array_equal(arrays["effector_goal"][1], bimanual.trajectory.effectors[1].goal)
    from pmp_pin.viewer.data import SceneData

    data = SceneData.from_arrays(arrays)
    assert data.effector_p.shape == (2, n, k) and data.segment_goals is None


# ---------------------------------------------------------------------- planar configs
PLANAR = {
    "urdf": str(PLANAR_URDF),
    "end_effector": "hand_tip",
    "task_axes": ["y", "z"],
    "posture": dict(STANDING),
}


def planar_config(task: dict, **sections) -> dict:
    return {
        "name": "effectors_test",
        "robot": dict(PLANAR),
        "support": {"com_interval": [-0.05, 0.25], "com_frame": "pelvis_center"},
        "task": task,
        **sections,
    }


def test_an_effector_out_of_reach_is_named_with_what_stopped_it():
    task = {
        "duration": 0.6,
        "effectors": [
            {"frame": "elbow", "offset": [0.02, 0.0]},
            {"frame": "hand_tip", "offset": [1.5, 0.0]},  # far beyond the arm
        ],
    }
    result = run(from_dict(planar_config(task)), progress=False)
    m = result.metrics
    assert not m["reached"]
    assert not m["effectors"]["hand_tip"]["reached"]
    assert m["limiting_effector"] == "hand_tip"
    assert m["limiting"] == m["effectors"]["hand_tip"]["limiting"]
    assert m["limiting"] not in (None, "reach")  # a wall stopped it, not just the distance
    assert m["final_error_m"] == m["effectors"]["hand_tip"]["final_error_m"] > 0.3


@pytest.fixture(scope="module")
def via_point():
    raw = yaml.safe_load((CONFIGS / "planar" / "via_point.yaml").read_text())
    raw.pop("adaptation")
    config = from_dict(raw, base_dir=CONFIGS / "planar")
    return run(config, progress=False)


def test_a_sequence_has_no_velocity_jump_between_its_segments(via_point):
    traj = via_point.trajectory
    path = traj.effectors[0]
    t = traj.t
    v_hand = np.gradient(path.p, t, axis=0)
    v_target = np.gradient(path.p_target, t, axis=0)
    peak = float(np.linalg.norm(v_target, axis=1).max())
    # The hand follows the bells of its moving target within 1.3 % of the peak speed (measured).
    assert np.linalg.norm(v_hand - v_target, axis=1).max() < 0.03 * peak
    segments = via_point.metrics["segments"]
    assert len(segments) == 2
    for seg in segments:
        assert seg["reached"] and seg["final_error_m"] < 1e-3
        assert (
            seg["end_speed_m_s"] < 0.01 * peak
        )  # measured 0.3 % and 0.05 %: the bell ends at rest
        assert seg["peak_speed_m_s"] == pytest.approx(seg["peak_speed_expected_m_s"], rel=0.02)
    # The joints' velocity and acceleration change no faster across the boundary than elsewhere.
    boundary = int(np.argmin(np.abs(t - path.target.ends[0])))
    near = np.zeros(len(t), dtype=bool)
    near[boundary - 3 : boundary + 4] = True
    dv = np.abs(np.diff(traj.v, axis=0)).max(axis=1)
    assert dv[near[:-1]].max() <= dv[~near[:-1]].max()
    acc = np.abs(traj.a).max(axis=1)
    assert acc[near].max() <= acc[~near].max()
    # the hand is at rest at the boundary and at the via point
    speed = path_speed(path.p, t)
    assert speed[boundary] < 0.01 * peak
    np.testing.assert_allclose(path.p[boundary], path.target.goals[0], atol=1e-3)
    assert via_point.metrics["path_max_deviation_m"] == max(
        s["path_max_deviation_m"] for s in segments
    )


def test_the_adaptation_lowers_the_peak_over_the_whole_sequence():
    raw = yaml.safe_load((CONFIGS / "planar" / "via_point.yaml").read_text())
    raw["adaptation"] = {"steps": 2}
    result = run(from_dict(raw, base_dir=CONFIGS / "planar"), progress=False)
    m = result.metrics
    torques = result.torques
    total = sum(s.duration + s.hold for s in result.config.spec.task.sequence)
    assert torques.t[-1] - torques.t[0] == pytest.approx(total)  # both segments and the hold
    assert torques.q_peak == pytest.approx(np.abs(torques.tau).max())
    assert m["q_peak_adapted_nm"] < 0.8 * m["q_peak_initial_nm"]
    assert m["reached"] and all(s["reached"] for s in m["segments"])


# ---------------------------------------------------------------------- gaze
def test_gaze_torque_is_minus_the_gradient_of_its_potential_on_talos(talos_head):
    robot = talos_head
    state = pp.RobotState(robot)
    hand = pp.FocalField(robot, 1.0, offset=[0.3, 0.1, 0.2])
    hand.start(state, 0.0)
    neck = neck_joints(robot, "head_2_link", ["gripper_right_base_link", "left_sole_link"])
    assert neck == ["head_1_joint", "head_2_joint"]
    fields = [
        pp.GazeField(robot, frame="head_2_link", point=[1.0, -0.3, 0.6], stiffness=50.0),
        pp.GazeField(robot, frame="head_2_link", axis=[1, 0.2, -0.1], follow=hand, stiffness=20.0),
        pp.GazeField(robot, frame="head_2_link", point=[0.8, 0.4, 1.0], joints=neck),
    ]
    rng = np.random.default_rng(11)
    for field in fields:
        field.start(state, 0.0)
        cols = field.columns
        for _ in range(3):
            q = random_q(robot, rng, inside=0.6)
            t = rng.uniform(0.0, 1.2)
            state.update(q)
            tau = field.torque(state, t)
            grad = numeric_gradient(robot, field, state, q, t)
            np.testing.assert_allclose(tau[cols], -grad[cols], rtol=0, atol=1e-7)
            rest = np.setdiff1d(np.arange(robot.nv), cols)
            if field.joints is None:  # on every joint: the whole gradient
                np.testing.assert_allclose(tau, -grad, rtol=0, atol=1e-7)
            assert np.all(tau[rest] == 0.0)
            err = field.error(state, t)
            assert field.potential(state, t) == pytest.approx(field.stiffness * (1 - np.cos(err)))


def test_gaze_stiffness_is_the_exact_derivative_where_the_axis_points_at_the_point(talos_head):
    robot = talos_head
    state = pp.RobotState(robot)
    q = random_q(robot, np.random.default_rng(2), inside=0.5)
    state.update(q)
    fid = robot.frame_id("head_2_link")
    point = state.frame_position(fid) + 0.7 * state.frame_rotation(fid)[:, 0]
    field = pp.GazeField(robot, frame="head_2_link", point=point, stiffness=40.0)
    tau, stiff = field.linearize(state, 0.0)
    assert np.abs(tau).max() < 1e-12 and field.error(state) < 1e-12
    h = 1e-6
    numeric = np.zeros_like(stiff)
    for k in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[k] = h
        up = field.torque(state.update(pin.integrate(robot.model, q, dq)), 0.0)
        down = field.torque(state.update(pin.integrate(robot.model, q, -dq)), 0.0)
        numeric[:, k] = -(up - down) / (2 * h)
    np.testing.assert_allclose(stiff, numeric, rtol=0, atol=1e-6 * np.abs(stiff).max())
    assert np.linalg.eigvalsh(stiff).min() > -1e-9 * np.abs(stiff).max()


# ---------------------------------------------------------------------- bad configs
EFFECTORS = [{"frame": "hand_tip", "offset": [0.1, 0.0]}, {"frame": "elbow", "offset": [0.02, 0]}]
SEQUENCE = [{"offset": [0.1, 0.0], "duration": 0.3}, {"offset": [0.0, 0.1], "duration": 0.3}]


def with_task(**changes) -> dict:
    task = {} if "sequence" in changes else {"duration": 0.3}
    task.update(copy.deepcopy(changes))
    return planar_config(task)


def effector(i, **changes):
    out = copy.deepcopy(EFFECTORS)
    out[i].update(changes)
    return [{k: v for k, v in e.items() if v is not None} for e in out]


def segment(i, **changes):
    out = copy.deepcopy(SEQUENCE)
    out[i].update(changes)
    return [{k: v for k, v in s.items() if v is not None} for s in out]


BAD = [
    (
        with_task(effectors=effector(1, frame="elbw")),
        "task.effectors[1].frame",
        "unknown frame 'elbw'",
    ),
    (
        with_task(effectors=effector(1, target=[0.3, 1.2])),
        "task.effectors[1]",
        "give exactly one of 'offset'",
    ),
    (
        with_task(effectors=effector(0, offset=None, target=[0.3, 1.2, 0.0])),
        "task.effectors[0].target",
        "needs 2 values",
    ),
    (with_task(effectors=effector(1, frame="hand_tip")), "task.effectors[1].frame", "already"),
    (with_task(effectors=[]), "task.effectors", "empty"),
    (with_task(effectors=effector(0, weight=0)), "task.effectors[0].weight", "must be > 0"),
    (with_task(effectors=effector(0, targte=[0.1, 0.1])), "task.effectors[0].targte", "unknown"),
    (
        with_task(effectors=effector(0, offset=None, sequence=SEQUENCE, duration=0.5)),
        "task.effectors[0].duration",
        "each sequence segment has its own",
    ),
    (
        with_task(effectors=EFFECTORS, sequence=SEQUENCE),
        "task.sequence",
        "task.effectors[i].sequence",
    ),
    (with_task(effectors=EFFECTORS, offset=[0.1, 0.0]), "task.offset", "single-effector"),
    (
        with_task(effectors=EFFECTORS, orientation={"rpy_deg": [0, 0, 10]}),
        "task.orientation",
        "task.effectors[i].orientation",
    ),
    (with_task(sequence=segment(1, duration=None)), "task.sequence[1].duration", "missing"),
    (with_task(sequence=segment(0, hold=-0.1)), "task.sequence[0].hold", "must be >= 0"),
    (with_task(sequence=segment(1, offset=[0.1])), "task.sequence[1].offset", "needs 2 values"),
    (
        with_task(sequence=segment(0, target=[0.2, 1.3])),
        "task.sequence[0]",
        "give exactly one of 'offset'",
    ),
    (with_task(sequence=[]), "task.sequence", "empty"),
    (with_task(sequence=SEQUENCE, offset=[0.1, 0.0]), "task.offset", "without 'sequence'"),
    (
        with_task(sequence=SEQUENCE, duration=0.5),
        "task.duration",
        "each sequence segment has its own",
    ),
    (
        with_task(offset=[0.1, 0.0], gaze={"frame": "head"}),
        "task.gaze.frame",
        "unknown frame 'head'",
    ),
    (
        with_task(effectors=EFFECTORS, gaze={"frame": "trunk", "target": "wrist"}),
        "task.gaze.target",
        "an effector's frame ('hand_tip', 'elbow')",
    ),
    (
        with_task(offset=[0.1, 0.0], gaze={"frame": "trunk", "axis": [0, 0, 0]}),
        "task.gaze.axis",
        "non-zero",
    ),
    (
        with_task(offset=[0.1, 0.0], gaze={"frame": "trunk", "joints": "neck"}),
        "task.gaze.joints",
        "no actuated joint turns 'trunk'",
    ),
    (
        with_task(offset=[0.1, 0.0], gaze={"frame": "trunk", "joints": ["nek"]}),
        "task.gaze.joints[0]",
        "unknown joint 'nek'",
    ),
]


@pytest.mark.parametrize(("data", "key", "fragment"), BAD, ids=[b[1] for b in BAD])
def test_a_bad_effector_sequence_or_gaze_config_names_its_key(
    data, key, fragment, tmp_path, capsys
):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    prefix = f"pmp-pin: error: {path}: {key}: "
    assert err.startswith(prefix), f"\n{err}should start with\n{prefix}"
    assert fragment in err, f"\n{err}should contain\n{fragment}"


@pytest.mark.parametrize(
    "name",
    ["talos_bimanual", "g1_bimanual", "icub_bimanual", "talos_reach_lift", "../planar/via_point"],
)
def test_the_shipped_configs_validate(name, capsys):
    assert main(["validate", str(CONFIGS / "humanoids" / f"{name}.yaml")]) == 0
