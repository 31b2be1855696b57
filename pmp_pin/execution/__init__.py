"""Execution of a plan in a physics engine (MuJoCo, from the optional ``sim`` extra).

The layout is the pipeline:

- :mod:`~pmp_pin.execution.engine` -- the MuJoCo import, with a one-line error when it is missing;
- :mod:`~pmp_pin.execution.builder` -- a MuJoCo model built from the Pinocchio model (any URDF, no
  meshes): bodies, inertias, joints, limits, actuators, feet on a ground plane;
- :mod:`~pmp_pin.execution.tracker` -- feed-forward torques plus joint PD at MuJoCo's step;
- :mod:`~pmp_pin.execution.report` -- the ``execution`` metrics and ``executed.npz``;
- :mod:`~pmp_pin.execution.run` -- a run's plan in, an execution and its metrics out;
- :mod:`~pmp_pin.execution.figure` -- ``figures/execution.png``.

Only :mod:`.engine` is imported here, so ``import pmp_pin`` never needs MuJoCo.
"""

from .engine import ENGINES, INSTALL_HINT, check_engine, import_mujoco

__all__ = ["ENGINES", "INSTALL_HINT", "check_engine", "import_mujoco"]
