"""Foot anchors: stiff attractors holding frames (a humanoid's soles) where they started.

For a floating-base robot nothing fixes the body to the ground, so each foot frame is held at its
start placement ``(p0, R0)`` by a 6D spring, the same attractor idea as the focal field:

    F = K_p (p0 - p),   M = -K_r R0 log3(R0^T R),   tau = J^T [F; M],

with the frame's world-aligned Jacobian ``J``. The potential is
``U = K_p |p - p0|^2 / 2 + K_r |log3(R0^T R)|^2 / 2`` and ``tau = -dU/dq`` exactly (the axis of
``R0^T R`` is unchanged by that rotation, so the gradient of ``|log3|^2 / 2`` is the log itself).
The reaction forces of these springs are the contact forces the feet feel during planning.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .. import terms
from ..checks import names, number
from ..errors import ModelError
from ..robot import Robot
from ..state import RobotState
from .base import Field, Samples
from .compiled import TermField
from .registry import FeetSpec, default

if TYPE_CHECKING:
    from ..scenario import BuildContext

DEFAULT_STIFFNESS: float = default(FeetSpec, "stiffness")
"""``K_p`` [N/m]: a held foot drifts by ~F / K_p (measured at 1e5: 0.06 mm on Talos, 0.1-0.2 mm
on iCub; drift scales as 1 / K_p); the linearly-implicit integrator is stable at any stiffness."""
DEFAULT_ROTATIONAL_STIFFNESS: float = default(FeetSpec, "rotational_stiffness")
"""``K_r`` [N m/rad]."""


class FootAnchorField(TermField):
    """Hold frames at their start placements with 6D springs.

    Args:
        robot: The robot.
        frames: Names of the frames to hold (e.g. both soles).
        stiffness: Translational stiffness ``K_p`` [N/m].
        rotational_stiffness: Rotational stiffness ``K_r`` [N m/rad].
        name: Field name.
    """

    symmetric_stiffness = True

    def __init__(
        self,
        robot: Robot,
        frames: list[str],
        *,
        stiffness: float = DEFAULT_STIFFNESS,
        rotational_stiffness: float = DEFAULT_ROTATIONAL_STIFFNESS,
        name: str = "feet",
    ):
        frames = names("foot anchor frames", frames)
        if not frames:
            raise ModelError("foot anchors need at least one frame")
        self.name = name
        self.frames = frames
        self.frame_ids = [robot.frame_id(f) for f in frames]
        self.stiffness = number("foot stiffness", stiffness, "N/m", positive=True)
        self.rotational_stiffness = number(
            "foot rotational stiffness", rotational_stiffness, "N m/rad", positive=True
        )
        self.anchors: list[pin.SE3] = []

    def start(self, state: RobotState, t0: float) -> None:
        """Anchor each frame at its current placement (only the first time)."""
        if not self.anchors:
            self.anchors = [state.frame_placement(f).copy() for f in self.frame_ids]
            self._p0 = np.array([a.translation for a in self.anchors])
            self._rot0 = np.array([a.rotation for a in self.anchors])
            self.generation += 1

    def _errors(self, state: RobotState, i: int) -> tuple[np.ndarray, np.ndarray]:
        oMf = state.data.oMf[self.frame_ids[i]]
        anchor = self.anchors[i]
        dp = oMf.translation - anchor.translation
        dr = pin.log3(anchor.rotation.T @ oMf.rotation)
        return dp, anchor.rotation @ dr

    def terms(self) -> list:
        """One 6D anchor per held frame (anchored at the first start)."""
        if not self.anchors:
            raise self.not_started()
        return [
            terms.Anchor(fid, p0, rot0, self.stiffness, self.rotational_stiffness)
            for fid, p0, rot0 in zip(self.frame_ids, self._p0, self._rot0, strict=True)
        ]

    def potential(self, state: RobotState, t: float) -> float:
        """Spring energy [J]."""
        total = 0.0
        for i in range(len(self.frame_ids)):
            dp, dr = self._errors(state, i)
            total += 0.5 * (self.stiffness * dp @ dp + self.rotational_stiffness * dr @ dr)
        return float(total)

    def drift(self, state: RobotState) -> float:
        """Largest distance of a held frame from its anchor [m]."""
        held = [state.view_translation(f) for f in self.frame_ids]
        return float(self.drifts(np.array(held)[None])[0])

    def drifts(self, positions: np.ndarray) -> np.ndarray:
        """Largest distance of a held frame from its anchor [m] for many samples.

        Args:
            positions: World positions of the held frames, shape (N, n_frames, 3).

        Returns:
            Shape (N,).
        """
        anchors = np.array([a.translation for a in self.anchors]).reshape(1, -1, 3)
        return np.linalg.norm(np.asarray(positions) - anchors, axis=2).max(axis=1)

    # ------------------------------------------------------------------ plan hooks (Field)
    def recorded_frames(self) -> tuple[int, ...]:
        """The held frames (their drift is measured at every sample)."""
        return tuple(self.frame_ids)

    def sample_series(self, samples: Samples) -> dict[str, np.ndarray]:
        """``foot_drift``: :meth:`drifts` at the samples [m], shape (N,)."""
        return {"foot_drift": self.drifts(samples.positions)}

    def contact_frames(self) -> list[str]:
        """The held frames: they carry the contact wrenches."""
        return self.frames

    def limit_label(self, state: RobotState, t: float, pull: np.ndarray) -> str:
        """``feet`` (the run contract's label of the foot anchors)."""
        return "feet"


def from_spec(spec: FeetSpec, ctx: BuildContext) -> list[Field]:
    """``fields.feet``: the foot anchors of a floating base held by ``support.feet``."""
    if not (ctx.feet and ctx.robot.floating_base):
        return []
    with ctx.at("fields.feet"):
        return [
            FootAnchorField(
                ctx.robot,
                ctx.feet,
                stiffness=spec.stiffness,
                rotational_stiffness=spec.rotational_stiffness,
            )
        ]
