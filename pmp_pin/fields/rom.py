"""The range-of-motion field (the paper's second eq. 12): exponential walls at each joint limit.

``tau_i = -K_rom (exp((q_i - q_max,i) / D_i) - exp((q_min,i - q_i) / D_i))`` with
``D_i = (q_max,i - q_min,i) / k``. At a limit the torque is ``-/+ K_rom`` (``(1 - e^-k) K_rom``),
mid-range it is ``2 K_rom e^(-k/2)`` ~ 0. The potential is
``U = K_rom sum_i D_i (exp((q_i - q_max,i) / D_i) + exp((q_min,i - q_i) / D_i))``. Joints without
finite limits (continuous joints, the floating base) get no wall.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from ..limits import joint_ranges
from ..robot import Robot
from ..state import RobotState
from .base import Field

DEFAULT_GAIN = 300.0
"""``K_rom`` [N m] (paper)."""
DEFAULT_SHARPNESS = 50.0
"""``k`` (paper): ``D_i`` is 1/k of the joint's range."""


class RomField(Field):
    """Repel every limited actuated joint from its limits.

    Args:
        robot: The robot.
        gain: ``K_rom`` [N m] (N for prismatic joints).
        sharpness: ``k`` (> 0): the wall length is ``D_i = range_i / k``.
        joints: Restrict to these joints (default: all limited actuated joints).
        name: Field name.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        gain: float = DEFAULT_GAIN,
        sharpness: float = DEFAULT_SHARPNESS,
        joints: list[str] | None = None,
        name: str = "rom",
    ):
        if not gain > 0:
            raise ModelError(f"rom gain must be > 0, got {gain}")
        if not sharpness > 0:
            raise ModelError(f"rom sharpness must be > 0, got {sharpness}")
        self.name = name
        self.gain = float(gain)
        self.sharpness = float(sharpness)
        self.ranges = joint_ranges(robot, joints)
        self.nv = robot.nv
        self.delta = self.ranges.width / self.sharpness

    def _exponentials(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        q = state.q[self.ranges.idx_q]
        upper = np.exp((q - self.ranges.upper) / self.delta)
        lower = np.exp((self.ranges.lower - q) / self.delta)
        return upper, lower

    def torque(self, state: RobotState, t: float) -> np.ndarray:
        """Wall torques on the limited joints, zero elsewhere, shape (nv,)."""
        upper, lower = self._exponentials(state)
        tau = np.zeros(self.nv)
        tau[self.ranges.idx_v] = -self.gain * (upper - lower)
        return tau

    def potential(self, state: RobotState, t: float) -> float:
        """``K_rom sum D_i (e_upper + e_lower)`` [J]."""
        upper, lower = self._exponentials(state)
        return float(self.gain * np.sum(self.delta * (upper + lower)))

    def linearize(self, state: RobotState, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Torque and the exact diagonal stiffness ``K_rom (e_upper + e_lower) / D_i``."""
        upper, lower = self._exponentials(state)
        tau = np.zeros(self.nv)
        tau[self.ranges.idx_v] = -self.gain * (upper - lower)
        stiffness = np.zeros((self.nv, self.nv))
        iv = self.ranges.idx_v
        stiffness[iv, iv] = self.gain * (upper + lower) / self.delta
        return tau, stiffness

    def margin(self, state: RobotState) -> float | None:
        """Smallest distance of a joint to its nearer limit [rad or m]."""
        if not len(self.ranges.names):
            return None
        return float(self.ranges.margins(state.q).min())
