"""Compiled kernels (numba) of the built-in fields and of the implicit step: the hot loop's arithmetic.

Each field keeps its formula here, in one place, and calls it from ``accumulate``: a few scalar loops
that numba compiles once (cached on disk) replace a dozen small numpy calls per field and step, whose
interpreter overhead dominated the planning time. All kernels *add* into the caller's buffers.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True)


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
    _frame_columns(joint_jacobians, cols, p, out, False)
    return out


@_jit
def frame_jacobian_into(joint_jacobians, cols, p, out):
    """:func:`frame_jacobian` written into the columns ``cols`` of ``out`` (6, nv) (others kept)."""
    _frame_columns(joint_jacobians, cols, p, out, True)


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
    """The rotation vector of a rotation matrix (``pin.log3``), robust near 0 and near pi."""
    cos = 0.5 * (rot[0, 0] + rot[1, 1] + rot[2, 2] - 1.0)
    cos = min(1.0, max(-1.0, cos))
    theta = math.acos(cos)
    out = np.empty(3)
    out[0] = rot[2, 1] - rot[1, 2]
    out[1] = rot[0, 2] - rot[2, 0]
    out[2] = rot[1, 0] - rot[0, 1]
    if theta < 1e-6:
        scale = 0.5 + theta * theta / 12.0
    elif theta < math.pi - 1e-3:
        scale = theta / (2.0 * math.sin(theta))
    else:  # near pi: the axis from the diagonal, the sign from the skew part
        for i in range(3):
            axis = math.sqrt(max(0.0, (rot[i, i] - cos) / (1.0 - cos)))
            out[i] = theta * (axis if out[i] >= 0.0 else -axis)
        return out
    for i in range(3):
        out[i] *= scale
    return out


@_jit
def frame_anchor(joint_jacobians, cols, p, rot, p0, rot0, k_lin, k_rot, tau, stiff, with_stiffness):
    """A 6D spring holding a frame at ``(p0, rot0)``: ``J^T [K_p (p0 - p); -K_r R0 log3(R0^T R)]``.

    The frame is at ``(p, rot)``; its Jacobian is formed from the joint Jacobians over ``cols``
    (:func:`frame_jacobian`). Adds the Gauss-Newton stiffness ``J^T diag(K_p, K_r) J`` when asked.
    """
    jac = frame_jacobian(joint_jacobians, cols, p)
    rel = rot0.T @ rot
    err = rot0 @ log3(rel)
    zero = np.zeros(3)
    attractor(jac[:3], cols, p0, p, k_lin, np.inf, 0.0, tau, stiff, with_stiffness)
    attractor(jac[3:], cols, zero, err, k_rot, np.inf, 0.0, tau, stiff, with_stiffness)


@_jit
def joint_walls(
    q, idx_q, idx_v, mid, inv_delta, gain_scale, stiffness_scale, tau, stiff, with_stiffness
):
    """Range-of-motion walls: ``tau_i -= K (e^{(q-q_max)/D} - e^{(q_min-q)/D})`` and its derivative.

    With ``a = (q - mid) / D`` the two exponentials are ``e^{-k/2} e^a`` and ``e^{-k/2} / e^a``, so
    ``gain_scale = K e^{-k/2}`` and ``stiffness_scale = K e^{-k/2} / D``.
    """
    for m in range(idx_q.shape[0]):
        e = math.exp((q[idx_q[m]] - mid[m]) * inv_delta[m])
        inv = 1.0 / e
        v = idx_v[m]
        tau[v] -= gain_scale * (e - inv)
        if with_stiffness:
            stiff[v, v] += stiffness_scale[m] * (e + inv)


@_jit
def support_walls(
    com,
    axes,
    normals,
    offsets,
    inv_delta,
    gain,
    jac_app,
    cols_app,
    jac_com,
    tau,
    stiff,
    with_stiffness,
):
    """CoM walls on the edges ``n_i . p <= b_i`` of a support: ``F = -K sum_i e^{-d_i/D} n_i``.

    ``p = com[axes]`` is the CoM's ground projection. The force acts through ``jac_app`` (rows
    indexed by ``axes``, columns ``cols_app``): the CoM Jacobian itself or a frame's. Adds
    ``tau += J_app^T F`` and the stiffness ``J_app^T (K / D) sum_i w_i n_i n_i^T J_com``.
    """
    n_edges, dim = normals.shape
    nv = jac_com.shape[1]
    m = cols_app.shape[0]
    force = np.zeros(dim)
    hess = np.zeros((dim, dim))
    for e in range(n_edges):
        proj = 0.0
        for r in range(dim):
            proj += normals[e, r] * com[axes[r]]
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
    if with_stiffness:
        hj = np.zeros((dim, nv))
        for r in range(dim):
            for s in range(dim):
                if hess[r, s] != 0.0:
                    for b in range(nv):
                        hj[r, b] += hess[r, s] * jac_com[axes[s], b]
        for a in range(m):
            row = cols_app[a]
            for r in range(dim):
                ja = jac_app[axes[r], a]
                if ja != 0.0:
                    for b in range(nv):
                        stiff[row, b] += ja * hj[r, b]


@_jit
def frame_support_walls(
    joint_jacobians,
    cols,
    p,
    com,
    axes,
    normals,
    offsets,
    inv_delta,
    gain,
    jac_com,
    tau,
    stiff,
    with_stiffness,
):
    """:func:`support_walls` with the force applied at a frame at ``p`` (the paper's pelvis)."""
    jac = frame_jacobian(joint_jacobians, cols, p)
    support_walls(
        com,
        axes,
        normals,
        offsets,
        inv_delta,
        gain,
        jac,
        cols,
        jac_com,
        tau,
        stiff,
        with_stiffness,
    )


@_jit
def implicit_solve(stiff, compliance, tau, dt, lhs):
    """Solve ``(I + dt C K) dq = dt C tau``; returns ``dq`` and ``max |dq|`` (NaN if not finite).

    Gaussian elimination with partial pivoting in the work buffer ``lhs`` (n, n), overwritten (for
    the few tens of unknowns of a robot this beats a LAPACK call, whose overhead dominates). A
    singular system gives NaN.
    """
    n = tau.shape[0]
    dq = np.empty(n)
    for a in range(n):
        dtc = dt * compliance[a]
        for b in range(n):
            lhs[a, b] = dtc * stiff[a, b]
        lhs[a, a] += 1.0
        dq[a] = dtc * tau[a]
    for k in range(n):
        pivot, best = k, abs(lhs[k, k])
        for i in range(k + 1, n):
            v = abs(lhs[i, k])
            if v > best:
                pivot, best = i, v
        if not best > 0.0:  # singular (or NaN)
            dq[:] = math.nan
            return dq, math.nan
        if pivot != k:
            for j in range(n):
                lhs[k, j], lhs[pivot, j] = lhs[pivot, j], lhs[k, j]
            dq[k], dq[pivot] = dq[pivot], dq[k]
        inv = 1.0 / lhs[k, k]
        for i in range(k + 1, n):
            f = lhs[i, k] * inv
            if f != 0.0:
                for j in range(k + 1, n):
                    lhs[i, j] -= f * lhs[k, j]
                dq[i] -= f * dq[k]
    largest = 0.0
    for k in range(n - 1, -1, -1):
        acc = dq[k]
        for j in range(k + 1, n):
            acc -= lhs[k, j] * dq[j]
        dq[k] = acc / lhs[k, k]
        v = abs(dq[k])
        if not v <= largest:  # also propagates NaN
            largest = v
    return dq, largest


@_jit
def contact_split(jac, base, full, grav, wrench):
    """Minimum-norm contact wrenches for the base rows of ``full`` and ``grav`` (in place).

    For each sample ``k``, ``jac[k]`` (m, nv) stacks the feet's world-aligned Jacobians; with
    ``J_b = jac[k][:, base]`` the wrenches ``w = J_b (J_b^T J_b)^-1 tau_b`` are subtracted as
    ``tau -= jac^T w`` from both torque vectors ``full[k]`` and ``grav[k]`` (nv,); ``wrench[k]`` (m,)
    receives the one of ``full``. Returns the largest base residual left.
    """
    n, m, nv = jac.shape
    nb = base.shape[0]
    jb = np.empty((m, nb))
    rhs = np.empty((nb, 2))
    largest = 0.0
    for k in range(n):
        for i in range(m):
            for j in range(nb):
                jb[i, j] = jac[k, i, base[j]]
        for j in range(nb):
            rhs[j, 0] = full[k, base[j]]
            rhs[j, 1] = grav[k, base[j]]
        sol = np.linalg.solve(jb.T @ jb, rhs)
        w = jb @ sol
        for a in range(nv):
            acc0 = 0.0
            acc1 = 0.0
            for i in range(m):
                acc0 += jac[k, i, a] * w[i, 0]
                acc1 += jac[k, i, a] * w[i, 1]
            full[k, a] -= acc0
            grav[k, a] -= acc1
        for i in range(m):
            wrench[k, i] = w[i, 0]
        for j in range(nb):
            largest = max(largest, abs(full[k, base[j]]))
    return largest
