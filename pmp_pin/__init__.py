"""pmp_pin: Passive Motion Paradigm whole-body reaching on Pinocchio.

The layout is the architecture:

- :mod:`pmp_pin.robot` -- a URDF or example-robot-data model prepared for PMP (its loaders in
  :mod:`pmp_pin.robot_loaders`, a model's names and joints in :mod:`pmp_pin.model`);
- :mod:`pmp_pin.state` -- one kinematics pass per configuration, shared by all fields;
- :mod:`pmp_pin.fields` -- focal attractor, range of motion, balance, foot anchors, gaze (their
  config sections and builders in :mod:`pmp_pin.fields.registry`, which also names a user's fields);
- :mod:`pmp_pin.composer` -- ``tau = sum of fields``, ``q_dot = C tau``;
- :mod:`pmp_pin.terms` / :mod:`pmp_pin.program` / :mod:`pmp_pin.kernels` -- the built-in fields as
  compiled terms, packed into one program: one kernel call per step;
- :mod:`pmp_pin.integrator` / :mod:`pmp_pin.simulate` -- time stepping and the planned motion;
- :mod:`pmp_pin.metrics` -- reach metrics;
- :mod:`pmp_pin.dynamics` -- joint torques by inverse dynamics, Q_peak;
- :mod:`pmp_pin.adaptation` -- compliance adaptation on the peak torque;
- :mod:`pmp_pin.config` / :mod:`pmp_pin.scenario` / :mod:`pmp_pin.runner` -- YAML task runs (the
  schema; its loading, YAML reader and messages in ``config_loading``, ``config_yaml``,
  ``config_messages``);
- :mod:`pmp_pin.budget` / :mod:`pmp_pin.checks` -- the limits on a run's length, the API's argument
  checks;
- :mod:`pmp_pin.output`, :mod:`pmp_pin.plots`, :mod:`pmp_pin.viewer` -- run folders, figures, scene;
- :mod:`pmp_pin.inspect` -- what a model offers: frames, joints, suggested feet and hands;
- :mod:`pmp_pin.sweeps` -- sweeps of many tasks over a process pool or a Dask cluster;
- :mod:`pmp_pin.cli` -- the ``pmp-pin`` command.

The public names below are imported on first use (PEP 562), so ``import pmp_pin`` and the
commands that need no compiled kernels (``pmp-pin --help``, ``inspect``) do not pay for numba.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING

__version__ = "0.1.0"

_PUBLIC = {
    "ComField": ".fields",
    "Composer": ".composer",
    "Config": ".config",
    "ConfigError": ".errors",
    "DivergenceError": ".errors",
    "Field": ".fields",
    "FocalField": ".fields",
    "FootAnchorField": ".fields",
    "GazeField": ".fields",
    "Integrator": ".integrator",
    "LimitError": ".errors",
    "ModelError": ".errors",
    "MovingTarget": ".moving_target",
    "OrientationField": ".fields.orientation",
    "PmpError": ".errors",
    "Robot": ".robot",
    "RobotState": ".state",
    "RomField": ".fields",
    "RunResult": ".runner",
    "SceneData": ".viewer",
    "Segment": ".moving_target",
    "SequenceTarget": ".moving_target",
    "Support": ".support",
    "TaskError": ".errors",
    "TorqueProfile": ".dynamics",
    "Trajectory": ".simulate",
    "compliance_vector": ".compliance",
    "joint_ranges": ".limits",
    "load_config": ".config",
    "reach_metrics": ".metrics",
    "run": ".runner",
    "simulate": ".simulate",
    "sweep": ".sweeps",
    "torque_profile": ".dynamics",
}
"""Each public name and the module it comes from."""

__all__ = [
    "ComField",
    "Composer",
    "Config",
    "ConfigError",
    "DivergenceError",
    "Field",
    "FocalField",
    "FootAnchorField",
    "GazeField",
    "Integrator",
    "LimitError",
    "ModelError",
    "MovingTarget",
    "OrientationField",
    "PmpError",
    "Robot",
    "RobotState",
    "RomField",
    "RunResult",
    "SceneData",
    "Segment",
    "SequenceTarget",
    "Support",
    "TaskError",
    "TorqueProfile",
    "Trajectory",
    "__version__",
    "compliance_vector",
    "joint_ranges",
    "load_config",
    "reach_metrics",
    "run",
    "simulate",
    "sweep",
    "torque_profile",
]


def __getattr__(name: str):
    """Import a public name (or a submodule) on first use."""
    module = _PUBLIC.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module, __name__), name)
    else:
        try:
            value = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_PUBLIC})


class _Package(types.ModuleType):
    """The package module: a public name keeps its object when a submodule of that name loads.

    Importing ``pmp_pin.simulate`` makes Python set the package attribute ``simulate`` to the
    submodule; the public name ``pmp_pin.simulate`` is the function, as with an eager import.
    """

    def __setattr__(self, name: str, value) -> None:
        if isinstance(value, types.ModuleType) and name in _PUBLIC and hasattr(value, name):
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


if TYPE_CHECKING:  # the same names, for type checkers and editors
    from .compliance import compliance_vector
    from .composer import Composer
    from .config import Config, load_config
    from .dynamics import TorqueProfile, torque_profile
    from .errors import ConfigError, DivergenceError, LimitError, ModelError, PmpError, TaskError
    from .fields import ComField, Field, FocalField, FootAnchorField, GazeField, RomField
    from .fields.orientation import OrientationField
    from .integrator import Integrator
    from .limits import joint_ranges
    from .metrics import reach_metrics
    from .moving_target import MovingTarget, Segment, SequenceTarget
    from .robot import Robot
    from .runner import RunResult, run
    from .simulate import Trajectory, simulate
    from .state import RobotState
    from .support import Support
    from .sweeps import sweep
    from .viewer import SceneData
