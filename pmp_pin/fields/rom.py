"""The range-of-motion field (the paper's second eq. 12): exponential walls at each joint limit.

``tau_i = -K_rom (exp((q_i - q_max,i) / D_i) - exp((q_min,i - q_i) / D_i))`` with
``D_i = (q_max,i - q_min,i) / k``. At a limit the torque is ``-/+ K_rom`` (``(1 - e^-k) K_rom``),
mid-range it is ``2 K_rom e^(-k/2)`` ~ 0. The potential is
``U = K_rom sum_i D_i (exp((q_i - q_max,i) / D_i) + exp((q_min,i - q_i) / D_i))``. Joints without
finite limits (continuous joints, the floating base) get no wall.

With a ``lookahead`` ``T > 0`` [s] the walls act on each joint extrapolated at the flow's velocity,
``q_i + T q_dot_i`` (``state.velocity``): a joint running into its limit is braked over about ``T``
instead of over its wall length ``D_i`` (which takes ``D_i / q_dot_i`` and decelerates by up to
``q_dot_i^2 / (4 D_i)``). At rest the walls are the paper's; ``T = 0`` (default) is the paper's.
The torque is then ``-dU/dq`` of the potential at the extrapolated joints.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import terms
from ..checks import names, number
from ..errors import TaskError
from ..limits import MAX_BEYOND_WALLS, joint_ranges
from ..model import joint_value_text
from ..robot import Robot
from ..state import RobotState
from .base import Field
from .compiled import TermField
from .registry import RomSpec, default

if TYPE_CHECKING:
    from ..scenario import BuildContext

DEFAULT_GAIN: float = default(RomSpec, "gain")
"""``K_rom`` [N m] (paper)."""
DEFAULT_SHARPNESS: float = default(RomSpec, "sharpness")
"""``k`` (paper): ``D_i`` is 1/k of the joint's range."""


class RomField(TermField):
    """Repel every limited actuated joint from its limits.

    Args:
        robot: The robot.
        gain: ``K_rom`` [N m] (N for prismatic joints).
        sharpness: ``k`` (> 0): the wall length is ``D_i = range_i / k``.
        joints: Restrict to these joints (default: all limited actuated joints).
        lookahead: ``T`` [s] (>= 0): the walls act on ``q + T q_dot`` (0: on ``q``, the paper).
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
        lookahead: float = 0.0,
        name: str = "rom",
    ):
        self.lookahead = number("rom lookahead", lookahead, "s", minimum=0.0)
        self.name = name
        self.gain = number("rom gain", gain, "N m", positive=True)
        self.sharpness = number("rom sharpness", sharpness, positive=True)
        self.ranges = joint_ranges(robot, None if joints is None else names("joints", joints))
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
        q = state.q[self._iq]
        if self.lookahead:
            q = q + self.lookahead * state.velocity[self._iv]
        e = np.exp((q - self._mid) * self._inv_delta)
        return self._scale * e, self._scale / e

    def terms(self) -> list:
        """The walls of every limited joint."""
        return [
            terms.Walls(
                self._iq,
                self._iv,
                self._mid,
                self._inv_delta,
                self._gain_scale,
                self._stiffness_scale,
                self.lookahead,
            )
        ]

    def potential(self, state: RobotState, t: float) -> float:
        """``K_rom sum D_i (e_upper + e_lower)`` [J] (at the extrapolated joints with a lookahead)."""
        upper, lower = self._exponentials(state)
        return float(self.gain * np.sum(self.delta * (upper + lower)))

    def margin(self, state: RobotState) -> float | None:
        """Smallest distance of a joint to its nearer limit [rad or m]."""
        if not len(self.ranges.names):
            return None
        return float(self.ranges.margins(state.q).min())

    # ------------------------------------------------------------------ plan hooks (Field)
    def check_start(self, state: RobotState) -> None:
        """Refuse a start posture with a joint deep beyond a limit.

        Deeper than :data:`~pmp_pin.limits.MAX_BEYOND_WALLS` wall lengths ``D_i`` (where the
        wall's torque is ``exp(depth) K_rom``).
        """
        r = self.ranges
        q = state.q
        depth = -r.margins(q) / self.delta
        if np.any(depth > MAX_BEYOND_WALLS):
            i = int(np.argmax(depth))
            joint = state.model.joints[state.robot.joint_id(r.names[i])]
            raise TaskError(
                f"start posture puts joint {r.names[i]!r} at "
                f"{joint_value_text(joint, q[r.idx_q[i]])}, beyond its range "
                f"[{joint_value_text(joint, r.lower[i])}, {joint_value_text(joint, r.upper[i])}]"
                "; change robot.posture or lock it",
                key="robot.posture",
            )

    def opposition(
        self, state: RobotState, t: float, pull: np.ndarray, tau: np.ndarray
    ) -> dict[str, float]:
        """Each joint's wall on its own: ``rom:<joint>`` takes ``-pull_i tau_i`` [W]."""
        return {
            f"rom:{name}": -float(pull[iv] * tau[iv])
            for name, iv in zip(self.ranges.names, self.ranges.idx_v, strict=True)
        }


def from_spec(spec: RomSpec, ctx: BuildContext) -> list[Field]:
    """``fields.rom``: the range-of-motion walls (none when ``enabled: false``)."""
    if not spec.enabled:
        return []
    lookahead = ctx.lookahead(spec.lookahead, "fields.rom.lookahead")
    with ctx.at("robot.locked_joints"):
        return [RomField(ctx.robot, gain=spec.gain, sharpness=spec.sharpness, lookahead=lookahead)]
