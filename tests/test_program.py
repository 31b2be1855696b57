"""The compiled program of the built-in fields against the fields evaluated one by one."""

import numpy as np
import pytest
from conftest import random_q
from test_fields import fields_for

import pmp_pin as pp
from pmp_pin.fields.orientation import OrientationField


class Spring(pp.Field):
    """A user field (no terms): a joint-space spring toward the start posture."""

    name = "spring"

    def __init__(self, robot, gain=5.0):
        self.gain, self.q0, self.robot = gain, robot.q0.copy(), robot

    def accumulate(self, state, t, tau, stiffness=None):
        import pinocchio as pin

        tau -= self.gain * pin.difference(self.robot.model, self.q0, state.q)
        if stiffness is not None:
            stiffness += self.gain * np.eye(len(tau))

    def potential(self, state, t):
        return 0.0


def one_by_one(composer, t):
    """Torque and stiffness summed field by field through Field.accumulate."""
    nv = composer.robot.nv
    tau, stiffness = np.zeros(nv), np.zeros((nv, nv))
    for f in composer.fields:
        f.accumulate(composer.state, t, tau, stiffness)
    return tau, stiffness


@pytest.fixture(params=["planar", "humanoid", "talos"])
def robot(request):
    return request.getfixturevalue(request.param)


@pytest.mark.parametrize("with_user_field", [False, True])
def test_program_gives_the_fields_torque_stiffness_and_step(robot, with_user_field):
    fields = [f for f in fields_for(robot) if not isinstance(f, OrientationField)]
    if robot.floating_base is False:  # the paper's balance force at the pelvis (a frame term)
        fields[-1] = pp.ComField(robot, fields[-1].support, frame="pelvis_center")
    if with_user_field:
        fields.append(Spring(robot))
    composer = pp.Composer(robot, fields, pp.compliance_vector(robot))
    composer.start(robot.q0)
    assert composer.program is not None
    assert len(composer.program.fields) == len(fields) - with_user_field
    rng = np.random.default_rng(17)
    for _ in range(4):
        q, t = random_q(robot, rng), rng.uniform(-0.1, 1.2)  # before, during and after the motion
        composer.state.update(q)
        tau_ref, stiff_ref = one_by_one(composer, t)
        scale = np.abs(tau_ref).max()
        tau, stiff = composer.linearize(t)
        np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(stiff, stiff_ref, rtol=0, atol=1e-12 * np.abs(stiff_ref).max())
        np.testing.assert_allclose(composer.torque(t), tau_ref, rtol=0, atol=1e-12 * scale)
        c = composer.compliance
        vel_scale = np.abs(c * tau_ref).max()
        np.testing.assert_allclose(composer.velocity(t), c * tau_ref, atol=1e-12 * vel_scale)
        dq, largest = composer.euler_step(t, 1e-4)
        np.testing.assert_allclose(dq, 1e-4 * c * tau_ref, rtol=0, atol=1e-16 * vel_scale)
        assert largest == np.abs(dq).max()
        # The fused step solves (I + dt C K) dq = dt C tau with those very tau and K.
        dt = 5e-3
        dq, largest = composer.implicit_step(t, dt)
        lhs = np.eye(robot.nv) + dt * c[:, None] * stiff_ref
        rhs = dt * c * tau_ref
        residual = np.abs(lhs @ dq - rhs).max()
        assert residual <= 1e-12 * (np.abs(lhs).max() * np.abs(dq).max() + np.abs(rhs).max())
        assert largest == pytest.approx(np.abs(dq).max())


