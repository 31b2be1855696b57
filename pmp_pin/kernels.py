"""Compiled kernels (numba) of the built-in fields and of the implicit step: the hot loop's arithmetic.

Each field keeps its formula here, in one place, and calls it from ``accumulate``: a few scalar loops
that numba compiles once (cached on disk) replace a dozen small numpy calls per field and step, whose
interpreter overhead dominated the planning time. All kernels *add* into the caller's buffers.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .numba_cache import load_from_cache_first


def _compiled(**options):
    """``numba.njit(cache=True, nogil=True, **options)``, loading cached code faster.

    A cached kernel skips numba's first-dispatch setup (:mod:`pmp_pin.numba_cache`).
    """
    njit = numba.njit(cache=True, nogil=True, **options)
    return lambda fn: load_from_cache_first(njit(fn))


_jit = _compiled()
_jit_reassoc = _compiled(fastmath={"reassoc", "contract"})
"""For dot-product loops: reassociation lets them vectorise (NaN and inf semantics are kept)."""


@_compiled(inline="never")
def _runtime(flag):
    """``flag`` as a run-time bool.

    A literal ``True``/``False`` passed to a kernel compiles a specialisation of it (and of all it
    calls) per value, multiplying the first-run compile time.
    """
    return flag if flag else False


@_jit
def rho_at(d):
    """Minimum-jerk time scaling ``6 d^5 - 15 d^4 + 10 d^3`` of one float, 0 before 0, 1 after 1.

    (:func:`pmp_pin.moving_target.rho` is the vectorised form.)
    """
    if d <= 0.0:
        return 0.0
    if d >= 1.0:
        return 1.0
    return d * d * d * (10.0 + d * (-15.0 + 6.0 * d))


@_jit
def _frame_columns(joint_jacobians, cols, p, out, scatter):
    m = cols.shape[0]
    px, py, pz = p[0], p[1], p[2]
    for c in range(m):
        j = cols[c]
        o = j if scatter else c
        wx, wy, wz = joint_jacobians[3, j], joint_jacobians[4, j], joint_jacobians[5, j]
        out[0, o] = joint_jacobians[0, j] + wy * pz - wz * py
        out[1, o] = joint_jacobians[1, j] + wz * px - wx * pz
        out[2, o] = joint_jacobians[2, j] + wx * py - wy * px
        out[3, o] = wx
        out[4, o] = wy
        out[5, o] = wz


@_jit
def frame_jacobian(joint_jacobians, cols, p):
    """A frame's world-aligned Jacobian (``LOCAL_WORLD_ALIGNED``) over the columns ``cols``.

    ``joint_jacobians`` (6, nv) are Pinocchio's ``data.J`` (each column a joint's motion at the world
    origin, world axes); a frame at ``p`` moves with ``v_p = v_O + w x p``. Returns (6, m) for the
    m columns ``cols`` (the joints supporting the frame: elsewhere the Jacobian is zero).
    """
    out = np.empty((6, cols.shape[0]))
    _frame_columns(joint_jacobians, cols, p, out, _runtime(False))
    return out


@_jit
def frame_jacobian_into(joint_jacobians, cols, p, out):
    """:func:`frame_jacobian` written into the columns ``cols`` of ``out`` (6, nv) (others kept)."""
    _frame_columns(joint_jacobians, cols, p, out, _runtime(True))


@_jit
def frame_attractor(
    joint_jacobians,
    cols,
    p,
    axes,
    start,
    delta,
    rho,
    stiffness,
    e_sat2,
    max_force,
    tau,
    stiff,
    with_stiffness,
):
    """:func:`attractor` of a frame at ``p`` toward the moving target ``start + rho * delta``.

    ``axes`` (k,) are the task's world axes; the Jacobian rows are formed here from the joint
    Jacobians (:func:`frame_jacobian`).
    """
    full = frame_jacobian(joint_jacobians, cols, p)
    k = axes.shape[0]
    jac = np.empty((k, cols.shape[0]))
    target = np.empty(k)
    current = np.empty(k)
    for i in range(k):
        jac[i] = full[axes[i]]
        target[i] = start[i] + rho * delta[i]
        current[i] = p[axes[i]]
    return attractor(
        jac, cols, target, current, stiffness, e_sat2, max_force, tau, stiff, with_stiffness
    )


@_jit
def attractor(jac, cols, target, current, stiffness, e_sat2, max_force, tau, stiff, with_stiffness):
    """A (saturated) spring between ``current`` and ``target`` seen through ``jac`` (k, m).

    ``jac`` holds the Jacobian's columns ``cols`` (m,) (the others are zero). Adds
    ``tau += g J^T (target - current)`` and, when asked, the Gauss-Newton stiffness
    ``stiff += g J^T J``, with ``g = stiffness`` up to ``|e|^2 = e_sat2`` and ``max_force / |e|``
    beyond (a Huber potential). Returns the gain used.
    """
    k, m = jac.shape
    err = np.empty(k)
    norm2 = 0.0
    for i in range(k):
        err[i] = target[i] - current[i]
        norm2 += err[i] * err[i]
    gain = stiffness if norm2 <= e_sat2 else max_force / math.sqrt(norm2)
    for a in range(m):
        acc = 0.0
        for i in range(k):
            acc += jac[i, a] * err[i]
        tau[cols[a]] += gain * acc
    if with_stiffness:
        for a in range(m):
            row = cols[a]
            for i in range(k):
                ja = gain * jac[i, a]
                if ja != 0.0:
                    for b in range(m):
                        stiff[row, cols[b]] += ja * jac[i, b]
    return gain


@_jit
def log3(rot):
    """The rotation vector of a rotation matrix (``pin.log3``), robust near 0 and near pi.

    With ``R = cos(t) I + sin(t) [k]x + (1 - cos(t)) k k^T``: below a quarter turn, ``t = acos``
    of the trace and the vector ``t / (2 sin t)`` times the skew part ``2 sin(t) k``. Beyond it
    (where ``acos`` and the skew part lose digits as ``t -> pi``), ``t = atan2(sin, cos)``, the
    axis is the largest column of the symmetric part ``(1 - cos t) k k^T`` normalised, and its
    sign is the skew part's (either sign at exactly pi).
    """
    cos = 0.5 * (rot[0, 0] + rot[1, 1] + rot[2, 2] - 1.0)
    cos = min(1.0, max(-1.0, cos))
    out = np.empty(3)
    out[0] = rot[2, 1] - rot[1, 2]
    out[1] = rot[0, 2] - rot[2, 0]
    out[2] = rot[1, 0] - rot[0, 1]
    if cos >= 0.0:
        theta = math.acos(cos)
        scale = 0.5 + theta * theta / 12.0 if theta < 1e-6 else theta / (2.0 * math.sin(theta))
        for i in range(3):
            out[i] *= scale
        return out
    sin = 0.5 * math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
    theta = math.atan2(sin, cos)
    i = 0
    for j in range(1, 3):
        if rot[j, j] > rot[i, i]:
            i = j
    axis = np.empty(3)
    for j in range(3):
        axis[j] = 0.5 * (rot[i, j] + rot[j, i])
    axis[i] = rot[i, i] - cos
    norm = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    if axis[0] * out[0] + axis[1] * out[1] + axis[2] * out[2] < 0.0:
        norm = -norm
    for j in range(3):
        out[j] = theta * axis[j] / norm
    return out


@_jit
def frame_anchor(joint_jacobians, cols, p, rot, p0, rot0, k_lin, k_rot, tau, stiff, with_stiffness):
    """A 6D spring holding a frame at ``(p0, rot0)``: ``J^T [K_p (p0 - p); -K_r R0 log3(R0^T R)]``.

    The frame is at ``(p, rot)`` and its Jacobian is formed from the joint Jacobians over ``cols``
    (:func:`frame_jacobian`). Adds the Gauss-Newton stiffness ``J^T diag(K_p, K_r) J`` when asked.
    """
    jac = frame_jacobian(joint_jacobians, cols, p)
    rel = np.empty((3, 3))  # R0^T R (3x3 loops: a BLAS call costs more than the product)
    for i in range(3):
        for j in range(3):
            rel[i, j] = rot0[0, i] * rot[0, j] + rot0[1, i] * rot[1, j] + rot0[2, i] * rot[2, j]
    log = log3(rel)
    err = np.empty(3)
    for i in range(3):
        err[i] = rot0[i, 0] * log[0] + rot0[i, 1] * log[1] + rot0[i, 2] * log[2]
    attractor(jac[:3], cols, p0, p, k_lin, np.inf, 0.0, tau, stiff, with_stiffness)
    attractor(jac[3:], cols, np.zeros(3), err, k_rot, np.inf, 0.0, tau, stiff, with_stiffness)


@_jit
def joint_wall(
    q,
    v,
    iq,
    iv,
    mid,
    inv_delta,
    gain_scale,
    stiffness_scale,
    lookahead,
    tau,
    stiff,
    kw_a,
    kw_b,
    corr,
    with_corr,
):
    """The range-of-motion walls of one joint (coordinate ``iq``, velocity ``iv``).

    ``tau_iv -= K (e^{(x-q_max)/D} - e^{(q_min-x)/D})`` at ``x = q + T v`` (the joint extrapolated
    by the lookahead ``T`` [s] at the flow's velocity ``v``; ``T = 0`` is the paper's wall). With
    ``a = (x - mid) / D`` the two exponentials are ``e^{-k/2} e^a`` and ``e^{-k/2} / e^a``, so
    ``gain_scale = K e^{-k/2}`` and ``stiffness_scale = K e^{-k/2} / D``. The wall's derivative
    ``k_w`` is added on the diagonal of ``stiff`` weighted by ``kw_a + kw_b T`` (see
    :func:`program_run`), and ``T k_w v`` to ``corr`` when ``with_corr``.
    """
    x = q[iq]
    if lookahead != 0.0:
        x += lookahead * v[iv]
    e = math.exp((x - mid) * inv_delta)
    inv = 1.0 / e if e > 0.0 else math.inf  # far below the lower limit: exp underflows
    tau[iv] -= gain_scale * (e - inv)
    weight = kw_a + kw_b * lookahead
    if weight != 0.0 or with_corr:
        k = stiffness_scale * (e + inv)
        stiff[iv, iv] += weight * k
        if with_corr:
            corr[iv] += lookahead * k * v[iv]


@_jit
def support_walls(
    com,
    v,
    axes,
    normals,
    offsets,
    inv_delta,
    gain,
    lookahead,
    jac_app,
    cols_app,
    jac_com,
    tau,
    stiff,
    kw_a,
    kw_b,
    corr,
    with_corr,
):
    """CoM walls on the edges ``n_i . p <= b_i`` of a support: ``F = -K sum_i e^{-d_i/D} n_i``.

    ``p = com[axes] + T (J_com v)[axes]`` is the ground projection of the CoM extrapolated by the
    lookahead ``T`` [s] at the flow's velocity ``v`` (``T = sqrt(h / g)`` makes it the capture
    point; ``T = 0`` is the paper's CoM). The force acts through ``jac_app`` (rows indexed by
    ``axes``, columns ``cols_app``): the CoM Jacobian itself or a frame's. Adds ``tau += J_app^T F``;
    the stiffness ``K_w = J_app^T (K / D) sum_i w_i n_i n_i^T J_com`` goes into ``stiff`` weighted
    by ``kw_a + kw_b T`` (see :func:`program_run`), and ``T K_w v`` into ``corr`` when ``with_corr``.
    """
    n_edges, dim = normals.shape
    nv = jac_com.shape[1]
    m = cols_app.shape[0]
    point = np.empty(dim)
    for r in range(dim):
        point[r] = com[axes[r]]
        if lookahead != 0.0:
            acc = 0.0
            for b in range(nv):
                acc += jac_com[axes[r], b] * v[b]
            point[r] += lookahead * acc
    force = np.zeros(dim)
    hess = np.zeros((dim, dim))
    for e in range(n_edges):
        proj = 0.0
        for r in range(dim):
            proj += normals[e, r] * point[r]
        w = math.exp((proj - offsets[e]) * inv_delta)
        for r in range(dim):
            force[r] -= gain * w * normals[e, r]
            for s in range(dim):
                hess[r, s] += gain * inv_delta * w * normals[e, r] * normals[e, s]
    for a in range(m):
        acc = 0.0
        for r in range(dim):
            acc += jac_app[axes[r], a] * force[r]
        tau[cols_app[a]] += acc
    weight = kw_a + kw_b * lookahead
    if weight != 0.0 or with_corr:
        hj = np.zeros((dim, nv))
        for r in range(dim):
            for s in range(dim):
                if hess[r, s] != 0.0:
                    for b in range(nv):
                        hj[r, b] += hess[r, s] * jac_com[axes[s], b]
        hjv = np.zeros(dim)
        if with_corr:
            for r in range(dim):
                acc = 0.0
                for b in range(nv):
                    acc += hj[r, b] * v[b]
                hjv[r] = lookahead * acc
        for a in range(m):
            row = cols_app[a]
            for r in range(dim):
                ja = jac_app[axes[r], a]
                if ja != 0.0:
                    if weight != 0.0:
                        for b in range(nv):
                            stiff[row, b] += weight * ja * hj[r, b]
                    if with_corr:
                        corr[row] += ja * hjv[r]


@_jit
def frame_support_walls(
    joint_jacobians,
    cols,
    p,
    com,
    v,
    axes,
    normals,
    offsets,
    inv_delta,
    gain,
    lookahead,
    jac_com,
    tau,
    stiff,
    kw_a,
    kw_b,
    corr,
    with_corr,
):
    """:func:`support_walls` with the force applied at a frame at ``p`` (the paper's pelvis)."""
    jac = frame_jacobian(joint_jacobians, cols, p)
    support_walls(
        com,
        v,
        axes,
        normals,
        offsets,
        inv_delta,
        gain,
        lookahead,
        jac,
        cols,
        jac_com,
        tau,
        stiff,
        kw_a,
        kw_b,
        corr,
        with_corr,
    )


@_jit_reassoc
def _cholesky_factor(lhs):
    """Cholesky factor ``L`` of ``lhs`` in its lower triangle, in place; False if not SPD."""
    n = lhs.shape[0]
    for j in range(n):
        d = lhs[j, j]
        for k in range(j):
            d -= lhs[j, k] * lhs[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        lhs[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, n):
            acc = lhs[i, j]
            for k in range(j):
                acc -= lhs[i, k] * lhs[j, k]
            lhs[i, j] = acc * inv
    return True


@_jit_reassoc
def _cholesky_substitute(factor, rhs):
    """Solve ``L L^T x = rhs`` in place with the factor of :func:`_cholesky_factor`."""
    n = rhs.shape[0]
    for i in range(n):  # L y = rhs
        acc = rhs[i]
        for k in range(i):
            acc -= factor[i, k] * rhs[k]
        rhs[i] = acc / factor[i, i]
    for i in range(n - 1, -1, -1):  # L^T x = y
        acc = rhs[i]
        for k in range(i + 1, n):
            acc -= factor[k, i] * rhs[k]
        rhs[i] = acc / factor[i, i]


@_jit
def _cholesky_solve(lhs, rhs):
    """Solve ``lhs x = rhs`` in place (``rhs`` becomes ``x``) by Cholesky on the lower triangle.

    Returns False (``lhs`` spoilt, ``rhs`` kept) when ``lhs`` is not positive definite.
    """
    if not _cholesky_factor(lhs):
        return False
    _cholesky_substitute(lhs, rhs)
    return True


@_jit
def _lu_solve(lhs, rhs):
    """Solve ``lhs x = rhs`` in place by Gaussian elimination with partial pivoting.

    Returns False when ``lhs`` is singular (or not finite).
    """
    n = rhs.shape[0]
    for k in range(n):
        pivot, best = k, abs(lhs[k, k])
        for i in range(k + 1, n):
            v = abs(lhs[i, k])
            if v > best:
                pivot, best = i, v
        if not best > 0.0:
            return False
        if pivot != k:
            for j in range(n):
                lhs[k, j], lhs[pivot, j] = lhs[pivot, j], lhs[k, j]
            rhs[k], rhs[pivot] = rhs[pivot], rhs[k]
        inv = 1.0 / lhs[k, k]
        for i in range(k + 1, n):
            f = lhs[i, k] * inv
            if f != 0.0:
                for j in range(k + 1, n):
                    lhs[i, j] -= f * lhs[k, j]
                rhs[i] -= f * rhs[k]
    for k in range(n - 1, -1, -1):
        acc = rhs[k]
        for j in range(k + 1, n):
            acc -= lhs[k, j] * rhs[j]
        rhs[k] = acc / lhs[k, k]
    return True


@_jit
def implicit_solve(stiff, compliance, tau, dt, lhs, symmetric, dq):
    """Solve ``(I + dt C K) dq = dt C tau`` into ``dq`` (n,); returns ``max |dq|`` (NaN if not finite).

    ``lhs`` (n, n) is a work buffer, overwritten. With a ``symmetric`` positive semi-definite ``K``
    (every built-in field's, unless the balance force acts at a frame) the system is solved as
    ``(I + S K S) y = S tau``, ``dq = S y`` with ``S = sqrt(dt C)``: symmetric positive definite, so
    a Cholesky factorisation (half the work of LU); otherwise (or should Cholesky fail) by LU with
    partial pivoting. For the few tens of unknowns of a robot these loops beat a LAPACK call, whose
    overhead dominates. A singular system gives NaN.
    """
    n = tau.shape[0]
    solved = False
    if symmetric:
        scale = np.empty(n)
        for a in range(n):
            scale[a] = math.sqrt(dt * compliance[a])
        for a in range(n):
            for b in range(a + 1):
                lhs[a, b] = scale[a] * stiff[a, b] * scale[b]
            lhs[a, a] += 1.0
            dq[a] = scale[a] * tau[a]
        solved = _cholesky_solve(lhs, dq)
        if solved:
            for a in range(n):
                dq[a] *= scale[a]
    if not solved:
        for a in range(n):
            dtc = dt * compliance[a]
            for b in range(n):
                lhs[a, b] = dtc * stiff[a, b]
            lhs[a, a] += 1.0
            dq[a] = dtc * tau[a]
        if not _lu_solve(lhs, dq):
            dq[:] = math.nan
            return math.nan
    largest = 0.0
    for a in range(n):
        v = abs(dq[a])
        if not v <= largest:  # also propagates NaN
            largest = v
    return largest


@_jit_reassoc
def cone_violation(wrench, faces, start):
    """Largest ``A_i @ wrench[k, i]`` over the feet ``i`` and their faces, per sample ``k``.

    ``wrench`` (N, n_feet, 6) are contact-frame wrenches; ``faces`` (M, 6) the feet's face normals
    stacked, foot ``i`` in rows ``start[i]:start[i + 1]``. Returns (N,) (> 0: outside a cone). A
    kernel rather than a (N, 6) x (6, M) product, which a threaded BLAS would spread over threads
    that cost more than they save.
    """
    n, feet = wrench.shape[0], wrench.shape[1]
    out = np.empty(n)
    for k in range(n):
        top = -np.inf
        for i in range(feet):
            w0, w1, w2 = wrench[k, i, 0], wrench[k, i, 1], wrench[k, i, 2]
            w3, w4, w5 = wrench[k, i, 3], wrench[k, i, 4], wrench[k, i, 5]
            for r in range(start[i], start[i + 1]):
                acc = (
                    faces[r, 0] * w0
                    + faces[r, 1] * w1
                    + faces[r, 2] * w2
                    + faces[r, 3] * w3
                    + faces[r, 4] * w4
                    + faces[r, 5] * w5
                )
                if acc > top:
                    top = acc
        out[k] = top
    return out


@_jit
def largest_speed(compliance, tau):
    """``max_i |C_i tau_i|`` [rad/s or m/s] (NaN if any is NaN): the fastest joint of ``C tau``."""
    largest = 0.0
    for a in range(tau.shape[0]):
        v = abs(compliance[a] * tau[a])
        if not v <= largest:
            largest = v
    return largest


@_jit
def largest_abs(x):
    """``max_i |x_i|`` (NaN if any is NaN, 0 for an empty array)."""
    largest = 0.0
    for a in range(x.shape[0]):
        v = abs(x[a])
        if v > largest:
            largest = v
        elif v != v:  # NaN: a later finite value must not hide it
            return v
    return largest


@_jit
def record_sample(i, t, q, com, frames, out_t, out_q, out_com, out_frames):
    """Copy one sample (time, configuration, CoM and the frames' live translations) into row ``i``."""
    out_t[i] = t
    for a in range(q.shape[0]):
        out_q[i, a] = q[a]
    for a in range(3):
        out_com[i, a] = com[a]
    for f in range(len(frames)):
        p = frames[f]
        for a in range(3):
            out_frames[i, f, a] = p[a]


# ---------------------------------------------------------------------- field programs
# The built-in fields packed as rows of one int and one float table (see pmp_pin/program.py), so a
# step evaluates them all, and solves, in one call: the per-call cost of a kernel (~0.1 us per array
# argument) and of the Python around it, paid once per step instead of once per field.
ATTRACT = 0
"""ints: kind, frame slot, k, axis 0..2, pieces after the first; floats: start (3), delta (3),
stiffness, saturation |e|^2, max force, t0, T (the moving target ``start + rho((t - t0) / T)
delta``). The next ``pieces`` rows are PIECE rows: a sequence's later segments, whose displacements
add to the target."""
WALL = 1
"""ints: kind, q index, v index; floats: mid, 1 / D, gain scale, stiffness scale, lookahead T [s]."""
SUPPORT = 2
"""ints: kind, frame slot (-1: at the CoM), dim, axis 0..1, edges; floats: 1 / D, gain, lookahead
T [s]. The next ``edges`` rows are EDGE rows."""
EDGE = 3
"""floats: normal (dim values in columns 0..1), offset (column 2)."""
ANCHOR = 4
"""ints: kind, frame slot; floats: p0 (3), R0 (9, row-major), K_p, K_r."""
PIECE = 5
"""floats: delta (3), t0, T: ``rho((t - t0) / T) delta`` added to its ATTRACT row's target."""
INT_WIDTH = 7
FLOAT_WIDTH = 14


@_jit
def program_accumulate(
    t,
    q,
    v,
    tau,
    stiff,
    kw_a,
    kw_b,
    corr,
    with_corr,
    look,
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
):
    """Add the torque (and stiffness) of every packed term, with the fields' own kernels.

    ``translations`` / ``rotations`` are tuples of live views of the program's frames (slot order),
    ``cols[col_ptr[s]:col_ptr[s + 1]]`` the Jacobian columns of slot ``s``; ``t`` the time [s], ``v``
    the flow's velocity (read by walls with a lookahead). Every term's stiffness ``K`` is added
    weighted by ``kw_a``; a wall with a lookahead ``T`` adds its own weighted by ``kw_a + kw_b T``
    and, when ``with_corr``, ``T K v`` to ``corr`` (see :func:`program_run`). With ``look`` False every
    wall acts on the present state (``T = 0``).
    """
    rot0 = np.empty((3, 3))
    with_stiffness = kw_a != 0.0
    r = 0
    while r < ints.shape[0]:
        kind = ints[r, 0]
        if kind == ATTRACT:
            slot, k, pieces = ints[r, 1], ints[r, 2], ints[r, 6]
            start = floats[r, 0:k]
            if pieces > 0:  # a sequence: the later segments' displacements move the start
                start = start.copy()
                for e in range(r + 1, r + 1 + pieces):
                    rho_e = rho_at((t - floats[e, 3]) / floats[e, 4])
                    for i in range(k):
                        start[i] += rho_e * floats[e, i]
            frame_attractor(
                joint_jacobians,
                cols[col_ptr[slot] : col_ptr[slot + 1]],
                translations[slot],
                ints[r, 3 : 3 + k],
                start,
                floats[r, 3 : 3 + k],
                rho_at((t - floats[r, 9]) / floats[r, 10]),
                floats[r, 6],
                floats[r, 7],
                floats[r, 8],
                tau,
                stiff,
                with_stiffness,
            )
            r += 1 + pieces
        elif kind == WALL:
            joint_wall(
                q,
                v,
                ints[r, 1],
                ints[r, 2],
                floats[r, 0],
                floats[r, 1],
                floats[r, 2],
                floats[r, 3],
                floats[r, 4] if look else 0.0,
                tau,
                stiff,
                kw_a,
                kw_b,
                corr,
                with_corr,
            )
            r += 1
        elif kind == SUPPORT:
            slot, dim, edges = ints[r, 1], ints[r, 2], ints[r, 5]
            axes = ints[r, 3 : 3 + dim]
            normals = np.empty((edges, dim))  # contiguous copies: the fields' own specialisation
            offsets = np.empty(edges)
            for e in range(edges):
                for c in range(dim):
                    normals[e, c] = floats[r + 1 + e, c]
                offsets[e] = floats[r + 1 + e, 2]
            if slot < 0:
                support_walls(
                    com,
                    v,
                    axes,
                    normals,
                    offsets,
                    floats[r, 0],
                    floats[r, 1],
                    floats[r, 2] if look else 0.0,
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
                    floats[r, 0],
                    floats[r, 1],
                    floats[r, 2] if look else 0.0,
                    jac_com,
                    tau,
                    stiff,
                    kw_a,
                    kw_b,
                    corr,
                    with_corr,
                )
            r += 1 + edges
        elif kind == ANCHOR:
            slot = ints[r, 1]
            for i in range(3):
                for j in range(3):
                    rot0[i, j] = floats[r, 3 + 3 * i + j]
            frame_anchor(
                joint_jacobians,
                cols[col_ptr[slot] : col_ptr[slot + 1]],
                translations[slot],
                rotations[slot],
                floats[r, 0:3],
                rot0,
                floats[r, 12],
                floats[r, 13],
                tau,
                stiff,
                with_stiffness,
            )
            r += 1
        else:  # EDGE rows are consumed by their SUPPORT row, PIECE rows by their ATTRACT row
            r += 1


ADD, STEP, VELOCITY, ADD_STEP, ADD_VELOCITY = 0, 1, 2, 3, 4
"""What :func:`program_run` does (one compiled entry point: each entry that calls the program costs
seconds of compilation on the first run)."""


@_jit
def program_run(
    stage,
    t,
    q,
    v,
    dt,
    lookahead,
    compliance,
    symmetric,
    out,
    tau,
    corr,
    stiff,
    lhs,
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
):
    """Run a program at time ``t`` [s], configuration ``q`` and flow velocity ``v``.

    With ``lookahead`` (False: every wall acts on the present state) a wall with a lookahead ``T`` is
    evaluated at the extrapolated position ``x + T x_dot`` (the
    capture point for the CoM). The flow then depends on its own velocity; both steps solve for it
    linearised around ``v`` (the last step's velocity), with the wall's stiffness ``K_w`` at that
    point: ``x_dot`` enters through ``T K_w (x_dot - v)``.

    ``ADD``
        Add the terms' torque to ``tau`` and, when ``stiff`` is (nv, nv), their stiffness to it.
        Returns 0.
    ``STEP``
        One linearly-implicit step: ``tau``, ``stiff`` and ``corr`` are zeroed and filled as by
        ``ADD_STEP``, then :func:`implicit_solve` writes ``out`` from
        ``(I + dt C K + C T K_w) out = dt C (tau + T K_w v)`` (``lhs`` is its work buffer; ``corr``
        holds the right-hand side's torque afterwards).
    ``VELOCITY``
        ``out = dt C tau`` (``tau`` zeroed and filled; ``dt = 1`` gives ``q_dot``); with a
        ``lookahead`` term, ``(I + C T K_w) out = dt C (tau + T K_w v)`` (terms as by
        ``ADD_VELOCITY``).
    ``ADD_STEP`` / ``ADD_VELOCITY``
        Add the terms of those two to ``tau``, ``stiff`` (``K + (T / dt) K_w``, resp. ``T K_w``)
        and ``corr`` (``T K_w v``), without solving (a composer with Python fields solves).

    ``STEP`` and ``VELOCITY`` return ``max |out|`` (NaN if not finite).
    """
    nv = tau.shape[0]
    if stage in (STEP, VELOCITY):
        tau[:] = 0.0
    if stage == STEP or (stage == VELOCITY and lookahead):
        stiff[:, :] = 0.0
        corr[:] = 0.0
    kw_a, kw_b, with_corr = 0.0, 0.0, False
    if stage == ADD:
        kw_a = 1.0 if stiff.shape[0] == nv else 0.0
    elif stage in (STEP, ADD_STEP):
        kw_a, kw_b, with_corr = 1.0, 1.0 / dt, True
    elif stage == ADD_VELOCITY or (stage == VELOCITY and lookahead):
        kw_b, with_corr = 1.0, True
    program_accumulate(
        t,
        q,
        v,
        tau,
        stiff,
        kw_a,
        kw_b,
        corr,
        with_corr,
        lookahead,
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
    )
    if stage == STEP:
        for i in range(nv):
            corr[i] += tau[i]
        return implicit_solve(stiff, compliance, corr, dt, lhs, symmetric, out)
    if stage == VELOCITY:
        if lookahead:
            for i in range(nv):
                corr[i] += tau[i]
            implicit_solve(stiff, compliance, corr, 1.0, lhs, symmetric, out)
            for i in range(nv):
                out[i] *= dt
        else:
            for i in range(nv):
                out[i] = dt * compliance[i] * tau[i]
        return largest_abs(out)
    return 0.0
