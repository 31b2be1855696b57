"""The wrench distribution's optimum on a guessed active set, compiled, with its KKT certificate.

The contact split of :class:`pmp_pin.contact.WrenchDistributor` is the QP::

    min  w^T D w / 2     s.t.   X w = b,   A w <= 0

(``D`` diagonal, ``X`` the sample's 6-row balance, ``A`` the feet's cone faces). Along a motion its
active set rarely changes from one sample to the next. Given a guess ``S`` of it, the optimum is one
linear solve: with ``M = [X; A_S]``, ``(M D^-1 M^T) nu = [b; 0]`` and ``w = D^-1 M^T nu``. That point
*is* the QP's optimum exactly when the KKT conditions hold -- every face ``A w <= 0`` (primal) and
the faces' multipliers ``lambda_S = -nu_S >= 0`` (dual) -- which the kernel checks; a guess that fails
them leaves the sample to the QP solver.
"""

from __future__ import annotations

import numpy as np

from . import linalg, samples
from .jit import compiled
from .linalg import _cholesky_solve
from .samples import leaves_cones

jit_kkt = compiled(depends_on=(linalg, samples), fastmath={"reassoc", "contract"})
"""Compiled with the kernels it calls (their sources key its cache); reassociated dot products."""


@jit_kkt
def active_set_sweep(
    mapping,
    rhs,
    samples,
    first,
    faces,
    face_foot,
    start,
    inv_weight,
    active,
    tolerance,
    balance,
    out,
):
    """Solve samples on one active set, in order, until one fails its KKT conditions.

    Args:
        mapping: Balance matrices ``X`` per sample, shape (N, 6, 6 n_feet).
        rhs: Their right-hand sides ``b`` per sample, shape (N, 6).
        samples: The samples to solve, in order, shape (L,) (int64).
        first: Where in ``samples`` to start.
        faces: The feet's cone faces stacked, shape (M, 6); foot ``i`` in rows
            ``start[i]:start[i + 1]``.
        face_foot: The foot of each face row, shape (M,) (int64).
        start: Row offsets of the feet's faces, shape (n_feet + 1,) (int64).
        inv_weight: ``D^-1``, shape (6 n_feet,).
        active: The guessed active set: rows of ``faces``, shape (S,) (int64).
        tolerance: Relative tolerance of the cones and of the multipliers' signs (x ``|w|``,
            x ``|nu|``).
        balance: Relative tolerance of the balance ``|X w - b| <= balance (1 + |b|)`` (max norms).
        out: The solutions, written in row ``samples[j]`` for each solved ``j``, shape (N, 6 n_feet).

    Returns:
        The index in ``samples`` of the first sample this active set does not solve (``L`` when
        it solves them all).
    """
    nv = mapping.shape[2]
    n_feet = start.shape[0] - 1
    n_act = active.shape[0]
    rows = 6 + n_act
    if rows > nv:  # more constraints than unknowns: not a working set
        return first
    m = np.zeros((rows, nv))
    gram = np.empty((rows, rows))
    nu = np.empty(rows)
    w = np.empty(nv)
    for j in range(n_act):
        r = active[j]
        base = 6 * face_foot[r]
        for a in range(6):
            m[6 + j, base + a] = faces[r, a]
    for idx in range(first, samples.shape[0]):
        k = samples[idx]
        for a in range(6):
            for v in range(nv):
                m[a, v] = mapping[k, a, v]
        for a in range(rows):
            for c in range(a + 1):
                acc = 0.0
                for v in range(nv):
                    acc += m[a, v] * inv_weight[v] * m[c, v]
                gram[a, c] = acc
                gram[c, a] = acc
            nu[a] = rhs[k, a] if a < 6 else 0.0
        if not _cholesky_solve(gram, nu):
            return idx
        scale_nu = 0.0
        for a in range(rows):
            scale_nu = max(scale_nu, abs(nu[a]))
        dual_ok = True
        for j in range(n_act):  # lambda_j = -nu_(6+j) >= 0
            if nu[6 + j] > tolerance * scale_nu:
                dual_ok = False
        if not dual_ok:
            return idx
        for v in range(nv):
            acc = 0.0
            for a in range(rows):
                acc += m[a, v] * nu[a]
            w[v] = inv_weight[v] * acc
        b_max = 0.0
        for a in range(6):
            b_max = max(b_max, abs(rhs[k, a]))
        for a in range(6):  # a near-singular solve (dependent rows) must still balance
            acc = -rhs[k, a]
            for v in range(nv):
                acc += m[a, v] * w[v]
            if abs(acc) > balance * (1.0 + b_max):
                return idx
        if leaves_cones(w.reshape((n_feet, 6)), faces, start, tolerance):
            return idx
        for v in range(nv):
            out[k, v] = w[v]
    return samples.shape[0]
