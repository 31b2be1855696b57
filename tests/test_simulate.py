"""End to end on the planar body: the paper's reach, the fast integrator against the reference."""

import numpy as np
import pinocchio as pin
import pytest
from conftest import SUPPORT

import pmp_pin as pp
from pmp_pin.dynamics import torque_profile
from pmp_pin.simulate import drift_torque, relax

D, T = 0.43, 1.0
DIRECTION_DEG = -30.0  # forward-down, the direction of configs/paper/fig3.yaml


def reach(robot, integrator=None, offset=None, cvec=None, duration=T, **options):
    if offset is None:
        a = np.radians(DIRECTION_DEG)
        offset = D * np.array([np.cos(a), np.sin(a)])
    fields = [
        pp.FocalField(robot, duration, offset=offset, stiffness=2000.0),
        pp.RomField(robot),
        pp.ComField(robot, pp.Support.interval(1, *SUPPORT), frame="pelvis_center"),
    ]
    composer = pp.Composer(robot, fields, pp.compliance_vector(robot, cvec))
    traj = pp.simulate(composer, duration, integrator, **options)
    return composer, traj, pp.reach_metrics(traj, pp.joint_ranges(robot))


@pytest.fixture(scope="module")
def reference(planar):
    return reach(planar, pp.Integrator("euler", 1e-4))


@pytest.fixture(scope="module")
def fast(planar):
    return reach(planar)


def test_paper_reach_ends_within_1mm_with_a_bell_shaped_speed(fast):
    _, traj, m = fast
    assert m["reached"] and m["final_error_m"] < 1e-3
    speed = np.linalg.norm(np.gradient(traj.p_ee, traj.t, axis=0), axis=1)
    assert traj.t[np.argmax(speed)] == pytest.approx(T / 2, abs=0.01)
    assert speed.max() == pytest.approx(1.875 * D / T, rel=2e-3)  # measured: 7e-5
    assert speed[0] < 0.01 and speed[-1] < 0.01
    half = len(speed) // 2
    # bell: rises then falls, with at most tiny wiggles
    assert np.all(np.diff(speed[5 : half - 5]) > -1e-3) and np.all(
        np.diff(speed[half + 5 : -5]) < 1e-3
    )
    assert m["path_max_deviation_m"] < 2e-3  # a straight hand path


def test_paper_reach_keeps_the_com_inside_and_every_joint_in_range(fast):
    _, traj, m = fast
    assert m["com_min_margin_m"] > 0.02
    lo, hi = SUPPORT
    assert np.all((traj.com[:, 1] > lo) & (traj.com[:, 1] < hi))
    assert m["rom_min_margin_rad"] > 0


def test_implicit_integrator_matches_the_reference(reference, fast):
    _, ref, m_ref = reference
    _, traj, m = fast
    p_ref = np.column_stack([np.interp(traj.t, ref.t, ref.p_ee[:, k]) for k in range(2)])
    assert np.linalg.norm(traj.p_ee - p_ref, axis=1).max() < 0.5e-3
    assert abs(m["final_error_m"] - m_ref["final_error_m"]) < 1e-4
    assert traj.steps == 200 and ref.steps == 10000
    composer_fast, composer_ref = fast[0], reference[0]
    q_fast = torque_profile(composer_fast, traj).q_peak
    q_ref = torque_profile(composer_ref, ref).q_peak
    assert abs(q_fast / q_ref - 1) < 0.01


def test_rk4_matches_euler(planar, reference):
    _, ref, _ = reference
    _, traj, _ = reach(planar, pp.Integrator("rk4", 2e-4))
    p_ref = np.column_stack([np.interp(traj.t, ref.t, ref.p_ee[:, k]) for k in range(2)])
    assert np.linalg.norm(traj.p_ee - p_ref, axis=1).max() < 0.05e-3


def test_unreachable_target_completes_not_reached_and_finite(planar):
    _, traj, m = reach(planar, offset=np.array([2.5, 0.0]))
    assert not m["reached"]
    assert m["final_error_m"] > 0.5
    assert np.all(np.isfinite(traj.q)) and np.all(np.isfinite(traj.v))
    assert m["com_min_margin_m"] > 0  # balance held while stretching


def test_explicit_euler_with_a_large_step_is_caught_naming_dt(planar):
    with pytest.raises(pp.DivergenceError) as err:
        reach(planar, pp.Integrator("euler", 5e-3))
    msg = str(err.value)
    assert "dt = 0.005" in msg and "smaller integrator.dt" in msg and "field" in msg


def test_start_with_com_outside_the_support_is_refused():
    robot = pp.Robot.from_urdf(
        pp_root() / "urdf" / "planar7.urdf",
        "hand_tip",
        task_axes="yz",
        posture={"ankle": 100, "knee": 10, "shoulder": -120, "elbow": 90},
    )
    for relaxed in (True, False):  # an unrelaxed start is checked the same way
        with pytest.raises(pp.TaskError, match="CoM outside the support"):
            reach(robot, relax_start=relaxed)


