"""The compiled program of the built-in fields against the fields evaluated one by one.

And its tables: terms packed by pmp_pin.program and read back with the kernels' own readers
(pmp_pin.kernels.dispatch), through the one schema of pmp_pin.kernels.layout.
"""

import numpy as np
import pytest
from conftest import random_q
from scipy.spatial.transform import Rotation
from test_fields import fields_for

import pmp_pin as pp
from pmp_pin import terms
from pmp_pin.fields.orientation import OrientationField
from pmp_pin.kernels.dispatch import anchor_row, attract_row, piece_row, support_row, wall_row
from pmp_pin.kernels.layout import EDGE, FLOAT_WIDTH, INT_WIDTH, KIND, PIECE, SUPPORT, WALL
from pmp_pin.program import MIN_FRAMES, Program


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
    assert len(composer._program.fields) == len(fields) - with_user_field
    rng = np.random.default_rng(17)
    for _ in range(4):
        q, t = random_q(robot, rng), rng.uniform(-0.1, 1.2)  # before, during and after the motion
        composer.state.update(q)
        tau_ref, stiff_ref = one_by_one(composer, t)
        scale = np.abs(tau_ref).max()
        tau, stiff = composer.linearize(t)
        np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(stiff, stiff_ref, rtol=0, atol=1e-12 * np.abs(stiff_ref).max())
        alone = sum(f.torque(composer.state, t) for f in composer.fields)  # torque-only calls
        np.testing.assert_allclose(alone, tau_ref, rtol=0, atol=1e-12 * scale)
        c = composer.compliance
        vel_scale = np.abs(c * tau_ref).max()
        velocity = composer.euler_step(t, 1.0)[0]
        np.testing.assert_allclose(velocity, c * tau_ref, rtol=0, atol=1e-12 * vel_scale)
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
    before = composer.linearize(0.5)[0].copy()
    q = random_q(planar, np.random.default_rng(2))
    composer.state.update(q)
    focal.start(composer.state, 0.0)  # behind the composer's back: the target now starts at q
    tau, _ = composer.linearize(0.0)  # at t0 the target sits at the hand: only the walls push
    walls, _ = pp.RomField(planar).linearize(composer.state, 0.0)
    np.testing.assert_allclose(tau, walls, atol=1e-9)
    assert not np.allclose(before, composer.linearize(0.5)[0])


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
    assert composer._program.has_lookahead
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
        vel = composer.euler_step(t, 1.0)[0]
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


# ---------------------------------------------------------------------- the tables' layout
class Terms(pp.Field):
    """A field that is only its terms (the packer reads nothing else)."""

    def __init__(self, terms, name="terms"):
        self._terms, self.name = terms, name

    def terms(self):
        return self._terms

    def accumulate(self, state, t, tau, stiffness=None):  # pragma: no cover - never evaluated
        raise AssertionError

    def potential(self, state, t):  # pragma: no cover
        raise AssertionError


def all_kinds(robot):
    """One term of every kind, with the widest values the tables hold (three axes)."""
    rng = np.random.default_rng(4)
    hand, pelvis = robot.frame_id("hand_tip"), robot.frame_id("pelvis_center")
    sequence = pp.SequenceTarget.build(
        np.array([0.1, 0.2, 0.3]),
        [pp.Segment(0.4, offset=[0.1, 0.0, -0.1]), pp.Segment(0.3, offset=[0.0, 0.2, 0.05])],
        0.1,
    )
    n = 5
    return [
        terms.Attract(hand, np.array([2, 0, 1]), sequence, 2000.0, 0.0025, 100.0),
        terms.Walls(
            np.array([0, 3]),
            np.array([0, 3]),
            rng.normal(size=2),
            rng.uniform(1, 9, 2),
            7.0,
            rng.uniform(1, 9, 2),
            0.2,
        ),
        terms.SupportWalls(
            None, np.array([0, 1, 2]), rng.normal(size=(n, 3)), rng.normal(size=n), 20.0, 400.0, 0.3
        ),
        terms.SupportWalls(
            pelvis, np.array([1]), np.array([[1.0], [-1.0]]), np.array([0.25, 0.05]), 30.0, 400.0
        ),
        terms.Anchor(
            pelvis, rng.normal(size=3), Rotation.random(random_state=5).as_matrix(), 3e5, 3e4
        ),
    ]


