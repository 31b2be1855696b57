"""The range-of-motion field (the paper's second eq. 12): exponential walls at each joint limit.

``tau_i = -K_rom (exp((q_i - q_max,i) / D_i) - exp((q_min,i - q_i) / D_i))`` with
``D_i = (q_max,i - q_min,i) / k``. At a limit the torque is ``-/+ K_rom`` (``(1 - e^-k) K_rom``),
mid-range it is ``2 K_rom e^(-k/2)`` ~ 0. The potential is
``U = K_rom sum_i D_i (exp((q_i - q_max,i) / D_i) + exp((q_min,i - q_i) / D_i))``. Joints without
finite limits (continuous joints, the floating base) get no wall.
"""

from __future__ import annotations

import numpy as np

from .. import program
from ..errors import ModelError
from ..limits import WALL_SHARPNESS, joint_ranges
from ..robot import Robot
from ..state import RobotState
from .base import TermField

DEFAULT_GAIN = 300.0
"""``K_rom`` [N m] (paper)."""
DEFAULT_SHARPNESS = WALL_SHARPNESS
"""``k`` (paper): ``D_i`` is 1/k of the joint's range."""


class RomField(TermField):
    """Repel every limited actuated joint from its limits.

    Args:
        robot: The robot.
        gain: ``K_rom`` [N m] (N for prismatic joints).
        sharpness: ``k`` (> 0): the wall length is ``D_i = range_i / k``.
        joints: Restrict to these joints (default: all limited actuated joints).
        name: Field name.
    """

    symmetric_stiffness = True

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
        self._iq = np.ascontiguousarray(self.ranges.idx_q, dtype=np.int64)
        self._iv = np.ascontiguousarray(self.ranges.idx_v, dtype=np.int64)
        self._mid = 0.5 * (self.ranges.lower + self.ranges.upper)
        self._inv_delta = 1.0 / self.delta
        self._scale = np.exp(-0.5 * self.sharpness)
        self._gain_scale = self.gain * self._scale
        self._stiffness_scale = self.gain * self._scale * self._inv_delta

    def _exponentials(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        # One exponential per joint: with a = (q - mid) / D and h = k / 2,
        # exp((q - q_max) / D) = e^-h e^a and exp((q_min - q) / D) = e^-h / e^a.
        e = np.exp((state.q[self._iq] - self._mid) * self._inv_delta)
        return self._scale * e, self._scale / e

    def terms(self) -> list:
        """The walls of every limited joint."""
        return [
            program.Walls(
                self._iq,
                self._iv,
                self._mid,
                self._inv_delta,
                self._gain_scale,
                self._stiffness_scale,
            )
        ]

    def potential(self, state: RobotState, t: float) -> float:
        """``K_rom sum D_i (e_upper + e_lower)`` [J]."""
        upper, lower = self._exponentials(state)
        return float(self.gain * np.sum(self.delta * (upper + lower)))

    def margin(self, state: RobotState) -> float | None:
        """Smallest distance of a joint to its nearer limit [rad or m]."""
        if not len(self.ranges.names):
            return None
        return float(self.ranges.margins(state.q).min())