def test_relaxation_releases_a_joint_that_starts_at_a_limit(planar):
    q = planar.q0.copy()
    q[6] = planar.model.upperPositionLimit[6]  # wrist at its limit: the wall pushes 300 Nm
    robot = planar.with_start(q)
    _, traj, m = reach(robot)
    relax = traj.relaxation
    # K_rom (1 - e^-k) at the limit, C = 1 (no other field turns the wrist)
    assert relax.speed_before == pytest.approx(300.0 * (1 - np.exp(-50.0)), rel=1e-9)
    assert relax.fastest_dof == "wrist"
    assert relax.converged and relax.drift_torque_nm < relax.tolerance_nm
    assert relax.ee_displacement_m < 1e-4  # the hand is held while the posture relaxes
    assert m["rom_min_margin_rad"] > 0 and m["reached"]


def _early_dynamic_torque(composer, traj, window=0.05):
    """Largest |Q - g(q)| [N m] over the first ``window`` [s] of a plan: a start transient."""
    tq = torque_profile(composer, traj)
    early = tq.t - tq.t[0] < window
    return float(np.abs(tq.tau - tq.tau_static)[early].max())


def test_relaxation_stops_once_its_drift_adds_no_torque(planar):
    # Fig. 3's posture: the elbow starts 4.2 wall lengths from its limit (300 e^-4.2 = 4.7 N m).
    composer, traj, _ = reach(planar)
    r = traj.relaxation
    gravity = pin.computeGeneralizedGravity(planar.model, planar.model.createData(), planar.q0)
    assert r.tolerance_nm == pytest.approx(0.02 * np.abs(gravity).max(), rel=1e-12)
    assert r.converged and r.drift_torque_nm < r.tolerance_nm  # measured 0.14 < 0.63 N m
    assert r.speed_before == pytest.approx(300.0 * np.exp(-50 * (120 - 110) / 120), rel=1e-3)
    early = _early_dynamic_torque(composer, traj)
    # Relaxing four times longer (the old bounded flow) removes no more transient, moves the
    # posture further: the torques of the motion's first 50 ms are the reach's own.
    composer.start(planar.q0)
    _, long = relax(composer, planar.q0, tolerance=0.0, max_time=4.0, integrator=traj.integrator)
    assert long.time_s > 2 * r.time_s and long.max_joint_change_deg > r.max_joint_change_deg + 2
    longer = pp.simulate(composer, T, relaxed=long)
    assert early == pytest.approx(_early_dynamic_torque(composer, longer), rel=0.05)  # 20.1, 20.6
    # Without a relaxation the elbow's wall starts the motion with a spike (~360 N m).
    _, bare, _ = reach(planar, relax_start=False)
    assert bare.relaxation.skipped and np.array_equal(bare.q[0], planar.q0)
    assert _early_dynamic_torque(composer, bare) > 10 * early


def test_a_wall_releases_a_joint_logarithmically_so_a_speed_tolerance_takes_long(planar):
    # Why a relaxation "never converged" by speed: the wrist alone (C elsewhere 0) starts 3 wall
    # lengths inside its upper wall. q_dot = -c K e^{(q - q_max) / D} has no equilibrium nearby:
    # q(t) = q_max - D ln(e^3 + c K t / D), speed D / (t + t_0), so |q_dot| < v takes t ~ D / v.
    wrist, gain, c = 6, 300.0, 1.0
    rom = pp.RomField(planar, gain=gain)
    compliance = np.zeros(planar.nv)
    compliance[wrist] = c
    width = rom.delta[list(rom.ranges.idx_v).index(wrist)]
    upper = planar.model.upperPositionLimit[wrist]
    q = planar.q0.copy()
    q[wrist] = upper - 3 * width
    composer = pp.Composer(planar.with_start(q), [rom], compliance)
    dt = 1e-3
    traj = pp.simulate(composer, 2.0, pp.Integrator("euler", 1e-4), relax_start=False, record_dt=dt)
    t = traj.t - traj.t[0]
    expected = upper - width * np.log(np.exp(3.0) + c * gain * t / width)
    late = t > 0.5
    error = np.abs(traj.q[late, wrist] - expected[late]).max() / width
    assert error < 1e-3, error  # measured: 2e-4 D (Euler's first-order error)
    speed_times_t = -traj.v[late, wrist] * (t[late] + width * np.exp(3.0) / (c * gain))
    np.testing.assert_allclose(speed_times_t, width, rtol=1e-3)  # measured: 2e-4


def test_drift_torque_is_the_mass_matrix_times_the_acceleration_at_rest(talos):
    composer = pp.Composer(talos, [pp.RomField(talos)], pp.compliance_vector(talos))
    rng = np.random.default_rng(3)
    a = rng.normal(size=talos.nv)
    mass = pin.crba(talos.model, talos.model.createData(), talos.q0)
    mass = np.triu(mass) + np.triu(mass, 1).T
    expected = np.abs((mass @ a)[talos.actuated_v_idx]).max()
    zero = np.zeros(talos.nv)
    assert drift_torque(composer, talos.q0, zero, a) == pytest.approx(expected, rel=1e-12)
    assert drift_torque(composer, talos.q0, zero, zero) < 1e-9  # gravity alone is not a drift


