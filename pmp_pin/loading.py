"""A config's ``robot:`` section loaded: the model, its locked joints and start posture.

Kept apart from :mod:`pmp_pin.scenario` (which builds the fields and imports the compiled kernels)
so that commands reading only the robot (``pmp-pin inspect CONFIG``) stay fast.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

from .errors import ConfigError, MeshPathError, PmpError
from .robot import Robot

if TYPE_CHECKING:
    from .config import Config


def robot_source_key(config: Config) -> str:
    """The key of the robot's model: ``robot.urdf`` or ``robot.example_robot_data``."""
    return "robot.urdf" if config.spec.robot.urdf is not None else "robot.example_robot_data"


def load_robot(config: Config) -> Robot:
    """Load the config's robot (without load), errors naming ``robot.*`` keys."""
    spec = config.spec.robot
    allowed = []
    for i, entry in enumerate(spec.allow_mesh_paths):
        path = config.resolve(entry)
        if not path.exists():
            raise ConfigError(
                f"allowed mesh path not found: {path}",
                key=f"robot.allow_mesh_paths[{i}]",
                file=config.file_label,
            )
        allowed.append(path)
    common: dict[str, Any] = dict(
        posture=dict(spec.posture),
        locked_joints=list(spec.locked_joints),
        task_axes=list(spec.task_axes),
        allow_mesh_paths=allowed,
    )
    try:
        if spec.urdf is not None:
            robot = Robot.from_urdf(
                config.resolve(spec.urdf),
                spec.end_effector,
                floating_base=bool(spec.floating_base),
                package_dirs=[config.resolve(d) for d in spec.package_dirs],
                srdf=config.resolve(spec.srdf) if spec.srdf else None,
                reference_posture=spec.reference_posture,
                **common,
            )
        else:
            assert spec.example_robot_data is not None  # the schema asks for one of the two
            robot = Robot.from_example_robot_data(
                spec.example_robot_data,
                spec.end_effector,
                floating_base=spec.floating_base,
                reference_posture=spec.reference_posture,
                **common,
            )
    except MeshPathError as exc:  # the message holds user filenames: no key guessing from it
        raise exc.at(key=robot_source_key(config), file=config.file_label) from None
    except PmpError as exc:
        raise exc.at(key=_robot_key(exc.message, spec), file=config.file_label) from None
    return robot


def _named(message: str) -> str | None:
    """The first quoted name of an engine message (``unknown locked joint 'nek'`` -> ``nek``)."""
    found = re.search(r"'([^']*)'", message)
    return found.group(1) if found else None


def _robot_key(message: str, spec) -> str:
    """The ``robot.*`` key an engine error while loading the robot comes from."""
    from_urdf = spec.urdf is not None
    if "no actuated joints" in message and spec.locked_joints:
        return "robot.locked_joints"
    if "unknown frame" in message:
        return "robot.end_effector"
    if "posture joint" in message or "posture of joint" in message:
        name = _named(message)
        return f"robot.posture.{name}" if name in spec.posture else "robot.posture"
    if "locked joint" in message or "lock the floating base" in message:
        name = _named(message)
        if name in spec.locked_joints:
            return f"robot.locked_joints[{spec.locked_joints.index(name)}]"
        return "robot.locked_joints"
    if "task axis" in message:
        return "robot.task_axes"
    if "example-robot-data model" in message:
        return "robot.example_robot_data"
    if "SRDF" in message or "reference posture" in message:
        return "robot.srdf" if from_urdf else "robot.reference_posture"
    return "robot.urdf" if from_urdf else "robot.example_robot_data"
