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
    robot = planar.with_load(load)
    model = robot.model
    model.gravity.linear = np.array([0.0, 0.0, -G])
    data = model.createData()
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        tau = pin.rnea(model, data, q, np.zeros(7), np.zeros(7))
        np.testing.assert_allclose(tau, pin.computeGeneralizedGravity(model, data, q), atol=1e-10)
        # Pinocchio's joint torque about +x is the closed form's (y-z plane, +x = from y to z).
        np.testing.assert_allclose(tau, planar_gravity_closed_form(q, load), atol=1e-9)


def test_torque_profile_of_a_static_posture_is_the_gravity_torque(planar):
    composer = pp.Composer(planar, [pp.RomField(planar)], pp.compliance_vector(planar))
    prof = torque_profile(composer, static_trajectory(planar, planar.q0))
    expected = planar_gravity_closed_form(planar.q0) * 9.81 / G
    np.testing.assert_allclose(prof.tau, np.tile(expected, (3, 1)), rtol=1e-3)
    np.testing.assert_allclose(prof.tau, prof.tau_static)
    assert prof.q_peak == pytest.approx(np.abs(expected).max(), rel=1e-3)


def test_single_pendulum_against_its_analytic_torque():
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
    data = model.createData()
    rng = np.random.default_rng(2)
    for _ in range(10):
        q, v, a = rng.normal(size=3)
        tau = pin.rnea(model, data, np.array([q]), np.array([v]), np.array([a]))[0]
        # I a + m g l cos(q): the point mass at distance l along the rotating y axis
        analytic = mass * length**2 * a + mass * 9.81 * length * np.cos(q)
        assert tau == pytest.approx(analytic, rel=1e-12, abs=1e-12)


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
        np.testing.assert_allclose(prof.tau[k], mass @ a + nle, atol=1e-9)
    # q_dot and q_ddot are the integrator's own: they integrate back to q.
    dq = np.diff(traj.q, axis=0)
    mid_v = 0.5 * (traj.v[1:] + traj.v[:-1]) * np.diff(traj.t)[:, None]
    assert np.abs(dq - mid_v).max() < 1e-4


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
            np.testing.assert_allclose(ground(data), np.r_[force, moment], atol=1e-9)
            if robot.floating_base:  # the batched free-flyer form gives the same
                tau = pin.rnea(model, data, q, v, a)
                batched = ground.from_base_rows(q[None], tau[None, :6])[0]
                np.testing.assert_allclose(batched, np.r_[force, moment], atol=1e-9)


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
        np.testing.assert_allclose(supplied[:6], tau[:6], atol=1e-7 * np.abs(tau[:6]).max())
        np.testing.assert_allclose(prof.tau[k], (tau - supplied)[robot.actuated_v_idx], atol=1e-9)
        for i, s in enumerate(surfaces):
            assert s.contains(prof.contacts.wrench_contact[k, i], tolerance=1e-6)
    assert prof.base_residual < 1e-7 * np.abs(prof.ground_wrench).max()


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
        np.testing.assert_allclose(prof.tau[k], fixed, atol=1e-9)
    assert prof.base_residual < 1e-9
    assert prof.contact_wrenches.shape == (n, 1, 6)
