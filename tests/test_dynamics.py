"""Inverse dynamics of planned motions: Pinocchio identities, closed forms, contact wrenches."""

import numpy as np
import pinocchio as pin
import pytest
from test_planar7_urdf import L, M

import pmp_pin as pp
from pmp_pin.contact import contact_surface
from pmp_pin.dynamics import GroundWrench, torque_profile
from pmp_pin.simulate import Trajectory

G = 9.81


def planar_gravity_closed_form(q, load=0.0):
    """Static torque of joint i = -g * sum of (mass x horizontal lever) of everything above it.

    With the paper's convention a link's absolute angle is the sum of the joint angles, its CoM at
    its midpoint and the load at the hand tip; the torque a joint must supply to hold the posture is
    ``Q_i = sum_{k >= i} m_k g (y_k - y_joint_i)`` (gravity along -z, y forward).
    """
    a = np.cumsum(q)
    dirs = np.stack([np.cos(a), np.sin(a)], axis=1)
    joints = np.vstack([[0.0, 0.0], np.cumsum(L[:, None] * dirs, axis=0)])
    centers = joints[:-1] + 0.5 * L[:, None] * dirs
    tip = joints[-1]
    tau = np.zeros(7)
    for i in range(7):
        lever = centers[i:, 0] - joints[i, 0]
        tau[i] = G * (M[i:] @ lever + load * (tip[0] - joints[i, 0]))
    return tau


def static_trajectory(robot, q, n=3):
    nv = robot.nv
    return Trajectory(
        t=np.linspace(0, 1, n),
        q=np.tile(q, (n, 1)),
        v=np.zeros((n, nv)),
        a=np.zeros((n, nv)),
        p_ee=np.zeros((n, 3)),
        p_target=np.zeros((n, 3)),
        com=np.zeros((n, 3)),
        com_margin=None,
        foot_drift=None,
        goal=np.zeros(3),
        start=np.zeros(3),
        final_torques={},
        field_torques=None,
        integrator=pp.Integrator(),
        steps=n,
    )


@pytest.mark.parametrize("load", [0.0, 20.0, 40.0])
def test_planar_gravity_torques_match_the_closed_form(planar, load):
    # The shipped URDF is the paper's body: Pinocchio's gravity torques on it are the closed form
    # (measured: 3e-13 N m of up to 640 N m). Gravity is Pinocchio's default, the closed form's G.
    model = pin.Model(planar.with_load(load).model)  # a copy: the fixture is shared
    np.testing.assert_array_equal(model.gravity.linear, [0.0, 0.0, -G])
    data = model.createData()
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        tau = pin.computeGeneralizedGravity(model, data, q)
        # Pinocchio's joint torque about +x is the closed form's (y-z plane, +x = from y to z).
        expected = planar_gravity_closed_form(q, load)
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-14 * np.abs(expected).max())


def test_torque_profile_of_a_static_posture_is_the_gravity_torque(planar):
    # measured: 5e-16 relative
    composer = pp.Composer(planar, [pp.RomField(planar)], pp.compliance_vector(planar))
    prof = torque_profile(composer, static_trajectory(planar, planar.q0))
    expected = planar_gravity_closed_form(planar.q0)
    np.testing.assert_allclose(prof.tau, np.tile(expected, (3, 1)), rtol=1e-14, atol=0)
    np.testing.assert_allclose(prof.tau, prof.tau_static, rtol=1e-14, atol=0)
    assert prof.q_peak == pytest.approx(np.abs(expected).max(), rel=1e-14, abs=0)


def pendulum():
    """A point mass [kg] on a massless rod [m] swinging about x, as a pmp_pin Robot."""
    model = pin.Model()
    length, mass = 0.8, 3.0
    jid = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "swing")
    model.appendBodyToJoint(
        jid, pin.Inertia(mass, np.array([0, length, 0]), np.zeros((3, 3))), pin.SE3.Identity()
    )
    model.addFrame(
        pin.Frame(
            "tip", jid, 0, pin.SE3(np.eye(3), np.array([0, length, 0])), pin.FrameType.OP_FRAME
        )
    )
    model.lowerPositionLimit = np.array([-np.pi])
    model.upperPositionLimit = np.array([np.pi])
    return pp.Robot.from_model(model, "tip", task_axes="yz"), length, mass


