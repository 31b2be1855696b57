"""Compiled kernels (numba): the hot loop's arithmetic, cached on disk after the first run.

- :mod:`~pmp_pin.kernels.fields` -- the built-in fields' formulas (attractor, walls, anchor) and
  frame Jacobians from the joint Jacobians;
- :mod:`~pmp_pin.kernels.linalg` -- the implicit step's solve (Cholesky, LU) and its reductions;
- :mod:`~pmp_pin.kernels.layout` / :mod:`~pmp_pin.kernels.dispatch` -- the compiled program: the
  tables' schema, and the fields' terms evaluated (and the step solved) in one call;
- :mod:`~pmp_pin.kernels.samples` -- per-sample kernels of a plan's record and checks;
- :mod:`~pmp_pin.kernels.contact` -- the contact split's optimum on a guessed active set, with its
  KKT certificate;
- :mod:`~pmp_pin.kernels.jit` -- how they are compiled and cached.

The kernels other modules call are importable from here.
"""

from .fields import attractor, frame_jacobian, frame_jacobian_into, log3, rho_at
from .linalg import implicit_solve, largest_abs, largest_speed
from .samples import outside_cones, record_sample

__all__ = [
    "attractor",
    "frame_jacobian",
    "frame_jacobian_into",
    "implicit_solve",
    "largest_abs",
    "largest_speed",
    "log3",
    "outside_cones",
    "record_sample",
    "rho_at",
]