def pp_root():
    from conftest import ROOT

    return ROOT


def test_hand_speed_is_numpys_gradient_on_uneven_samples():
    from types import SimpleNamespace

    rng = np.random.default_rng(4)
    for t in (np.linspace(0, 1, 101), np.r_[np.linspace(0, 1, 50), 1.003], np.array([0.0, 0.2])):
        fake = SimpleNamespace(t=t, p_ee=rng.normal(size=(len(t), 3)))
        expected = np.linalg.norm(np.gradient(fake.p_ee, t, axis=0), axis=1)
        np.testing.assert_allclose(pp.Trajectory.hand_speed(fake), expected, rtol=1e-12)


class _Push(pp.Field):
    """A constant torque on one joint (a user field): it drives the joint into its limit."""

    name = "push"

    def __init__(self, joint, torque):
        self.joint, self.torque_nm = joint, torque

    def accumulate(self, state, t, tau, stiffness=None):
        tau[self.joint] += self.torque_nm

    def potential(self, state, t):
        return -self.torque_nm * state.q[self.joint]


@pytest.mark.parametrize("lookahead", [0.0, 0.1])
def test_a_wall_brakes_a_joint_within_its_lookahead(planar, lookahead):
    # The wrist alone moves (C is zero elsewhere), at v0 = C tau = 1.5 rad/s into its upper wall
    # (D = 60 deg / 50). PMP is first order: with the paper's wall (T = 0) the speed falls from v0
    # to 0 within a few D, decelerating by up to v0^2 / (4 D) (at the wall torque tau / 2: exact for
    # q_dot = v0 - (C K) e^{(q - q_max) / D}). A wall on q + T q_dot can brake no faster than
    # |q_ddot| <= |q_dot| / T (differentiate the flow). Both stop where the wall torque balances the
    # push: q_max - D ln(K / tau).
    wrist, push, gain, v0 = 6, 150.0, 300.0, 1.5
    rom = pp.RomField(planar, gain=gain, lookahead=lookahead)
    compliance = np.zeros(planar.nv)
    compliance[wrist] = v0 / push
    composer = pp.Composer(planar, [rom, _Push(wrist, push)], compliance)
    dt = 1e-3
    traj = pp.simulate(
        composer, 2.0, pp.Integrator("implicit", dt), relax_start=False, record_dt=dt
    )
    v, a = traj.v[:, wrist], traj.a[:, wrist]
    width = rom.delta[list(rom.ranges.idx_v).index(wrist)]
    upper = planar.model.upperPositionLimit[wrist]
    assert v.max() == pytest.approx(v0, rel=1e-4)  # (the lower wall adds 1e-5)
    assert traj.q[-1, wrist] == pytest.approx(upper - width * np.log(gain / push), abs=1e-6)
    assert abs(v[-1]) < 1e-5
    paper_peak = v0**2 / (4 * width)  # 26.9 rad/s^2
    if lookahead == 0.0:
        assert -a.min() == pytest.approx(paper_peak, rel=0.03)  # measured: -1.7 %
    else:
        assert np.all(np.abs(a) <= np.abs(v) / lookahead)  # measured: at most 0.87 of the bound
        assert -a.min() < 0.3 * paper_peak  # measured: 7.2 rad/s^2


def test_the_paper_posture_is_what_its_config_comment_says(planar):
    # configs/paper/fig*.yaml: "the hand starts about 0.2 m above the shoulder and 0.4 m in
    # front of it" (forward is +y, up is +z)
    data = planar.model.createData()
    pin.framesForwardKinematics(planar.model, data, planar.q0)
    shoulder = data.oMi[planar.model.getJointId("shoulder")].translation
    hand = data.oMf[planar.ee_frame_id].translation
    assert 0.15 < hand[2] - shoulder[2] < 0.3 and 0.3 < hand[1] - shoulder[1] < 0.5  # 0.23, 0.41


def test_task_relax_false_starts_exactly_at_the_configured_posture():
    from pmp_pin.runner import run

    config = pp.load_config(pp_root() / "configs/paper/fig3.yaml", ["adaptation=null"])
    relaxed = run(config, progress=False)
    note = relaxed.metrics["notes"][0]
    moved = relaxed.trajectory.relaxation
    assert moved.max_joint_change_deg > 2 and moved.max_change_joint in note
    assert f"{moved.max_joint_change_deg:.1f} deg from robot.posture" in note
    exact = run(
        pp.load_config(config.path, ["adaptation=null", "task.relax=false"]), progress=False
    )
    traj = exact.trajectory
    assert np.array_equal(traj.q[0], exact.scenario.robot.q0) and traj.relaxation.skipped
    assert exact.metrics["relaxation"]["skipped"] and exact.metrics["relaxation"]["steps"] == 0
    # the elbow starts in its wall: the note says so, and the torques show the transient
    assert "elbow at 4.7 rad/s" in exact.metrics["notes"][0]
    assert exact.metrics["q_peak_nm"] > 3 * relaxed.metrics["q_peak_nm"]