def test_single_pendulum_torques_and_ground_wrench_in_closed_form():
    # torque_profile on a pendulum: tau = m l^2 a + m g l cos(q), its static part m g l cos(q),
    # and the ground wrench F = m p_ddot - m g_vec, M = p x F with p = l (0, cos q, sin q).
    # measured: 7e-15 N m, 7e-15 N / N m
    robot, length, mass = pendulum()
    composer = pp.Composer(robot, [pp.RomField(robot)], pp.compliance_vector(robot))
    rng = np.random.default_rng(2)
    n = 10
    q, v, a = rng.normal(size=(3, n))
    traj = static_trajectory(robot, robot.q0, n)
    traj.q, traj.v, traj.a = q[:, None], v[:, None], a[:, None]
    prof = torque_profile(composer, traj)
    gravity = mass * G * length * np.cos(q)
    np.testing.assert_allclose(prof.tau[:, 0], mass * length**2 * a + gravity, rtol=0, atol=5e-14)
    np.testing.assert_allclose(prof.tau_static[:, 0], gravity, rtol=0, atol=5e-14)
    p = length * np.column_stack([0 * q, np.cos(q), np.sin(q)])
    p_ddot = length * np.column_stack(
        [0 * q, -np.sin(q) * a - np.cos(q) * v**2, np.cos(q) * a - np.sin(q) * v**2]
    )
    force = mass * p_ddot + mass * np.array([0.0, 0.0, G])
    np.testing.assert_allclose(
        prof.ground_wrench, np.column_stack([force, np.cross(p, force)]), rtol=0, atol=5e-14
    )


def test_planned_motion_torques_obey_the_equations_of_motion(planar):
    composer = pp.Composer(
        planar,
        [
            pp.FocalField(planar, 1.0, offset=np.array([0.2, -0.2])),
            pp.RomField(planar),
        ],
        pp.compliance_vector(planar),
    )
    traj = pp.simulate(composer, 1.0)
    prof = torque_profile(composer, traj)
    model = planar.model
    data = model.createData()
    for k in range(0, len(traj.t), 37):
        q, v, a = traj.q[k], traj.v[k], traj.a[k]
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        nle = pin.nonLinearEffects(model, data, q, v)
        # measured: 8e-14 N m of up to 70 N m
        np.testing.assert_allclose(prof.tau[k], mass @ a + nle, rtol=0, atol=2e-12)
    # q_dot and q_ddot are the integrator's own: they integrate back to q (the trapezoid rule
    # over a sample interval; measured: 3e-7 rad of steps up to 1.2e-3 rad).
    dq = np.diff(traj.q, axis=0)
    mid_v = 0.5 * (traj.v[1:] + traj.v[:-1]) * np.diff(traj.t)[:, None]
    assert np.abs(dq - mid_v).max() < 1e-5


SOLE = np.array([[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]])  # [m] a 20 x 10 cm sole
SAMPLE_FEET = ("lleg_effector_body", "rleg_effector_body")
# The sample humanoid's foot frames point their x axis down: the sole (world x, y) is (0, -y, x).
SAMPLE_SOLE = np.column_stack([np.zeros(4), -SOLE[:, 1], SOLE[:, 0]])


def sample_humanoid_motion(robot, n=6, scale=0.1, seed=8):
    """A standing sample humanoid (feet on z = 0) moving slightly: random v and a."""
    rng = np.random.default_rng(seed)
    model, data = robot.model, robot.model.createData()
    q = robot.q0.copy()
    pin.framesForwardKinematics(model, data, q)
    q[2] -= np.mean([data.oMf[robot.frame_id(f)].translation[2] for f in SAMPLE_FEET])
    traj = static_trajectory(robot, q, n)
    traj.v = rng.normal(scale=scale, size=(n, model.nv))
    traj.a = rng.normal(scale=scale, size=(n, model.nv))
    traj.v[:, :6] = traj.a[:, :6] = 0.0  # the pelvis still: the feet stay on the ground
    return traj