def test_packed_terms_read_back_through_the_kernels_readers(planar):
    # pack -> unpack with the very readers program_add uses: every value where the schema says.
    kinds = all_kinds(planar)
    program = Program(pp.RobotState(planar), [Terms(kinds)])
    ints, floats, frames = program.ints, program.floats, program.frame_ids
    attract, walls, com, pelvis, anchor = kinds
    r = 0
    slot, axes, start, delta, k_e, e_sat2, f_max, t0, duration, pieces = attract_row(
        ints, floats, r
    )
    first, *rest = attract.target.pieces
    assert frames[slot] == attract.frame_id and axes.tolist() == [2, 0, 1] and pieces == len(rest)
    assert start.tolist() == first.start.tolist() and delta.tolist() == first.delta.tolist()
    assert (k_e, e_sat2, f_max, t0, duration) == (2000.0, 0.0025, 100.0, first.t0, first.duration)
    for piece in rest:
        r += 1
        assert ints[r, KIND] == PIECE
        p_delta, p_t0, p_duration = piece_row(floats, r, 3)
        assert p_delta.tolist() == piece.delta.tolist() and (p_t0, p_duration) == (
            piece.t0,
            piece.duration,
        )
    for j in range(2):
        r += 1
        assert ints[r, KIND] == WALL
        iq, iv, mid, inv_delta, gain, stiffness, lookahead = wall_row(ints, floats, r)
        assert (iq, iv, gain, lookahead) == (walls.idx_q[j], walls.idx_v[j], 7.0, 0.2)
        assert (mid, inv_delta, stiffness) == (
            walls.mid[j],
            walls.inv_delta[j],
            walls.stiffness_scale[j],
        )
    for term in (com, pelvis):
        r += 1
        assert ints[r, KIND] == SUPPORT
        slot, axes, normals, offsets, inv_delta, gain, lookahead = support_row(ints, floats, r)
        assert (slot < 0) == (term.frame_id is None) and (slot < 0 or frames[slot] == term.frame_id)
        assert axes.tolist() == term.axes.tolist()
        assert np.array_equal(normals, term.normals) and np.array_equal(offsets, term.offsets)
        assert (inv_delta, gain, lookahead) == (term.inv_delta, term.gain, term.lookahead)
        r += len(offsets)
        assert np.all(ints[r - len(offsets) + 1 : r + 1, KIND] == EDGE)
    r += 1
    slot, p0, rot0, k_lin, k_rot = anchor_row(ints, floats, r)
    assert frames[slot] == anchor.frame_id and (k_lin, k_rot) == (3e5, 3e4)
    assert np.array_equal(p0, anchor.p0) and np.array_equal(rot0, anchor.rot0)
    assert r + 1 == len(ints) and ints.shape[1] == INT_WIDTH and floats.shape[1] == FLOAT_WIDTH


def test_a_support_on_three_axes_is_packed_whole(humanoid):
    # Three ground axes (a box around the CoM): with fixed columns the third axis once overwrote
    # the edge count and the third normal component the offsets. The compiled torque must be
    # J_com^T F of the Python force, F = -K sum_i e^{-d_i / D} n_i, at the CoM and off it.
    state = pp.RobotState(humanoid)
    c = state.com
    half = np.array([0.1, 0.15, 0.2])
    normals = np.vstack([np.eye(3), -np.eye(3)])
    corners = c + half * np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    box = pp.Support(
        axes=(0, 1, 2), normals=normals, offsets=np.r_[c + half, half - c], vertices=corners
    )
    field = pp.ComField(humanoid, box, gain=400.0, sharpness=5.0)
    field.start(state, 0.0)
    rng = np.random.default_rng(8)
    for _ in range(3):
        state.update(random_q(humanoid, rng, inside=0.2))
        tau = field.torque(state, 0.0)
        expected = state.com_jacobian.T @ field.force(state)
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_terms_the_tables_cannot_hold_are_refused_naming_the_field(planar):
    four = terms.SupportWalls(None, np.arange(4), np.ones((2, 4)), np.zeros(2), 1.0, 1.0)
    with pytest.raises(
        pp.ModelError, match=r"field 'wide': a support acts along 1 to 3 world axes, got 4"
    ):
        Program(pp.RobotState(planar), [Terms([four], name="wide")])
    skew = terms.SupportWalls(None, np.arange(2), np.ones((3, 2)), np.zeros(2), 1.0, 1.0)
    with pytest.raises(
        pp.ModelError, match=r"field 'skew': a support on 2 axes needs normals of shape \(2, 2\)"
    ):
        Program(pp.RobotState(planar), [Terms([skew], name="skew")])


def test_a_field_alone_shares_the_compiled_code_of_a_two_frame_program(planar):
    # The frame tuples are padded to MIN_FRAMES: one compiled specialisation serves both.
    focal = pp.FocalField(planar, 1.0, offset=np.array([0.2, 0.0]))
    state = pp.RobotState(planar)
    focal.start(state, 0.0)
    alone = Program(state, [focal])
    assert alone.frame_ids == (focal.frame_id,) and len(alone.packed[-1]) == MIN_FRAMES
