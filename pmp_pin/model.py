"""A Pinocchio model's names, joints and coordinates, the way pmp_pin reads them.

Frames and joints by name (errors suggest close names), the floating base detected by joint type,
joint kinds (a prismatic joint's coordinate is in metres, a revolute one's in degrees in configs),
postures given per joint name, world task axes by letter, and the check that a model has mass. No
:class:`~pmp_pin.robot.Robot` here: the robot and its loaders (:mod:`pmp_pin.robot_loaders`) both
build on these.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .errors import ModelError, suggestion

AXES = {"x": 0, "y": 1, "z": 2}
"""World axis letters and their indices."""

FREE_FLYER = "JointModelFreeFlyer"


def parse_axes(axes: str | Sequence[str]) -> tuple[int, ...]:
    """Turn ``"yz"`` or ``["y", "z"]`` into world axis indices ``(1, 2)``.

    Raises:
        ModelError: on an unknown or repeated axis letter.
    """
    if not isinstance(axes, str | Sequence):
        raise ModelError(f"task axes must be letters of x, y, z (e.g. 'yz'), got {axes!r}")
    letters = list(axes)
    if not letters:
        raise ModelError("task axes must name at least one of x, y, z")
    bad = [a for a in letters if not isinstance(a, str) or a not in AXES]
    if bad:
        raise ModelError(f"unknown task axis {bad[0]!r}: use x, y or z")
    if len(set(letters)) != len(letters):
        raise ModelError(f"repeated task axis in {letters}")
    return tuple(AXES[a] for a in letters)


def task_axes(axes: str | Sequence[str] | Sequence[int]) -> tuple[int, ...]:
    """Task axes given as letters (``"yz"``, ``["y", "z"]``) or as world indices (``(1, 2)``).

    Raises:
        ModelError: for an unknown or repeated axis.
    """
    if (
        isinstance(axes, Sequence | np.ndarray)
        and not isinstance(axes, str)
        and len(axes)
        and all(isinstance(a, int | np.integer) and not isinstance(a, bool) for a in axes)
    ):
        idx = tuple(int(a) for a in axes)
        if any(a not in (0, 1, 2) for a in idx) or len(set(idx)) != len(idx):
            raise ModelError(f"task axes must be distinct world axes 0, 1, 2 (x, y, z), got {idx}")
        return idx
    return parse_axes(axes)  # type: ignore[arg-type]  # letters (parse_axes checks them)


def has_free_flyer(model: pin.Model) -> bool:
    """Whether the model's first joint is a free-flyer (the floating base)."""
    return model.njoints > 1 and model.joints[1].shortname() == FREE_FLYER


def frame_id(model: pin.Model, name: str) -> int:
    """Id of the frame ``name`` in ``model``.

    Raises:
        ModelError: naming the frame and suggesting close link frames.
    """
    if not isinstance(name, str) or not model.existFrame(name):
        hint = suggestion(str(name), link_frame_names(model))
        raise ModelError(f"unknown frame {name!r}{hint}; pmp-pin inspect lists the frames")
    return model.getFrameId(name)


LINK_FRAME_TYPES = (pin.FrameType.BODY, pin.FrameType.OP_FRAME)
"""Frames of links (and operational frames): what an end-effector, a foot or a CoM frame names."""


def link_frame_names(model: pin.Model) -> list[str]:
    """Names of the link frames (``BODY``, ``OP_FRAME``), or of every frame if there are none.

    Suggestions for a frame name offer these: a joint's frame (``JOINT``, ``FIXED_JOINT``) sits
    at the joint, not on the body a config means.
    """
    names = [f.name for f in model.frames if f.type in LINK_FRAME_TYPES]
    return names or [f.name for f in model.frames]


def joint_id(model: pin.Model, name: str, what: str = "joint") -> int:
    """Id of the joint ``name`` in ``model``.

    Raises:
        ModelError: naming the joint and suggesting close names.
    """
    if not isinstance(name, str) or not model.existJointName(name) or name == "universe":
        names = list(model.names)[1:]
        raise ModelError(f"unknown {what} {name!r}{suggestion(str(name), names)}")
    return model.getJointId(name)


