"""The built-in fields as one compiled program: one kernel call per step.

Every compiled field's torque and stiffness, and the implicit solve, in a single call.

A field that can be compiled describes itself as *terms* (:meth:`Field.terms`): a frame attractor
(the focal field), joint walls (range of motion), support walls (balance) or frame anchors (the
feet). :class:`Program` packs the terms of all such fields, in the fields' order, into one int and
one float table (layout in :mod:`pmp_pin.kernels`) when the composer starts, and
:func:`~pmp_pin.kernels.program_step` evaluates them with the same kernels the fields call one by
one in :meth:`Field.accumulate`, so both paths give the same numbers. What this buys is the call
overhead: a kernel call costs ~0.1 us per array argument plus the Python around it, paid once per
step instead of once per field. Fields without terms (user fields, the orientation field) are
added in Python by the composer.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import kernels
from .moving_target import MovingTarget

if TYPE_CHECKING:
    from .fields.base import Field
    from .state import RobotState


class Attract(NamedTuple):
    """A frame pulled along world ``axes`` to a moving target (saturated spring)."""

    frame_id: int
    axes: np.ndarray
    target: MovingTarget
    stiffness: float
    e_sat2: float
    max_force: float


class Walls(NamedTuple):
    """Exponential walls on joint coordinates (see :func:`~pmp_pin.kernels.joint_walls`)."""

    idx_q: np.ndarray
    idx_v: np.ndarray
    mid: np.ndarray
    inv_delta: np.ndarray
    gain_scale: float
    stiffness_scale: np.ndarray


class SupportWalls(NamedTuple):
    """Walls on the edges of a support, acting at a frame or (``frame_id`` None) at the CoM."""

    frame_id: int | None
    axes: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    inv_delta: float
    gain: float


class Anchor(NamedTuple):
    """A 6D spring holding a frame at a placement."""

    frame_id: int
    p0: np.ndarray
    rot0: np.ndarray
    k_lin: float
    k_rot: float


Term = Attract | Walls | SupportWalls | Anchor


class Program:
    """The packed terms of the compilable fields, bound to one state.

    Args:
        state: The state whose live views the program reads (the composer's).
        fields: Fields with :meth:`Field.terms` (started: targets and anchors are set).
    """

    def __init__(self, state: RobotState, fields: list[Field]):
        self.state = state
        self.fields = list(fields)
        ints: list[list[int]] = []
        floats: list[list[float]] = []
        slots: dict[int, int] = {}
        self._targets: list[tuple[Field, MovingTarget]] = []

        def slot(frame_id: int) -> int:
            return slots.setdefault(frame_id, len(slots))

        def row(i: list[int], f: list[float]) -> None:
            ints.append(i + [0] * (kernels.INT_WIDTH - len(i)))
            floats.append(f + [0.0] * (kernels.FLOAT_WIDTH - len(f)))

        for field in self.fields:
            for term in field.terms():
                if isinstance(term, Attract):
                    k = len(term.axes)
                    axes = [int(a) for a in term.axes] + [0] * (3 - k)
                    pad = [0.0] * (3 - k)
                    row(
                        [kernels.ATTRACT, slot(term.frame_id), k, *axes],
                        [
                            *term.target.start,
                            *pad,
                            *term.target.delta,
                            *pad,
                            term.stiffness,
                            term.e_sat2,
                            term.max_force,
                            term.target.t0,
                            term.target.duration,
                        ],
                    )
                    self._targets.append((field, term.target))
                elif isinstance(term, Walls):
                    for m in range(len(term.idx_q)):
                        row(
                            [kernels.WALL, int(term.idx_q[m]), int(term.idx_v[m])],
                            [
                                float(term.mid[m]),
                                float(term.inv_delta[m]),
                                term.gain_scale,
                                float(term.stiffness_scale[m]),
                            ],
                        )
                elif isinstance(term, SupportWalls):
                    dim, edges = len(term.axes), len(term.offsets)
                    where = -1 if term.frame_id is None else slot(term.frame_id)
                    axes = [int(a) for a in term.axes] + [0] * (2 - dim)
                    row([kernels.SUPPORT, where, dim, *axes, edges], [term.inv_delta, term.gain])
                    for n, b in zip(term.normals, term.offsets, strict=True):
                        row([kernels.EDGE], [*n, *[0.0] * (2 - dim), float(b)])
                elif isinstance(term, Anchor):
                    row(
                        [kernels.ANCHOR, slot(term.frame_id)],
                        [*term.p0, *np.asarray(term.rot0).ravel(), term.k_lin, term.k_rot],
                    )
                else:  # pragma: no cover - a new kind must be taught to the kernel
                    raise TypeError(f"unknown field term {term!r}")
        if not slots:  # the kernel indexes the frame tuples: keep them non-empty
            slot(state.robot.ee_frame_id)
        frame_ids = tuple(sorted(slots, key=slots.get))
        self.translations, self.rotations, columns = state.frames(frame_ids)
        self.col_ptr = np.cumsum([0, *(len(c) for c in columns)]).astype(np.int64)
        self.cols = np.concatenate(columns).astype(np.int64)
        self.ints = np.array(ints, dtype=np.int64).reshape(-1, kernels.INT_WIDTH)
        self.floats = np.array(floats, dtype=float).reshape(-1, kernels.FLOAT_WIDTH)

    def stale(self) -> bool:
        """Whether a field restarted its moving target since the program was packed."""
        for f, target in self._targets:  # noqa: SIM110 - a loop beats any() in the hot path
            if f.target is not target:
                return True
        return False

    def accumulate(self, t: float, tau: np.ndarray, stiffness: np.ndarray | None) -> None:
        """Add the terms' torque (and stiffness, when given) at the state's configuration."""
        st = self.state
        kernels.program_accumulate(
            self.ints,
            self.floats,
            t,
            self.cols,
            self.col_ptr,
            st.joint_jacobians,
            st.q,
            st.view_com(),
            st.view_com_jacobian(),
            st.all_columns,
            self.translations,
            self.rotations,
            tau,
            _NO_STIFFNESS if stiffness is None else stiffness,
            stiffness is not None,
        )

    def step(self, t_end, dt, compliance, tau, stiffness, work, symmetric, dq) -> float:
        """:func:`~pmp_pin.kernels.program_step` at the state's configuration."""
        st = self.state
        return kernels.program_step(
            self.ints,
            self.floats,
            t_end,
            self.cols,
            self.col_ptr,
            st.joint_jacobians,
            st.q,
            st.view_com(),
            st.view_com_jacobian(),
            st.all_columns,
            self.translations,
            self.rotations,
            tau,
            stiffness,
            compliance,
            dt,
            work,
            symmetric,
            dq,
        )


_NO_STIFFNESS = np.zeros((1, 1))
