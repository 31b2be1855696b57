"""The built-in fields as one compiled program: one kernel call per step.

Every compiled field's torque and stiffness, and the implicit solve, in a single call.

A field that can be compiled describes itself as *terms* (:meth:`Field.terms`): a frame attractor
(the focal field), joint walls (range of motion), support walls (balance) or frame anchors (the
feet). :class:`Program` packs the terms of all such fields, in the fields' order, into one int and
one float table (layout in :mod:`pmp_pin.kernels`) when the composer starts, and
:func:`~pmp_pin.kernels.program_run` evaluates them. A field alone
(:meth:`TermField.accumulate <pmp_pin.fields.base.TermField.accumulate>`) runs a program of its own
terms, so the terms are the fields' one description and both give the same numbers. What packing
them together buys is the call overhead: a kernel call costs ~0.1 us per array argument plus the
Python around it, paid once per step instead of once per field. Fields without terms (user fields,
the orientation field) are added in Python by the composer.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import kernels
from .moving_target import MovingTarget, SequenceTarget

if TYPE_CHECKING:
    from .fields.base import Field
    from .state import RobotState


class Attract(NamedTuple):
    """A frame pulled along world ``axes`` to a moving target (saturated spring).

    ``target`` is a :class:`~pmp_pin.moving_target.MovingTarget` or a
    :class:`~pmp_pin.moving_target.SequenceTarget` (a sum of minimum-jerk pieces).
    """

    frame_id: int
    axes: np.ndarray
    target: MovingTarget | SequenceTarget
    stiffness: float
    e_sat2: float
    max_force: float


class Walls(NamedTuple):
    """Exponential walls on joint coordinates (see :func:`~pmp_pin.kernels.joint_wall`).

    ``lookahead`` [s]: the walls act on ``q + T q_dot`` (0: the paper's walls, on ``q``).
    """

    idx_q: np.ndarray
    idx_v: np.ndarray
    mid: np.ndarray
    inv_delta: np.ndarray
    gain_scale: float
    stiffness_scale: np.ndarray
    lookahead: float = 0.0


class SupportWalls(NamedTuple):
    """Walls on the edges of a support, acting at a frame or (``frame_id`` None) at the CoM.

    ``lookahead`` [s]: the walls act on the CoM extrapolated by ``T`` at its velocity (0: the
    paper's walls, on the CoM; ``sqrt(h / g)``: on the capture point).
    """

    frame_id: int | None
    axes: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    inv_delta: float
    gain: float
    lookahead: float = 0.0


class Anchor(NamedTuple):
    """A 6D spring holding a frame at a placement."""

    frame_id: int
    p0: np.ndarray
    rot0: np.ndarray
    k_lin: float
    k_rot: float


Term = Attract | Walls | SupportWalls | Anchor

_NO_STIFFNESS = np.zeros((1, 1))


class Program:
    """The packed terms of the compilable fields, bound to one state.

    Args:
        state: The state whose live views the program reads (the composer's).
        fields: Fields with :meth:`Field.terms` (started: targets and anchors are set).
    """

    def __init__(self, state: RobotState, fields: list[Field]):
        self.state = state
        self.fields = list(fields)
        int_blocks: list[np.ndarray] = []
        float_blocks: list[np.ndarray] = []
        slots: dict[int, int] = {}
        self._targets: list[tuple[Field, MovingTarget | SequenceTarget]] = []
        lookahead = False

        def slot(frame_id: int) -> int:
            return slots.setdefault(frame_id, len(slots))

        def block(rows: int, kind: int) -> tuple[np.ndarray, np.ndarray]:
            ints = np.zeros((rows, kernels.INT_WIDTH), dtype=np.int64)
            floats = np.zeros((rows, kernels.FLOAT_WIDTH))
            ints[:, 0] = kind
            int_blocks.append(ints)
            float_blocks.append(floats)
            return ints, floats

        for field in self.fields:
            for term in field.terms():
                if isinstance(term, Attract):
                    k, target = len(term.axes), term.target
                    first, *rest = target.pieces  # a sequence: one PIECE row per later segment
                    i, f = block(1 + len(rest), kernels.ATTRACT)
                    i[0, 1:3] = slot(term.frame_id), k
                    i[0, 3 : 3 + k] = term.axes
                    i[0, 6] = len(rest)
                    f[0, 0:k], f[0, 3 : 3 + k] = first.start, first.delta
                    f[0, 6:11] = (
                        term.stiffness,
                        term.e_sat2,
                        term.max_force,
                        first.t0,
                        first.duration,
                    )
                    for row, piece in enumerate(rest, start=1):
                        i[row, 0] = kernels.PIECE
                        f[row, 0:k], f[row, 3:5] = piece.delta, (piece.t0, piece.duration)
                    self._targets.append((field, target))
                elif isinstance(term, Walls):
                    i, f = block(len(term.idx_q), kernels.WALL)
                    i[:, 1], i[:, 2] = term.idx_q, term.idx_v
                    f[:, 0], f[:, 1] = term.mid, term.inv_delta
                    f[:, 2], f[:, 3] = term.gain_scale, term.stiffness_scale
                    f[:, 4] = term.lookahead
                    lookahead = lookahead or term.lookahead > 0
                elif isinstance(term, SupportWalls):
                    dim, edges = len(term.axes), len(term.offsets)
                    i, f = block(1 + edges, kernels.EDGE)
                    where = -1 if term.frame_id is None else slot(term.frame_id)
                    i[0, 0:3] = kernels.SUPPORT, where, dim
                    i[0, 3 : 3 + dim], i[0, 5] = term.axes, edges
                    f[0, 0:3] = term.inv_delta, term.gain, term.lookahead
                    lookahead = lookahead or term.lookahead > 0
                    f[1:, 0:dim], f[1:, 2] = term.normals, term.offsets
                elif isinstance(term, Anchor):
                    i, f = block(1, kernels.ANCHOR)
                    i[0, 1] = slot(term.frame_id)
                    f[0, 0:3], f[0, 3:12] = term.p0, np.asarray(term.rot0).ravel()
                    f[0, 12:14] = term.k_lin, term.k_rot
                else:  # pragma: no cover - a new kind must be taught to the kernel
                    raise TypeError(f"unknown field term {term!r}")
        if not slots:  # the kernel indexes the frame tuples: keep them non-empty
            slot(state.robot.ee_frame_id)
        frame_ids = tuple(sorted(slots, key=slots.get))
        self.translations, self.rotations, columns = state.frames(frame_ids)
        self.col_ptr = np.cumsum([0, *(len(c) for c in columns)]).astype(np.int64)
        self.cols = np.concatenate(columns).astype(np.int64)
        empty = (np.zeros((0, kernels.INT_WIDTH), np.int64), np.zeros((0, kernels.FLOAT_WIDTH)))
        self.ints = np.concatenate(int_blocks) if int_blocks else empty[0]
        self.floats = np.concatenate(float_blocks) if float_blocks else empty[1]
        self.has_lookahead = lookahead
        """Whether a wall has a lookahead (the flow then depends on its own velocity)."""
        self.lookahead = lookahead
        """Whether those walls look ahead in the calls (the composer turns it off to relax)."""
        self._corr = np.zeros(state.model.nv)
        # What every call passes, fixed for the state's life (its views are live).
        self._bound = (
            self.ints,
            self.floats,
            self.cols,
            self.col_ptr,
            state.joint_jacobians,
            state.view_com(),
            state.view_com_jacobian(),
            state.all_columns,
            self.translations,
            self.rotations,
        )

    def __reduce__(self):
        # A copy (deepcopy, pickle) packs again against the copied state: views are not copyable.
        return (Program, (self.state, self.fields))

    def stale(self) -> bool:
        """Whether a field restarted its moving target since the program was packed."""
        for f, target in self._targets:  # noqa: SIM110 - a loop beats any() in the hot path
            if f.target is not target:
                return True
        return False

    def accumulate(self, t: float, tau: np.ndarray, stiffness: np.ndarray | None) -> None:
        """Add the terms' torque (and stiffness, when given) at the state's configuration."""
        st = self.state
        kernels.program_run(
            kernels.ADD,
            t,
            st.q,
            st.velocity,
            0.0,
            self.lookahead,
            tau,
            False,
            tau,
            tau,
            tau,
            _NO_STIFFNESS if stiffness is None else stiffness,
            _NO_STIFFNESS,
            *self._bound,
        )

    def accumulate_flow(
        self, t: float, dt: float | None, tau: np.ndarray, stiffness: np.ndarray, corr: np.ndarray
    ) -> None:
        """Add the terms of an implicit step of ``dt`` (None: of the explicit velocity), unsolved.

        ``stiffness`` gets ``K + (T / dt) K_w`` (resp. ``T K_w``), ``corr`` the lookahead walls'
        ``T K_w v``: the step solves ``(I + dt C stiffness) dq = dt C (tau + corr)`` (resp. the
        velocity ``(I + C stiffness) q_dot = C (tau + corr)``); see
        :func:`~pmp_pin.kernels.program_run`.
        """
        st = self.state
        stage = kernels.ADD_VELOCITY if dt is None else kernels.ADD_STEP
        kernels.program_run(
            stage,
            t,
            st.q,
            st.velocity,
            1.0 if dt is None else dt,
            self.lookahead,
            tau,
            False,
            tau,
            tau,
            corr,
            stiffness,
            _NO_STIFFNESS,
            *self._bound,
        )

    def velocity(self, t, scale, compliance, symmetric, out, tau, stiffness, work) -> float:
        """``out = scale q_dot`` at the state's configuration; returns ``max |out|``.

        ``q_dot = C tau``, or with lookahead walls ``(I + C T K_w) q_dot = C (tau + T K_w v)``
        (``stiffness`` and ``work`` are then (nv, nv) work buffers).
        """
        st = self.state
        return kernels.program_run(
            kernels.VELOCITY,
            t,
            st.q,
            st.velocity,
            scale,
            self.lookahead,
            compliance,
            symmetric,
            out,
            tau,
            self._corr,
            stiffness,
            work,
            *self._bound,
        )

    def step(self, t, dt, compliance, symmetric, dq, tau, stiffness, work) -> float:
        """One linearly-implicit step at the state's configuration (``dq`` written)."""
        st = self.state
        return kernels.program_run(
            kernels.STEP,
            t,
            st.q,
            st.velocity,
            dt,
            self.lookahead,
            compliance,
            symmetric,
            dq,
            tau,
            self._corr,
            stiffness,
            work,
            *self._bound,
        )
