"""pmp_pin: Passive Motion Paradigm whole-body reaching on Pinocchio.

The layout is the architecture:

- :mod:`pmp_pin.robot` -- a URDF or example-robot-data model prepared for PMP;
- :mod:`pmp_pin.state` -- one kinematics pass per configuration, shared by all fields;
- :mod:`pmp_pin.fields` -- focal attractor, range of motion, balance, foot anchors;
- :mod:`pmp_pin.composer` -- ``tau = sum of fields``, ``q_dot = C tau``;
- :mod:`pmp_pin.integrator` / :mod:`pmp_pin.simulate` -- time stepping and the planned motion;
- :mod:`pmp_pin.metrics` -- reach metrics;
- :mod:`pmp_pin.dynamics` -- joint torques by inverse dynamics, Q_peak;
- :mod:`pmp_pin.adaptation` -- compliance adaptation on the peak torque;
- :mod:`pmp_pin.config` / :mod:`pmp_pin.scenario` / :mod:`pmp_pin.runner` -- YAML task runs;
- :mod:`pmp_pin.output`, :mod:`pmp_pin.plots`, :mod:`pmp_pin.viewer` -- run folders, figures, scene;
- :mod:`pmp_pin.sweeps` -- sweeps of many tasks over a process pool or a Dask cluster;
- :mod:`pmp_pin.cli` -- the ``pmp-pin`` command.
"""

from .compliance import compliance_vector
from .composer import Composer
from .config import Config, load_config
from .errors import ConfigError, DivergenceError, ModelError, PmpError, TaskError
from .fields import ComField, Field, FocalField, FootAnchorField, RomField
from .integrator import Integrator
from .limits import joint_ranges
from .metrics import reach_metrics
from .moving_target import MovingTarget
from .robot import Robot
from .runner import RunResult, run
from .simulate import Trajectory, simulate
from .state import RobotState
from .support import Support
from .sweeps import sweep

__version__ = "0.1.0"

__all__ = [
    "ComField",
    "Composer",
    "Config",
    "ConfigError",
    "DivergenceError",
    "Field",
    "FocalField",
    "FootAnchorField",
    "Integrator",
    "ModelError",
    "MovingTarget",
    "PmpError",
    "Robot",
    "RobotState",
    "RomField",
    "RunResult",
    "Support",
    "TaskError",
    "Trajectory",
    "__version__",
    "compliance_vector",
    "joint_ranges",
    "load_config",
    "reach_metrics",
    "run",
    "simulate",
    "sweep",
]
