"""Per-sample kernels of a plan's record and checks: copying a sample, leaving the feet's cones."""

from __future__ import annotations

import numpy as np

from .jit import jit, jit_reassoc


@jit_reassoc
def leaves_cones(wrench, faces, start, tolerance):
    """Whether the feet's wrenches leave a cone: some ``A_i @ wrench[i]`` above ``tolerance * |w|``.

    ``wrench`` (n_feet, 6) are contact-frame wrenches, ``|w|`` their norm over all feet; ``faces``
    (M, 6) the feet's face normals stacked, foot ``i`` in rows ``start[i]:start[i + 1]``. Stops at
    the first face outside.
    """
    feet = wrench.shape[0]
    norm2 = 0.0
    for i in range(feet):
        for a in range(6):
            norm2 += wrench[i, a] * wrench[i, a]
    limit = tolerance * np.sqrt(norm2)
    for i in range(feet):
        w0, w1, w2 = wrench[i, 0], wrench[i, 1], wrench[i, 2]
        w3, w4, w5 = wrench[i, 3], wrench[i, 4], wrench[i, 5]
        for r in range(start[i], start[i + 1]):
            acc = (
                faces[r, 0] * w0
                + faces[r, 1] * w1
                + faces[r, 2] * w2
                + faces[r, 3] * w3
                + faces[r, 4] * w4
                + faces[r, 5] * w5
            )
            if acc > limit:
                return True
    return False


@jit_reassoc
def outside_cones(wrench, faces, start, tolerance):
    """Whether each sample's wrenches leave a foot's cone (:func:`leaves_cones`), shape (N,).

    ``wrench`` (N, n_feet, 6) are contact-frame wrenches. A kernel rather than a (N, 6) x (6, M)
    product, which a threaded BLAS would spread over threads that cost more than they save.
    """
    out = np.zeros(wrench.shape[0], dtype=np.bool_)
    for k in range(wrench.shape[0]):
        out[k] = leaves_cones(wrench[k], faces, start, tolerance)
    return out


@jit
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