def test_ground_wrench_is_the_rate_of_momentum_minus_gravity(humanoid, planar):
    # The RNEA pass's ground wrench equals the centroidal balance d(h)/dt - m g (both robots).
    for robot in (humanoid, planar):
        model, data, check = robot.model, robot.model.createData(), robot.model.createData()
        rng = np.random.default_rng(3)
        ground = GroundWrench(model)
        for _ in range(4):
            q = pin.integrate(model, robot.q0, rng.normal(scale=0.3, size=model.nv))
            v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
            pin.rnea(model, data, q, v, a)
            pin.computeCentroidalMomentumTimeVariation(model, check, q, v, a)
            mass = pin.computeTotalMass(model)
            force = check.dhg.linear - mass * model.gravity.linear
            moment = check.dhg.angular + np.cross(check.com[0], force)
            # measured: 6e-14 of up to 230 N, N m
            np.testing.assert_allclose(ground(data), np.r_[force, moment], rtol=0, atol=2e-12)
            if robot.floating_base:  # the batched free-flyer form gives the same
                tau = pin.rnea(model, data, q, v, a)
                batched = ground.from_base_rows(q[None], tau[None, :6])[0]
                np.testing.assert_allclose(batched, np.r_[force, moment], rtol=0, atol=2e-12)


def test_contact_split_torques_and_wrenches_reproduce_rnea(humanoid):
    # tau + sum_i J_i^T w_i == rnea on every row: zero base rows (the feet balance the base),
    # the actuated rows the profile's torques; and the feet's wrenches lie in their cones.
    robot = humanoid
    surfaces = [contact_surface(robot, f, SAMPLE_SOLE, 0.7) for f in SAMPLE_FEET]
    traj = sample_humanoid_motion(robot)
    composer = pp.Composer(robot, [pp.RomField(robot)], pp.compliance_vector(robot))
    prof = torque_profile(composer, traj, surfaces=surfaces)
    assert prof.contacts.feasible.all()
    model, data = robot.model, robot.model.createData()
    for k in range(len(traj.t)):
        tau = pin.rnea(model, data, traj.q[k], traj.v[k], traj.a[k])
        pin.computeJointJacobians(model, data, traj.q[k])
        pin.updateFramePlacements(model, data)
        supplied = sum(
            pin.getFrameJacobian(model, data, s.frame_id, pin.LOCAL_WORLD_ALIGNED).T
            @ prof.contact_wrenches[k, i]
            for i, s in enumerate(surfaces)
        )
        # the split's balance: WrenchDistributor.BALANCE (1e-10 relative; measured 2e-15 N)
        scale = np.abs(tau[:6]).max()
        np.testing.assert_allclose(supplied[:6], tau[:6], rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(
            prof.tau[k], (tau - supplied)[robot.actuated_v_idx], rtol=0, atol=1e-12
        )
        for i, s in enumerate(surfaces):
            assert s.contains(prof.contacts.wrench_contact[k, i], tolerance=1e-6)
    assert prof.base_residual < 1e-10 * np.abs(prof.ground_wrench).max()


def test_single_support_reduces_to_the_fixed_base_answer(planar):
    # The planar body with a free-flyer root standing on its foot (single support) moves exactly
    # like the fixed-base body when the foot does not move: its joint torques must be the same.
    from conftest import PLANAR_URDF

    floating = pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", floating_base=True, task_axes="yz")
    rng = np.random.default_rng(9)
    n = 4
    q = np.tile(floating.q0, (n, 1))
    v, a = np.zeros((n, 13)), np.zeros((n, 13))
    lo, hi = planar.model.lowerPositionLimit, planar.model.upperPositionLimit
    q[:, 7:] = rng.uniform(lo, hi, size=(n, 7))
    v[:, 6:] = rng.normal(size=(n, 7))
    a[:, 6:] = rng.normal(size=(n, 7))
    traj = static_trajectory(floating, floating.q0, n)
    traj.q, traj.v, traj.a = q, v, a
    composer = pp.Composer(floating, [pp.RomField(floating)], pp.compliance_vector(floating))
    prof = torque_profile(composer, traj, feet=["foot"])
    data = planar.model.createData()
    for k in range(n):
        fixed = pin.rnea(planar.model, data, q[k, 7:], v[k, 6:], a[k, 6:])
        np.testing.assert_allclose(prof.tau[k], fixed, rtol=0, atol=1e-12)  # measured: 0
    assert prof.base_residual < 2e-12  # measured: 6e-14 N m
    assert prof.contact_wrenches.shape == (n, 1, 6)
