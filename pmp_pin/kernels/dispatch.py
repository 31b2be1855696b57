"""The compiled program: every packed term evaluated, and the step solved, in one kernel call.

A :class:`~pmp_pin.program.Program` packs the built-in fields' terms into two tables (layout in
:mod:`pmp_pin.kernels.layout`); the readers here (:func:`attract_row` ...) unpack one term each, and
:func:`program_add` runs the fields' own kernels (:mod:`pmp_pin.kernels.fields`) over them, in the
fields' order. Two entry points share that loop:

:func:`program_add`
    adds the terms' torque and, weighted, their stiffness (a field evaluated alone, the composer's
    linearisation, a composer with Python fields);
:func:`program_step`
    one step of the flow, explicit or linearly implicit, evaluated and solved in the same call.

Few entry points on purpose: each compiled function that calls the program carries its own copy of
it, and compiling one costs seconds on the first run. Every kernel a step needs is here, so a step
pays the call overhead of a kernel (~0.1 us per array argument plus the Python around it) once.

The program's arrays travel as one tuple, ``program = (ints, floats, cols, col_ptr,
joint_jacobians, com, jac_com, all_cols, translations, rotations)``: the tables; the Jacobian
columns of frame slot ``s``, ``cols[col_ptr[s]:col_ptr[s + 1]]``; Pinocchio's joint Jacobians, CoM
and CoM Jacobian; every velocity index; and tuples of live views of the frames' translations and
rotations, in slot order (:class:`~pmp_pin.state.RobotState`).
"""

from __future__ import annotations

import numpy as np

from . import fields, layout, linalg
from .fields import (
    frame_anchor,
    frame_attractor,
    frame_support_walls,
    joint_wall,
    rho_at,
    support_walls,
)
from .jit import compiled
from .layout import (
    ANCHOR,
    ANCHOR_ROW,
    ATTRACT,
    ATTRACT_ROW,
    EDGE_ROW,
    KIND,
    PIECE_ROW,
    SUPPORT,
    SUPPORT_ROW,
    WALL,
    WALL_ROW,
)
from .linalg import implicit_solve, largest_abs

_jit = compiled(depends_on=(fields, layout, linalg))
"""The program's kernels carry the field kernels, the layout and the solve compiled in."""


# ---------------------------------------------------------------------- one term per row kind
@_jit
def attract_row(ints, floats, r):
    """The ATTRACT term at row ``r`` (views into the tables).

    Returns:
        ``(slot, axes, start, delta, stiffness, e_sat2, max_force, t0, duration, pieces)``.
    """
    c = ATTRACT_ROW
    k = ints[r, c.k]
    return (
        ints[r, c.slot],
        ints[r, c.axes : c.axes + k],
        floats[r, c.start : c.start + k],
        floats[r, c.delta : c.delta + k],
        floats[r, c.stiffness],
        floats[r, c.e_sat2],
        floats[r, c.max_force],
        floats[r, c.t0],
        floats[r, c.duration],
        ints[r, c.pieces],
    )


@_jit
def piece_row(floats, r, k):
    """The PIECE row ``r`` of an attractor with ``k`` axes: ``(delta, t0, duration)``."""
    c = PIECE_ROW
    return floats[r, c.delta : c.delta + k], floats[r, c.t0], floats[r, c.duration]


@_jit
def wall_row(ints, floats, r):
    """The WALL row ``r``: ``(iq, iv, mid, inv_delta, gain_scale, stiffness_scale, lookahead)``."""
    c = WALL_ROW
    return (
        ints[r, c.iq],
        ints[r, c.iv],
        floats[r, c.mid],
        floats[r, c.inv_delta],
        floats[r, c.gain_scale],
        floats[r, c.stiffness_scale],
        floats[r, c.lookahead],
    )


