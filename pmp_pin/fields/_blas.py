"""In-place accumulation with BLAS, for the fields' hot path (one call instead of three numpy ops).

``add_jt_f(tau, J, f, a)`` does ``tau += a J^T f`` and ``add_jt_j(K, A, B, a)`` does
``K += a A^T B``; ``K`` must be Fortran-ordered (the composer's buffer is) for BLAS to write in
place, otherwise the result is copied back.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.blas import dgemm, dgemv


def add_jt_f(tau: np.ndarray, jac: np.ndarray, force: np.ndarray, alpha: float = 1.0) -> None:
    """``tau += alpha * jac.T @ force`` in place."""
    out = dgemv(alpha, jac, force, beta=1.0, y=tau, trans=1, overwrite_y=1)
    if out is not tau:
        tau[...] = out


def add_jt_j(
    stiffness: np.ndarray, left: np.ndarray, right: np.ndarray, alpha: float = 1.0
) -> None:
    """``stiffness += alpha * left.T @ right`` in place."""
    out = dgemm(alpha, left, right, beta=1.0, c=stiffness, trans_a=1, overwrite_c=1)
    if out is not stiffness:
        stiffness[...] = out
