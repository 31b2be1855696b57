"""Joint ranges of motion of a robot's actuated joints, read the robot-agnostic way.

Only one-dof joints with one configuration coordinate and finite limits have a range (revolute,
prismatic, revolute-unaligned); continuous joints (``nq = 2``) and the floating base have none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .fields.registry import RomSpec, default
from .robot import Robot

WALL_SHARPNESS: float = default(RomSpec, "sharpness")
"""``k`` of the range-of-motion walls (paper): a wall's length is 1/k of the joint's range."""
MAX_BEYOND_WALLS = 10.0
"""A start posture deeper than this many wall lengths into a wall is refused (exp(10) K)."""


@dataclass(frozen=True)
class JointRanges:
    """Ranges of the limited actuated joints.

    Attributes:
        names: Joint names, shape (n,).
        idx_q: Configuration indices, shape (n,).
        idx_v: Velocity indices, shape (n,).
        lower: Lower limits [rad or m], shape (n,).
        upper: Upper limits [rad or m], shape (n,).
    """

    names: tuple[str, ...]
    idx_q: np.ndarray
    idx_v: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def width(self) -> np.ndarray:
        """``upper - lower``, shape (n,)."""
        return self.upper - self.lower

    def margins(self, q: np.ndarray) -> np.ndarray:
        """Distance of each joint of ``q`` (shape (..., nq)) to its nearer limit; < 0 = beyond."""
        qi = q[..., self.idx_q]
        return np.minimum(qi - self.lower, self.upper - qi)

    def min_margin(self, q: np.ndarray) -> tuple[float, str | None]:
        """Smallest margin over joints (and samples) and the joint it belongs to."""
        if not len(self.names):
            return float("inf"), None
        m = self.margins(np.atleast_2d(q))
        per_joint = m.min(axis=0)
        i = int(np.argmin(per_joint))
        return float(per_joint[i]), self.names[i]


def joint_ranges(robot: Robot, joints: list[str] | None = None) -> JointRanges:
    """Ranges of the actuated joints that have finite limits.

    Args:
        robot: The robot.
        joints: Restrict to these joint names (default: every limited actuated joint).

    Returns:
        The ranges.

    Raises:
        ModelError: for an unknown joint, or a joint with an empty range (lower >= upper), which
            must be locked instead.
    """
    model = robot.model
    wanted = None if joints is None else {robot.model.names[robot.joint_id(j)] for j in joints}
    names, iq, iv, lo, hi = [], [], [], [], []
    for jid in robot.actuated_joint_ids:
        joint = model.joints[jid]
        name = model.names[jid]
        if wanted is not None and name not in wanted:
            continue
        if joint.nq != 1 or joint.nv != 1:
            continue
        lower = model.lowerPositionLimit[joint.idx_q]
        upper = model.upperPositionLimit[joint.idx_q]
        if not (np.isfinite(lower) and np.isfinite(upper)):
            continue
        if upper <= lower:
            raise ModelError(
                f"joint {name!r} has an empty range [{lower:.4g}, {upper:.4g}]: "
                "add it to robot.locked_joints"
            )
        names.append(name)
        iq.append(joint.idx_q)
        iv.append(joint.idx_v)
        lo.append(lower)
        hi.append(upper)
    return JointRanges(
        tuple(names), np.array(iq, int), np.array(iv, int), np.array(lo, float), np.array(hi, float)
    )
