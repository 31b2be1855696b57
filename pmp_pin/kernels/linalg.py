"""Linear algebra of the implicit step, compiled: its solve and the reductions a step needs.

For the few tens of unknowns of a robot these scalar loops beat a LAPACK call, whose overhead
dominates (see :func:`implicit_solve`).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import jit, jit_reassoc


@jit_reassoc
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


@jit_reassoc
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


@jit
def _cholesky_solve(lhs, rhs):
    """Solve ``lhs x = rhs`` in place (``rhs`` becomes ``x``) by Cholesky on the lower triangle.

    Returns False (``lhs`` spoilt, ``rhs`` kept) when ``lhs`` is not positive definite.
    """
    if not _cholesky_factor(lhs):
        return False
    _cholesky_substitute(lhs, rhs)
    return True


@jit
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


@jit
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


@jit
def largest_speed(compliance, tau):
    """``max_i |C_i tau_i|`` [rad/s or m/s] (NaN if any is NaN): the fastest joint of ``C tau``."""
    largest = 0.0
    for a in range(tau.shape[0]):
        v = abs(compliance[a] * tau[a])
        if not v <= largest:
            largest = v
    return largest


@jit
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
