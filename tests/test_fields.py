"""Every field on the planar body and on floating-base humanoids: torques against potentials."""

import numpy as np
import pinocchio as pin
import pytest
from conftest import SUPPORT, numeric_gradient, random_q

import pmp_pin as pp
from pmp_pin.fields.orientation import OrientationField


def fields_for(robot):
    """Every conservative field, set up on ``robot`` (its start posture)."""
    out = [
        pp.FocalField(robot, 1.0, offset=np.full(len(robot.task_axes), 0.1), stiffness=2000.0),
        pp.RomField(robot, gain=300.0, sharpness=10.0),  # soft walls: gradients visible mid-range
        OrientationField(robot, 1.0, rpy_deg=(20.0, -10.0, 30.0), stiffness=50.0),
    ]
    if robot.floating_base:
        feet = [f for f in robot.frame_names if f.endswith(("leg_effector_body", "sole_link"))][:2]
        out.append(pp.FootAnchorField(robot, feet, stiffness=1e4, rotational_stiffness=1e3))
        state = pp.RobotState(robot)
        c = state.com[:2]
        support = pp.Support.polygon(c + 0.08 * np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]))
    else:
        support = pp.Support.interval(1, *SUPPORT)
    out.append(pp.ComField(robot, support, gain=400.0, sharpness=5.0))
    return out


@pytest.fixture(params=["planar", "humanoid", "talos"])
def robot(request):
    return request.getfixturevalue(request.param)


def test_torque_is_minus_gradient_of_potential(robot):
    rng = np.random.default_rng(3)
    for field in fields_for(robot):
        state = pp.RobotState(robot)
        field.start(state, 0.0)
        for _ in range(3):
            q = random_q(robot, rng)
            t = rng.uniform(0.0, 1.0)
            state.update(q)
            tau = field.torque(state, t)
            assert tau.shape == (robot.nv,)
            grad = numeric_gradient(robot, field, state, q, t)
            scale = max(1.0, np.abs(tau).max())
            # measured: central differences (h = 1e-6) within 8e-8 x scale
            np.testing.assert_allclose(tau, -grad, rtol=0, atol=2e-6 * scale, err_msg=field.name)
            tau_lin, _ = field.linearize(state, t)
            np.testing.assert_allclose(tau_lin, tau, atol=1e-12 * scale)


def test_stiffness_is_symmetric_positive_semidefinite(robot):
    rng = np.random.default_rng(4)
    for field in fields_for(robot):
        state = pp.RobotState(robot)
        field.start(state, 0.0)
        state.update(random_q(robot, rng))
        _, stiff = field.linearize(state, 0.5)
        np.testing.assert_allclose(stiff, stiff.T, atol=1e-9 * max(1, np.abs(stiff).max()))
        assert np.linalg.eigvalsh(stiff).min() > -1e-9 * max(1, np.abs(stiff).max()), field.name


def test_rom_stiffness_is_the_exact_derivative(planar):
    field = pp.RomField(planar)
    state = pp.RobotState(planar)
    q = planar.q0.copy()
    q[0] = planar.model.upperPositionLimit[0] - 0.01  # ankle close to its wall
    state.update(q)
    _, stiff = field.linearize(state, 0.0)
    h = 1e-7
    for k in range(planar.nv):
        dq = np.zeros(planar.nv)
        dq[k] = h
        up = field.torque(state.update(q + dq), 0)
        down = field.torque(state.update(q - dq), 0)
        # measured: within 8e-10 of each column's largest entry (up to 9e3 N m/rad)
        scale = np.abs(stiff[:, k]).max()
        np.testing.assert_allclose(
            -(up - down) / (2 * h), stiff[:, k], rtol=0, atol=2e-8 * scale + 1e-12
        )


def test_rom_torque_is_minus_plus_gain_at_limits_and_zero_mid_range(planar):
    gain, k = 300.0, 50.0
    field = pp.RomField(planar, gain=gain, sharpness=k)
    state = pp.RobotState(planar)
    lo, hi = planar.model.lowerPositionLimit, planar.model.upperPositionLimit
    for i in range(planar.nv):
        for value, expected in ((hi[i], -gain), (lo[i], gain), (0.5 * (lo[i] + hi[i]), 0.0)):
            q = 0.5 * (lo + hi)
            q[i] = value
            tau = field.torque(state.update(q), 0.0)
            # (1 - e^-k) K at a limit (e^-50 = 2e-22), the two walls cancel mid-range
            # (measured: 2e-12 N m)
            assert tau[i] == pytest.approx(expected, abs=gain * 2e-13), (i, value)
            assert np.abs(np.delete(tau, i)).max() < gain * 2e-13