def test_a_restarted_target_repacks_the_program(planar):
    focal = pp.FocalField(planar, 1.0, offset=np.array([0.2, 0.0]))
    composer = pp.Composer(planar, [focal, pp.RomField(planar)], pp.compliance_vector(planar))
    composer.start(planar.q0)
    before = composer.torque(0.5)
    q = random_q(planar, np.random.default_rng(2))
    composer.state.update(q)
    focal.start(composer.state, 0.0)  # behind the composer's back: the target now starts at q
    tau, _ = composer.linearize(0.0)  # at t0 the target sits at the hand: only the walls push
    walls, _ = pp.RomField(planar).linearize(composer.state, 0.0)
    np.testing.assert_allclose(tau, walls, atol=1e-9)
    assert not np.allclose(before, composer.torque(0.5))


def test_singular_step_is_reported_as_nan(planar):
    composer = pp.Composer(planar, [pp.RomField(planar)], pp.compliance_vector(planar))
    composer.start(planar.q0)
    composer.state.update(np.full(planar.nq, np.nan))
    dq, largest = composer.implicit_step(0.0, 5e-3)
    assert np.isnan(largest) and np.all(np.isnan(dq))


@pytest.mark.parametrize("with_user_field", [False, True])
def test_walls_that_look_ahead_solve_for_their_own_velocity(robot, with_user_field):
    # Walls on x + T x_dot make the flow depend on its velocity; linearised around the last step's
    # velocity v, the implicit step is (I + dt C K + C T K_w) dq = dt C (tau + T K_w v) and the
    # explicit velocity (I + C T K_w) q_dot = C (tau + T K_w v), with tau and K_w at x + T v.
    base = [f for f in fields_for(robot) if not isinstance(f, OrientationField | pp.RomField)]
    com = base.pop()
    frame = None if robot.floating_base else "pelvis_center"
    walls = [
        pp.RomField(robot, gain=300.0, sharpness=10.0, lookahead=0.2),
        pp.ComField(robot, com.support, gain=400.0, sharpness=5.0, frame=frame, lookahead=0.3),
    ]
    fields = base + walls + ([Spring(robot)] if with_user_field else [])
    composer = pp.Composer(robot, fields, pp.compliance_vector(robot))
    composer.start(robot.q0)
    assert composer.program.has_lookahead
    rng = np.random.default_rng(23)
    nv = robot.nv
    for _ in range(3):
        q, t = random_q(robot, rng), rng.uniform(0.0, 1.0)
        composer.state.update(q)
        v = rng.normal(scale=0.3, size=nv)
        composer.state.velocity[:] = v
        tau_ref, stiff_ref = one_by_one(composer, t)  # each field at x + T v
        damping = np.zeros((nv, nv))
        for f in walls:
            damping += f.lookahead * f.linearize(composer.state, t)[1]
        rhs = tau_ref + damping @ v
        c = composer.compliance
        dt = 5e-3
        dq, _ = composer.implicit_step(t, dt)
        lhs = np.eye(nv) + c[:, None] * (dt * stiff_ref + damping)
        residual = np.abs(lhs @ dq - dt * c * rhs).max()
        assert residual <= 1e-11 * (
            np.abs(lhs).max() * np.abs(dq).max() + dt * np.abs(c * rhs).max()
        )
        np.testing.assert_allclose(composer.tau, tau_ref, atol=1e-12 * np.abs(tau_ref).max())
        vel = composer.velocity(t)
        lhs = np.eye(nv) + c[:, None] * damping
        residual = np.abs(lhs @ vel - c * rhs).max()
        assert residual <= 1e-11 * (np.abs(lhs).max() * np.abs(vel).max() + np.abs(c * rhs).max())
        # Walls on the present state (the relaxation) solve the ordinary step.
        composer.look_ahead = False
        composer.state.velocity[:] = 0.0
        tau0, stiff0 = one_by_one(composer, t)
        composer.state.velocity[:] = v
        dq, _ = composer.implicit_step(t, dt)
        lhs = np.eye(nv) + dt * c[:, None] * stiff0
        residual = np.abs(lhs @ dq - dt * c * tau0).max()
        assert residual <= 1e-11 * (
            np.abs(lhs).max() * np.abs(dq).max() + dt * np.abs(c * tau0).max()
        )
        composer.look_ahead = True
