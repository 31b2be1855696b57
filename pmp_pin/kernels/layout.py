"""The layout of a compiled program's tables: one schema that the packer and the kernels both read.

A :class:`~pmp_pin.program.Program` is two tables with one row per line of a term, an int table and
a float table (the same rows). Column :data:`KIND` of the int table says what a row is. A term is a
head row followed by the continuation rows it counts: an :data:`ATTRACT` row by one :data:`PIECE`
row per later segment of a sequence, a :data:`SUPPORT` row by one :data:`EDGE` row per edge;
:data:`WALL` (one joint) and :data:`ANCHOR` rows stand alone.

Each kind names its columns once, as a named tuple of column indices (``ATTRACT_ROW.slot``): they
are allocated one after another from the widths given here, so no two values share a column, and
the tables' widths (:data:`INT_WIDTH`, :data:`FLOAT_WIDTH`) follow from the widest kind. The packer
(:mod:`pmp_pin.program`) writes through these names, the kernels (:mod:`pmp_pin.kernels.dispatch`)
read through them (numba freezes them as constants), and a test packs terms and reads them back.

A frame is named by its *slot*: its position in the program's tuple of live frame views.
"""

from __future__ import annotations

from typing import NamedTuple, TypeVar

KIND = 0
"""Int column of every row: what the row is."""
ATTRACT, WALL, SUPPORT, EDGE, ANCHOR, PIECE = range(6)
"""The row kinds."""
MAX_AXES = 3
"""World axes a task or a support can use (x, y, z): the width of every per-axis value."""

_widths: list[tuple[int, int]] = []

Row = TypeVar("Row", bound=NamedTuple)


def _allocate(row: type[Row], ints: dict[str, int], floats: dict[str, int]) -> Row:
    """``row``'s fields as column indices, each value a run of columns of the width given.

    Int values follow the :data:`KIND` column, float values start at column 0, each in the order
    of ``row``'s fields (which must be ``ints`` then ``floats``, the names written the same).
    """
    names = [*ints, *floats]
    if list(row._fields) != names:
        raise AssertionError(f"{row.__name__}: fields {row._fields} != columns {names}")
    columns: list[int] = []
    next_int, next_float = KIND + 1, 0
    for width in ints.values():
        columns.append(next_int)
        next_int += width
    for width in floats.values():
        columns.append(next_float)
        next_float += width
    _widths.append((next_int, next_float))
    return row._make(columns)


class AttractRow(NamedTuple):
    """Columns of an ATTRACT row: a frame pulled to the moving target ``start + rho delta``.

    Attributes:
        slot: (int) The frame's slot.
        k: (int) Number of task axes.
        axes: (int, ``k`` of :data:`MAX_AXES`) The world axes.
        pieces: (int) PIECE rows after this one (a sequence's later segments).
        start: (float, ``k``) The target's start [m].
        delta: (float, ``k``) Its displacement [m].
        stiffness: (float) ``K_e`` [N/m].
        e_sat2: (float) Squared error of the saturation [m^2].
        max_force: (float) The saturated pull [N].
        t0: (float) Start time of the move [s].
        duration: (float) Its duration ``T`` [s]: ``rho = rho((t - t0) / T)``.
    """

    slot: int
    k: int
    axes: int
    pieces: int
    start: int
    delta: int
    stiffness: int
    e_sat2: int
    max_force: int
    t0: int
    duration: int


ATTRACT_ROW = _allocate(
    AttractRow,
    ints={"slot": 1, "k": 1, "axes": MAX_AXES, "pieces": 1},
    floats={
        "start": MAX_AXES,
        "delta": MAX_AXES,
        "stiffness": 1,
        "e_sat2": 1,
        "max_force": 1,
        "t0": 1,
        "duration": 1,
    },
)


class PieceRow(NamedTuple):
    """Columns of a PIECE row: ``rho((t - t0) / T) delta`` added to its ATTRACT row's target.

    Attributes:
        delta: (float, ``k`` of the ATTRACT row) The segment's displacement [m].
        t0: (float) Its start time [s].
        duration: (float) Its duration [s].
    """

    delta: int
    t0: int
    duration: int


PIECE_ROW = _allocate(PieceRow, ints={}, floats={"delta": MAX_AXES, "t0": 1, "duration": 1})


class WallRow(NamedTuple):
    """Columns of a WALL row: the two walls of one joint (:func:`~pmp_pin.kernels.fields.joint_wall`).

    Attributes:
        iq: (int) Configuration index.
        iv: (int) Velocity index.
        mid: (float) Middle of the range [rad or m].
        inv_delta: (float) ``1 / D``.
        gain_scale: (float) ``K e^{-k/2}``.
        stiffness_scale: (float) ``K e^{-k/2} / D``.
        lookahead: (float) ``T`` [s].
    """

    iq: int
    iv: int
    mid: int
    inv_delta: int
    gain_scale: int
    stiffness_scale: int
    lookahead: int


WALL_ROW = _allocate(
    WallRow,
    ints={"iq": 1, "iv": 1},
    floats={"mid": 1, "inv_delta": 1, "gain_scale": 1, "stiffness_scale": 1, "lookahead": 1},
)


class SupportRow(NamedTuple):
    """Columns of a SUPPORT row: walls on a support's edges (the next ``edges`` rows).

    Attributes:
        slot: (int) The frame's slot, or -1 for walls acting at the CoM.
        dim: (int) Number of ground axes.
        axes: (int, ``dim`` of :data:`MAX_AXES`) The world axes of the ground coordinates.
        edges: (int) EDGE rows after this one.
        inv_delta: (float) ``1 / D`` [1/m].
        gain: (float) ``K`` [N].
        lookahead: (float) ``T`` [s].
    """

    slot: int
    dim: int
    axes: int
    edges: int
    inv_delta: int
    gain: int
    lookahead: int


SUPPORT_ROW = _allocate(
    SupportRow,
    ints={"slot": 1, "dim": 1, "axes": MAX_AXES, "edges": 1},
    floats={"inv_delta": 1, "gain": 1, "lookahead": 1},
)


class EdgeRow(NamedTuple):
    """Columns of an EDGE row: one edge ``n . p <= b`` of its SUPPORT row.

    Attributes:
        normal: (float, ``dim`` of the SUPPORT row) The outward unit normal.
        offset: (float) ``b`` [m].
    """

    normal: int
    offset: int


EDGE_ROW = _allocate(EdgeRow, ints={}, floats={"normal": MAX_AXES, "offset": 1})


class AnchorRow(NamedTuple):
    """Columns of an ANCHOR row: a frame held at ``(p0, R0)`` by a 6D spring.

    Attributes:
        slot: (int) The frame's slot.
        p0: (float, 3) The anchor position [m].
        rot0: (float, 9) The anchor rotation, row-major.
        k_lin: (float) ``K_p`` [N/m].
        k_rot: (float) ``K_r`` [N m/rad].
    """

    slot: int
    p0: int
    rot0: int
    k_lin: int
    k_rot: int


ANCHOR_ROW = _allocate(
    AnchorRow, ints={"slot": 1}, floats={"p0": 3, "rot0": 9, "k_lin": 1, "k_rot": 1}
)

INT_WIDTH = max(w[0] for w in _widths)
"""Columns of the int table."""
FLOAT_WIDTH = max(w[1] for w in _widths)
"""Columns of the float table."""