def test_rom_skips_joints_without_finite_limits(humanoid):
    field = pp.RomField(humanoid)
    assert len(field.ranges.names) == humanoid.n_actuated  # every revolute joint has limits
    assert np.all(field.ranges.idx_v >= 6)  # never the floating base
    state = pp.RobotState(humanoid)
    assert np.all(field.torque(state, 0.0)[:6] == 0.0)


def test_com_force_is_plus_minus_gain_at_interval_ends_and_pushes_inward(planar):
    gain = 400.0
    field = pp.ComField(
        planar, pp.Support.interval(1, *SUPPORT), gain=gain, sharpness=50.0, frame="pelvis_center"
    )
    state = pp.RobotState(planar)

    class Fake:  # a state whose CoM we set directly
        def __init__(self, y):
            self.com = np.array([0.0, y, 1.0])

        def view_com(self):
            return self.com

    lo, hi = SUPPORT
    assert field.force(Fake(hi))[0] == pytest.approx(-gain, rel=1e-6)  # backward at the toes
    assert field.force(Fake(lo))[0] == pytest.approx(gain, rel=1e-6)  # forward at the heel
    assert abs(field.force(Fake(0.5 * (lo + hi)))[0]) < 1e-8 * gain
    for y in np.linspace(lo - 0.01, hi + 0.01, 41):
        f = field.force(Fake(y))[0]
        assert np.sign(f) == np.sign(0.5 * (lo + hi) - y) or abs(f) < 1e-6
    # The paper applies F_c horizontally at the pelvis centre: tau = J_c^T F_c.
    state.update(planar.q0)
    jac = state.frame_jacobian(planar.frame_id("pelvis_center"))[1]
    np.testing.assert_allclose(field.torque(state, 0.0), jac * field.force(state)[0])
    assert np.all(field.torque(state, 0.0)[3:] == 0.0)  # only ankle, knee, hip


def test_com_field_at_the_com_is_conservative_in_a_polygon(humanoid):
    rng = np.random.default_rng(5)
    state = pp.RobotState(humanoid)
    c = state.com[:2]
    square = pp.Support.polygon(c + 0.05 * np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]))
    field = pp.ComField(humanoid, square, gain=400.0, sharpness=4.0)
    for _ in range(3):
        dq = np.zeros(humanoid.nv)
        dq[6:] = rng.normal(scale=0.05, size=humanoid.nv - 6)
        q = pin.integrate(humanoid.model, humanoid.q0, dq)
        state.update(q)
        assert abs(field.margin(state)) < 0.05  # near the walls, where the field is strong
        tau = field.torque(state, 0.0)
        grad = numeric_gradient(humanoid, field, state, q, 0.0)
        # measured: 3e-10 x max |tau|
        np.testing.assert_allclose(tau, -grad, rtol=0, atol=1e-8 * np.abs(tau).max())


def test_foot_anchor_holds_and_pulls_back(talos):
    field = pp.FootAnchorField(talos, ["left_sole_link", "right_sole_link"])
    state = pp.RobotState(talos)
    field.start(state, 0.0)
    assert field.drift(state) == 0.0
    assert np.abs(field.torque(state, 0.0)).max() < 1e-9
    dq = np.zeros(talos.nv)
    dq[2] = 1e-3  # lift the base by 1 mm: both feet rise, the springs pull down
    state.update(pin.integrate(talos.model, talos.q0, dq))
    # a translation moves the springs exactly (measured: 1e-13 relative)
    assert field.drift(state) == pytest.approx(1e-3, rel=2e-12, abs=0)
    assert field.torque(state, 0.0)[2] == pytest.approx(
        -2 * field.stiffness * 1e-3, rel=2e-12, abs=0
    )