@_jit
def support_row(ints, floats, r):
    """The SUPPORT term at row ``r`` with its EDGE rows (normals and offsets copied contiguous).

    Returns:
        ``(slot, axes, normals, offsets, inv_delta, gain, lookahead)``, ``normals`` (E, dim).
    """
    c, e = SUPPORT_ROW, EDGE_ROW
    dim, edges = ints[r, c.dim], ints[r, c.edges]
    normals = np.empty((edges, dim))  # contiguous copies: the fields' own specialisation
    offsets = np.empty(edges)
    for i in range(edges):
        for a in range(dim):
            normals[i, a] = floats[r + 1 + i, e.normal + a]
        offsets[i] = floats[r + 1 + i, e.offset]
    return (
        ints[r, c.slot],
        ints[r, c.axes : c.axes + dim],
        normals,
        offsets,
        floats[r, c.inv_delta],
        floats[r, c.gain],
        floats[r, c.lookahead],
    )


@_jit
def anchor_row(ints, floats, r):
    """The ANCHOR row ``r``: ``(slot, p0, rot0, k_lin, k_rot)``, ``rot0`` (3, 3) a view."""
    c = ANCHOR_ROW
    return (
        ints[r, c.slot],
        floats[r, c.p0 : c.p0 + 3],
        floats[r, c.rot0 : c.rot0 + 9].reshape((3, 3)),
        floats[r, c.k_lin],
        floats[r, c.k_rot],
    )


# ---------------------------------------------------------------------- the two entry points
@_jit
def program_add(t, q, v, look, kw_a, kw_b, tau, stiff, corr, program):
    """Add every packed term's torque to ``tau`` at time ``t`` [s], configuration ``q``.

    Each term's stiffness ``K`` is added to ``stiff`` weighted by ``kw_a``; a wall with a lookahead
    ``T`` (acting on the state extrapolated at the flow's velocity ``v``) adds its own, ``K_w``,
    weighted by ``kw_a + kw_b T`` and, when ``kw_b`` is not 0, ``T K_w v`` to ``corr``. With
    ``look`` False every wall acts on the present state (``T = 0``). ``kw_a = kw_b = 0`` adds the
    torque alone (``stiff`` and ``corr`` are not touched); ``kw_a = 1, kw_b = 0`` the
    linearisation. See :func:`program_step` for the weights of a step.

    Args:
        t: Time [s].
        q: Configuration, shape (nq,).
        v: The flow's velocity, shape (nv,).
        look: Whether walls with a lookahead extrapolate.
        kw_a: Weight of the stiffness.
        kw_b: Weight of ``T K_w`` (the lookahead walls' dependence on their own velocity).
        tau: Torque accumulator, shape (nv,).
        stiff: Stiffness accumulator, shape (nv, nv).
        corr: Accumulator of ``T K_w v``, shape (nv,).
        program: The packed program (the module's docstring).
    """
    (
        ints,
        floats,
        cols,
        col_ptr,
        joint_jacobians,
        com,
        jac_com,
        all_cols,
        translations,
        rotations,
    ) = program
    with_stiffness = kw_a != 0.0
    with_corr = kw_b != 0.0
    r = 0
    while r < ints.shape[0]:
        kind = ints[r, KIND]
        if kind == ATTRACT:
            slot, axes, start, delta, stiffness, e_sat2, max_force, t0, duration, pieces = (
                attract_row(ints, floats, r)
            )
            if pieces > 0:  # a sequence: the later segments' displacements move the start
                start = start.copy()
                for e in range(r + 1, r + 1 + pieces):
                    p_delta, p_t0, p_duration = piece_row(floats, e, axes.shape[0])
                    rho_e = rho_at((t - p_t0) / p_duration)
                    for i in range(axes.shape[0]):
                        start[i] += rho_e * p_delta[i]
            frame_attractor(
                joint_jacobians,
                cols[col_ptr[slot] : col_ptr[slot + 1]],
                translations[slot],
                axes,
                start,
                delta,
                rho_at((t - t0) / duration),
                stiffness,
                e_sat2,
                max_force,
                tau,
                stiff,
                with_stiffness,
            )
            r += 1 + pieces
        elif kind == WALL:
            iq, iv, mid, inv_delta, gain_scale, stiffness_scale, lookahead = wall_row(
                ints, floats, r
            )
            joint_wall(
                q,
                v,
                iq,
                iv,
                mid,
                inv_delta,
                gain_scale,
                stiffness_scale,
                lookahead if look else 0.0,
                tau,
                stiff,
                kw_a,
                kw_b,
                corr,
                with_corr,
            )
            r += 1
        elif kind == SUPPORT:
            slot, axes, normals, offsets, inv_delta, gain, lookahead = support_row(ints, floats, r)
            if slot < 0:
                support_walls(
                    com,
                    v,
                    axes,
                    normals,
                    offsets,
                    inv_delta,
                    gain,
                    lookahead if look else 0.0,
                    jac_com,
                    all_cols,
                    jac_com,
                    tau,
                    stiff,
                    kw_a,
                    kw_b,
                    corr,
                    with_corr,
                )
            else:
                frame_support_walls(
                    joint_jacobians,
                    cols[col_ptr[slot] : col_ptr[slot + 1]],
                    translations[slot],
                    com,
                    v,
                    axes,
                    normals,
                    offsets,
                    inv_delta,
                    gain,
                    lookahead if look else 0.0,
                    jac_com,
                    tau,
                    stiff,
                    kw_a,
                    kw_b,
                    corr,
                    with_corr,
                )
            r += 1 + offsets.shape[0]
        elif kind == ANCHOR:
            slot, p0, rot0, k_lin, k_rot = anchor_row(ints, floats, r)
            frame_anchor(
                joint_jacobians,
                cols[col_ptr[slot] : col_ptr[slot + 1]],
                translations[slot],
                rotations[slot],
                p0,
                rot0,
                k_lin,
                k_rot,
                tau,
                stiff,
                with_stiffness,
            )
            r += 1
        else:  # EDGE rows are read with their SUPPORT row, PIECE rows with their ATTRACT row
            r += 1