def joint_of_coordinate(model: pin.Model, i: int) -> str:
    """Name of the joint whose configuration coordinates include index ``i`` (``?`` if none)."""
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.idx_q <= i < joint.idx_q + joint.nq:
            return model.names[j]
    return "?"


def check_mass(model: pin.Model, q: np.ndarray, what: str = "the model") -> None:
    """Refuse a model without mass or whose centre of mass is not finite at ``q``.

    Raises:
        ModelError: naming ``what`` (the URDF file, when there is one).
    """
    mass = float(pin.computeTotalMass(model))  # of the links that move (not the fixed root's)
    if not (math.isfinite(mass) and mass > 0):
        raise ModelError(
            f"{what}: the links that move weigh {mass:g} kg in all (massless links): PMP needs a "
            "centre of mass and inverse dynamics needs masses; give the links <inertial> masses"
        )
    com = pin.centerOfMass(model, model.createData(), q, False)
    if not np.all(np.isfinite(com)):
        raise ModelError(f"{what}: the centre of mass is not finite ({com}) at the start posture")


def apply_posture(model: pin.Model, q: np.ndarray, posture: Mapping[str, float]) -> np.ndarray:
    """Return ``q`` with joints set from ``posture``.

    Args:
        model: The model.
        q: Configuration to start from, shape (nq,).
        posture: Value per joint name: [deg] for revolute and continuous joints, [m] for
            prismatic ones.

    Returns:
        A new configuration.

    Raises:
        ModelError: for an unknown joint or a joint with more than one degree of freedom.
    """
    q = np.array(q, dtype=float)
    for name, value in posture.items():
        jid = joint_id(model, name, "posture joint")
        joint = model.joints[jid]
        kind = joint.shortname()
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise ModelError(f"posture of joint {name!r} must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ModelError(f"posture of joint {name!r} is not finite: {value}")
        if joint.nv != 1:
            raise ModelError(
                f"posture of joint {name!r}: {kind} has {joint.nv} dofs; set it in code"
            )
        if is_prismatic(joint):
            q[joint.idx_q] = value
        elif joint.nq == 2:  # continuous joint: (cos, sin)
            q[joint.idx_q : joint.idx_q + 2] = (
                math.cos(math.radians(value)),
                math.sin(math.radians(value)),
            )
        else:
            q[joint.idx_q] = math.radians(value)
    return q


def is_prismatic(joint) -> bool:
    """Whether a Pinocchio joint model translates (``PX``/``PY``/``PZ``, prismatic unaligned)."""
    short = joint.shortname()
    return "Prismatic" in short or short in ("JointModelPX", "JointModelPY", "JointModelPZ")


def joint_config_series(joint, qs: np.ndarray) -> tuple[str, np.ndarray] | None:
    """A 1-dof joint's coordinate along configurations, in the unit a config gives it.

    Args:
        joint: The Pinocchio joint model.
        qs: Configurations, shape (N, nq).

    Returns:
        ``("m", positions)`` for a prismatic joint, ``("deg", angles)`` for a revolute one (a
        continuous joint's ``(cos, sin)`` as its angle, unwrapped along the samples), or None for a
        joint with more than one dof.
    """
    if joint.nv != 1:
        return None
    if joint.nq == 1 and is_prismatic(joint):
        return "m", qs[:, joint.idx_q]
    if joint.nq == 1:
        return "deg", np.degrees(qs[:, joint.idx_q])
    angle = np.unwrap(np.arctan2(qs[:, joint.idx_q + 1], qs[:, joint.idx_q]))  # (cos, sin)
    return "deg", np.degrees(angle)


def joint_value_text(joint, value: float) -> str:
    """A 1-dof joint coordinate in the unit a config gives it: ``"-12.5 deg"`` or ``"0.1200 m"``.

    Args:
        joint: The Pinocchio joint model.
        value: The coordinate [rad or m].
    """
    if is_prismatic(joint):
        return f"{value:.4f} m"
    return f"{math.degrees(value):.1f} deg"