@pytest.mark.parametrize("short_of_pi", [1e-3, 1e-6, 1e-9])
def test_orientation_target_follows_the_geodesic_near_a_half_turn(humanoid, short_of_pi):
    # A target rotation pi - delta away (about a slanted axis): the moving target must follow the
    # short geodesic R0 exp(rho(d) theta k) (SciPy's rotation vector), arrive exactly, and the
    # error and the potential see the angle theta, not 2 pi - theta.
    from scipy.spatial.transform import Rotation

    from pmp_pin.moving_target import rho

    axis = np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])
    theta = np.pi - short_of_pi
    rpy = Rotation.from_rotvec(theta * axis).as_euler("xyz", degrees=True)  # extrinsic = pin's rpy
    field = OrientationField(humanoid, 2.0, rpy_deg=tuple(rpy), stiffness=50.0)
    state = pp.RobotState(humanoid)
    field.start(state, 0.0)
    r0 = state.frame_rotation(field.frame_id)
    rotvec = Rotation.from_matrix(r0.T @ field.goal).as_rotvec()  # the step in the frame's axes
    assert np.linalg.norm(rotvec) == pytest.approx(theta, rel=1e-15, abs=0)
    for t in (0.0, 0.5, 1.0, 1.5, 2.0):
        expected = r0 @ Rotation.from_rotvec(rho(t / 2.0) * rotvec).as_matrix()
        np.testing.assert_allclose(field.target(t), expected, atol=1e-15 * 4)
    np.testing.assert_allclose(field.target(2.0), field.goal, atol=1e-15 * 4)
    assert field.error(state, 0.0) == pytest.approx(theta, rel=1e-15, abs=0)
    assert field.potential(state, 2.0) == pytest.approx(0.5 * 50.0 * theta**2, rel=1e-14, abs=0)


def test_focal_field_pulls_the_hand_toward_the_moving_target(planar):
    field = pp.FocalField(
        planar, 1.0, offset=np.array([0.3, 0.0]), stiffness=1000.0, max_force=None
    )
    state = pp.RobotState(planar)
    field.start(state, 0.0)
    np.testing.assert_allclose(field.force(state, 0.0), 0.0, atol=1e-12)
    np.testing.assert_allclose(field.force(state, 1.0), [300.0, 0.0], atol=1e-9)
    jac = state.frame_jacobian(planar.ee_frame_id)[1:3]
    np.testing.assert_allclose(field.torque(state, 1.0), jac.T @ [300.0, 0.0])


def test_focal_pull_saturates_at_max_force_and_stays_conservative(planar):
    field = pp.FocalField(
        planar, 1.0, offset=np.array([0.3, 0.0]), stiffness=1000.0, max_force=50.0
    )
    state = pp.RobotState(planar)
    field.start(state, 0.0)
    np.testing.assert_allclose(field.force(state, 0.5), [50.0 * 1.0, 0.0], atol=1e-9)  # 150 N > 50
    np.testing.assert_allclose(
        field.force(state, 0.01), 1000.0 * (field.target.position(0.01) - field.position(state))
    )
    grad = numeric_gradient(planar, field, state, planar.q0, 0.5)
    np.testing.assert_allclose(field.torque(state, 0.5), -grad, rtol=0, atol=2e-7)  # 7e-9


def test_a_wall_that_looks_ahead_acts_on_the_extrapolated_state(planar, talos):
    # At velocity v the joint walls are the paper's walls at q + T v, the CoM walls the paper's
    # at c + T J_com v; at rest they are the paper's.
    rng = np.random.default_rng(8)
    q = random_q(planar, rng)
    v = rng.normal(scale=0.5, size=planar.nv)
    state, shifted = pp.RobotState(planar), pp.RobotState(planar)
    state.update(q)
    state.velocity[:] = v
    rom = pp.RomField(planar, sharpness=10.0, lookahead=0.2)
    paper = pp.RomField(planar, sharpness=10.0)
    shifted.update(q + 0.2 * v)
    np.testing.assert_allclose(rom.torque(state, 0.0), paper.torque(shifted, 0.0), rtol=1e-12)
    assert rom.potential(state, 0.0) == pytest.approx(paper.potential(shifted, 0.0), rel=1e-12)
    state.velocity[:] = 0.0
    np.testing.assert_allclose(rom.torque(state, 0.0), paper.torque(state, 0.0), rtol=1e-12)
    st = pp.RobotState(talos)
    c = st.com[:2]
    square = pp.Support.polygon(c + 0.05 * np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]))
    look = pp.ComField(talos, square, sharpness=5.0, lookahead=0.3)
    v = rng.normal(scale=0.2, size=talos.nv)
    st.velocity[:] = v
    xi = st.com[:2] + 0.3 * (st.com_jacobian[:2] @ v)
    np.testing.assert_allclose(look.ground_point(st), xi, rtol=1e-12)
    weights = np.exp((xi @ square.normals.T - square.offsets) / look.delta)
    force = -look.gain * (weights @ square.normals)
    np.testing.assert_allclose(look.force(st), force, rtol=1e-12)
    np.testing.assert_allclose(look.torque(st, 0.0), st.com_jacobian[:2].T @ force, rtol=1e-10)
