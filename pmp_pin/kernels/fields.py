"""The built-in fields' formulas, compiled: each field's torque and stiffness in a few scalar loops.

Each field keeps its formula here, in one place, and calls it from ``accumulate`` (alone, or packed
with the others in :mod:`pmp_pin.kernels.dispatch`): a few scalar loops that numba compiles once
(cached on disk) replace a dozen small numpy calls per field and step, whose interpreter overhead
dominated the planning time. All kernels *add* into the caller's buffers. Frame Jacobians are formed
here from Pinocchio's joint Jacobians (:func:`frame_jacobian`).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import compiled, jit


@compiled(inline="never")
def _runtime(flag):
    """``flag`` as a run-time bool.

    A literal ``True``/``False`` passed to a kernel compiles a specialisation of it (and of all it
    calls) per value, multiplying the first-run compile time.
    """
    return flag if flag else False


@jit
def rho_at(d):
    """Minimum-jerk time scaling ``6 d^5 - 15 d^4 + 10 d^3`` of one float, 0 before 0, 1 after 1.

    (:func:`pmp_pin.moving_target.rho` is the vectorised form.)
    """
    if d <= 0.0:
        return 0.0
    if d >= 1.0:
        return 1.0
    return d * d * d * (10.0 + d * (-15.0 + 6.0 * d))


@jit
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


@jit
def frame_jacobian(joint_jacobians, cols, p):
    """A frame's world-aligned Jacobian (``LOCAL_WORLD_ALIGNED``) over the columns ``cols``.

    ``joint_jacobians`` (6, nv) are Pinocchio's ``data.J`` (each column a joint's motion at the world
    origin, world axes); a frame at ``p`` moves with ``v_p = v_O + w x p``. Returns (6, m) for the
    m columns ``cols`` (the joints supporting the frame: elsewhere the Jacobian is zero).
    """
    out = np.empty((6, cols.shape[0]))
    _frame_columns(joint_jacobians, cols, p, out, _runtime(False))
    return out


@jit
def frame_jacobian_into(joint_jacobians, cols, p, out):
    """:func:`frame_jacobian` written into the columns ``cols`` of ``out`` (6, nv) (others kept)."""
    _frame_columns(joint_jacobians, cols, p, out, _runtime(True))


@jit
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


@jit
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


@jit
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


@jit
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


@jit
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
    :func:`~pmp_pin.kernels.dispatch.program_add`), and ``T k_w v`` to ``corr`` when ``with_corr``.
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


@jit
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
    by ``kw_a + kw_b T`` (see :func:`~pmp_pin.kernels.dispatch.program_add`), and ``T K_w v`` into
    ``corr`` when ``with_corr``.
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


@jit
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
