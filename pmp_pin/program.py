"""The built-in fields as one compiled program: one kernel call per step.

A field that can be compiled describes itself as *terms* (:mod:`pmp_pin.terms`). :class:`Program`
packs the terms of all such fields, in the fields' order, into one int and one float table (the
schema of :mod:`pmp_pin.kernels.layout`), and :mod:`pmp_pin.kernels.dispatch` evaluates them: the
torque and stiffness alone (:meth:`Program.add_torque`, :meth:`Program.add_linearization`,
:meth:`Program.add_flow`) or a whole step, solved in the same call (:meth:`Program.step`). A field
alone (:class:`~pmp_pin.fields.compiled.TermField`) runs a program of its own terms, so the terms
are the fields' one description and both give the same numbers. What packing them together buys is
the call overhead: a kernel call costs ~0.1 us per array argument plus the Python around it, paid
once per step instead of once per field. Fields without terms (user fields, the orientation field)
are added in Python by the composer.

The program is the composer's internal detail: nothing outside :mod:`pmp_pin.composer` and
:mod:`pmp_pin.fields.compiled` calls it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .errors import ModelError
from .kernels.dispatch import program_add, program_step
from .kernels.layout import (
    ANCHOR,
    ANCHOR_ROW,
    ATTRACT,
    ATTRACT_ROW,
    EDGE,
    EDGE_ROW,
    FLOAT_WIDTH,
    INT_WIDTH,
    KIND,
    MAX_AXES,
    PIECE,
    PIECE_ROW,
    SUPPORT,
    SUPPORT_ROW,
    WALL,
    WALL_ROW,
)
from .terms import Anchor, Attract, SupportWalls, Term, Walls

if TYPE_CHECKING:
    from .fields.base import Field
    from .state import RobotState

MIN_FRAMES = 2
"""The frame tuples a program passes hold at least this many views (the first repeated): the
kernels are compiled once per tuple length, so a one-frame program (a field evaluated alone) shares
the code of a two-frame one (the planar body's composer) instead of compiling its own (seconds)."""


class Tables:
    """The rows of a program being packed, and the frame slots they name."""

    def __init__(self) -> None:
        self.ints: list[np.ndarray] = []
        self.floats: list[np.ndarray] = []
        self.slots: dict[int, int] = {}

    def slot(self, frame_id: int) -> int:
        """The slot of a frame (its position in the program's frame tuples)."""
        return self.slots.setdefault(frame_id, len(self.slots))

    def rows(self, kind: int, count: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """``count`` new rows of ``kind`` (zeros otherwise): the int and float blocks to fill."""
        ints = np.zeros((count, INT_WIDTH), dtype=np.int64)
        floats = np.zeros((count, FLOAT_WIDTH))
        ints[:, KIND] = kind
        self.ints.append(ints)
        self.floats.append(floats)
        return ints, floats


def _axes(field: Field, what: str, axes: np.ndarray) -> int:
    """The number of ``axes``, refused beyond the tables' :data:`~pmp_pin.kernels.layout.MAX_AXES` columns."""
    k = len(axes)
    if not 1 <= k <= MAX_AXES:
        raise ModelError(
            f"field {field.name!r}: {what} acts along 1 to {MAX_AXES} world axes, got {k} "
            f"({list(np.asarray(axes).tolist())})"
        )
    return k


def pack_attract(tables: Tables, term: Attract, field: Field) -> None:
    """An ATTRACT row, and a PIECE row per later segment of a sequence."""
    k = _axes(field, "an attractor", term.axes)
    first, *rest = term.target.pieces
    ints, floats = tables.rows(ATTRACT, 1 + len(rest))
    c, p = ATTRACT_ROW, PIECE_ROW
    head_i, head_f = ints[0], floats[0]
    head_i[c.slot], head_i[c.k], head_i[c.pieces] = tables.slot(term.frame_id), k, len(rest)
    head_i[c.axes : c.axes + k] = term.axes
    head_f[c.start : c.start + k] = first.start
    head_f[c.delta : c.delta + k] = first.delta
    head_f[c.stiffness], head_f[c.e_sat2], head_f[c.max_force] = (
        term.stiffness,
        term.e_sat2,
        term.max_force,
    )
    head_f[c.t0], head_f[c.duration] = first.t0, first.duration
    ints[1:, KIND] = PIECE
    for row, piece in enumerate(rest, start=1):
        floats[row, p.delta : p.delta + k] = piece.delta
        floats[row, p.t0], floats[row, p.duration] = piece.t0, piece.duration


def pack_walls(tables: Tables, term: Walls, field: Field) -> None:
    """A WALL row per walled joint."""
    ints, floats = tables.rows(WALL, len(term.idx_q))
    c = WALL_ROW
    ints[:, c.iq], ints[:, c.iv] = term.idx_q, term.idx_v
    floats[:, c.mid], floats[:, c.inv_delta] = term.mid, term.inv_delta
    floats[:, c.gain_scale], floats[:, c.stiffness_scale] = term.gain_scale, term.stiffness_scale
    floats[:, c.lookahead] = term.lookahead


def pack_support(tables: Tables, term: SupportWalls, field: Field) -> None:
    """A SUPPORT row and an EDGE row per edge."""
    dim = _axes(field, "a support", term.axes)
    normals = np.asarray(term.normals, dtype=float)
    edges = len(term.offsets)
    if normals.shape != (edges, dim):
        raise ModelError(
            f"field {field.name!r}: a support on {dim} axes needs normals of shape ({edges}, "
            f"{dim}) for its {edges} offsets, got {normals.shape}"
        )
    ints, floats = tables.rows(SUPPORT, 1 + edges)
    c, e = SUPPORT_ROW, EDGE_ROW
    where = -1 if term.frame_id is None else tables.slot(term.frame_id)
    ints[0, c.slot], ints[0, c.dim], ints[0, c.edges] = where, dim, edges
    ints[0, c.axes : c.axes + dim] = term.axes
    floats[0, c.inv_delta], floats[0, c.gain] = term.inv_delta, term.gain
    floats[0, c.lookahead] = term.lookahead
    ints[1:, KIND] = EDGE
    floats[1:, e.normal : e.normal + dim] = normals
    floats[1:, e.offset] = term.offsets


def pack_anchor(tables: Tables, term: Anchor, field: Field) -> None:
    """An ANCHOR row."""
    ints, floats = tables.rows(ANCHOR)
    c = ANCHOR_ROW
    ints[0, c.slot] = tables.slot(term.frame_id)
    floats[0, c.p0 : c.p0 + 3] = term.p0
    floats[0, c.rot0 : c.rot0 + 9] = np.asarray(term.rot0).ravel()
    floats[0, c.k_lin], floats[0, c.k_rot] = term.k_lin, term.k_rot


def pack(tables: Tables, term: Term, field: Field) -> None:
    """Append the rows of one term of ``field``."""
    if isinstance(term, Attract):
        pack_attract(tables, term, field)
    elif isinstance(term, Walls):
        pack_walls(tables, term, field)
    elif isinstance(term, SupportWalls):
        pack_support(tables, term, field)
    elif isinstance(term, Anchor):
        pack_anchor(tables, term, field)
    else:
        raise ModelError(f"field {field.name!r}: unknown term {term!r} (see pmp_pin.terms)")


class Program:
    """The packed terms of the compilable fields, bound to one state.

    Args:
        state: The state whose live views the program reads (the composer's).
        fields: Fields with :meth:`Field.terms` (started: targets and anchors are set).

    Raises:
        ModelError: for a term the tables cannot hold (more than 3 axes, mismatched normals).
    """

    def __init__(self, state: RobotState, fields: list[Field]):
        self.state = state
        self.fields = list(fields)
        self._generations = tuple((f, f.generation) for f in self.fields)
        """Each field and its :attr:`~pmp_pin.fields.base.Field.generation` when it was packed."""
        tables = Tables()
        lookahead = False
        for field in self.fields:
            for term in field.terms() or ():
                pack(tables, term, field)
                if isinstance(term, Walls | SupportWalls) and term.lookahead > 0:
                    lookahead = True
        self.has_lookahead = lookahead
        """Whether a wall has a lookahead (the flow then depends on its own velocity)."""
        self.lookahead = self.has_lookahead
        """Whether those walls look ahead in the calls (the composer turns it off to relax)."""
        if not tables.slots:  # the kernels index the frame tuples: keep them non-empty
            tables.slot(state.robot.ee_frame_id)
        self.frame_ids = tuple(sorted(tables.slots, key=tables.slots.__getitem__))
        """The frames of the slots, in slot order."""
        padded = self.frame_ids + self.frame_ids[:1] * (MIN_FRAMES - len(self.frame_ids))
        translations, rotations, columns = state.frames(padded)
        empty = (np.zeros((0, INT_WIDTH), np.int64), np.zeros((0, FLOAT_WIDTH)))
        self.ints = np.concatenate(tables.ints) if tables.ints else empty[0]
        self.floats = np.concatenate(tables.floats) if tables.floats else empty[1]
        col_ptr = np.cumsum([0, *(len(c) for c in columns)]).astype(np.int64)
        cols = np.concatenate(columns).astype(np.int64)
        nv = state.model.nv
        self._stiffness = np.zeros((nv, nv))
        self._corr = np.zeros(nv)
        # What every call passes, fixed for the state's life (its views are live).
        self.packed = (
            self.ints,
            self.floats,
            cols,
            col_ptr,
            state.joint_jacobians,
            state.view_com(),
            state.view_com_jacobian(),
            state.all_columns,
            translations,
            rotations,
        )
        """The arguments :mod:`pmp_pin.kernels.dispatch` reads the program from."""

    def __reduce__(self):
        # A copy (deepcopy, pickle) packs again against the copied state: views are not copyable.
        return (Program, (self.state, self.fields))

    def stale(self) -> bool:
        """Whether a field changed its terms (restarted its target, ...) since it was packed."""
        for f, generation in self._generations:  # noqa: SIM110 - a loop beats any() here
            if f.generation != generation:
                return True
        return False

    # ------------------------------------------------------------------ evaluation
    def add_torque(self, t: float, tau: np.ndarray) -> None:
        """Add the terms' torque at the state's configuration and time ``t`` [s] to ``tau``."""
        st = self.state
        program_add(
            t,
            st.q,
            st.velocity,
            self.lookahead,
            0.0,
            0.0,
            tau,
            self._stiffness,
            self._corr,
            self.packed,
        )

    def add_linearization(self, t: float, tau: np.ndarray, stiffness: np.ndarray) -> None:
        """Add the terms' torque to ``tau`` and their stiffness ``K`` to ``stiffness`` (nv, nv)."""
        st = self.state
        program_add(
            t, st.q, st.velocity, self.lookahead, 1.0, 0.0, tau, stiffness, self._corr, self.packed
        )

    def add_flow(
        self, t: float, dt: float | None, tau: np.ndarray, stiffness: np.ndarray, corr: np.ndarray
    ) -> None:
        """Add the terms of a step of ``dt`` [s] (None: of the explicit velocity), unsolved.

        ``stiffness`` gets ``K + (T / dt) K_w`` (resp. ``T K_w``), ``corr`` the lookahead walls'
        ``T K_w v``: the implicit step solves ``(I + dt C stiffness) dq = dt C (tau + corr)``, the
        explicit velocity ``(I + C stiffness) q_dot = C (tau + corr)`` (a composer with Python
        fields adds theirs first; see :func:`~pmp_pin.kernels.dispatch.program_step`).
        """
        st = self.state
        kw_a, kw_b = (0.0, 1.0) if dt is None else (1.0, 1.0 / dt)
        program_add(
            t, st.q, st.velocity, self.lookahead, kw_a, kw_b, tau, stiffness, corr, self.packed
        )

    def step(
        self,
        t: float,
        dt: float,
        implicit: bool,
        compliance: np.ndarray,
        symmetric: bool,
        dq: np.ndarray,
        tau: np.ndarray,
        stiffness: np.ndarray,
        work: np.ndarray,
    ) -> float:
        """One step ``dq`` over ``dt`` [s] at the state's configuration, solved in the same call.

        Linearly implicit or explicit (``implicit``), see
        :func:`~pmp_pin.kernels.dispatch.program_step`; ``tau`` holds the torque afterwards,
        ``stiffness`` and ``work`` are (nv, nv) work buffers. Returns ``max |dq|``.
        """
        st = self.state
        return program_step(
            t,
            st.q,
            st.velocity,
            dt,
            self.lookahead,
            implicit,
            compliance,
            symmetric,
            dq,
            tau,
            self._corr,
            stiffness,
            work,
            self.packed,
        )