@_jit
def program_step(
    t, q, v, dt, look, implicit, compliance, symmetric, dq, tau, corr, stiff, lhs, program
):
    """One step ``dq`` of the flow ``q_dot = C tau`` over ``dt`` [s], the terms evaluated at ``t``.

    With walls that look ahead (``look``), the flow depends on its own velocity; the step is
    linearised around the last step's velocity ``v``, with the walls' stiffness ``K_w`` there:
    their torque enters as ``tau + T K_w (v - dq / dt)``.

    ``implicit``
        The linearly-implicit step: the torque is also linearised in the configuration,
        ``(I + dt C K + C T K_w) dq = dt C (tau + T K_w v)`` (:func:`program_add` with weights
        ``1, 1 / dt``, then :func:`~pmp_pin.kernels.linalg.implicit_solve`).
    else
        Explicit Euler: ``(I + C T K_w) q_dot = C (tau + T K_w v)``, ``dq = dt q_dot`` (weights
        ``0, 1``), which is ``dq = dt C tau`` when no wall looks ahead.

    ``tau``, ``stiff`` and ``corr`` are zeroed and filled (``corr`` holds the right-hand side's
    torque ``tau + T K_w v`` afterwards); ``lhs`` (nv, nv) is the solve's work buffer. Returns
    ``max |dq|`` (NaN if not finite).
    """
    nv = tau.shape[0]
    tau[:] = 0.0
    if implicit or look:
        stiff[:, :] = 0.0
        corr[:] = 0.0
    if implicit:
        program_add(t, q, v, look, 1.0, 1.0 / dt, tau, stiff, corr, program)
        for i in range(nv):
            corr[i] += tau[i]
        return implicit_solve(stiff, compliance, corr, dt, lhs, symmetric, dq)
    program_add(t, q, v, look, 0.0, 1.0 if look else 0.0, tau, stiff, corr, program)
    if look:
        for i in range(nv):
            corr[i] += tau[i]
        implicit_solve(stiff, compliance, corr, 1.0, lhs, symmetric, dq)
        for i in range(nv):
            dq[i] *= dt
    else:
        for i in range(nv):
            dq[i] = dt * compliance[i] * tau[i]
    return largest_abs(dq)
