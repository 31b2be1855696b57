"""The ground plane of a scene: the vertical from the model's gravity, the height from the robot.

The CoM's ground projection and the support are drawn on this plane; it sits at the lowest point
of the robot's visual geometry at the first frame (its soles, for a robot standing on them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import ViewerError


@dataclass(frozen=True)
class Ground:
    """A horizontal plane.

    Attributes:
        up: Unit vector against gravity, shape (3,).
        height: Height of the plane along ``up`` [m].
    """

    up: np.ndarray
    height: float

    @classmethod
    def of_model(cls, model: pin.Model, height: float) -> Ground:
        """The plane at ``height`` [m] normal to ``model.gravity``.

        Raises:
            ViewerError: for a model without gravity (no up direction).
        """
        g = np.asarray(model.gravity.linear, dtype=float)
        norm = np.linalg.norm(g)
        if not norm > 0:
            raise ViewerError("the model has no gravity: cannot tell the ground plane")
        return cls(up=-g / norm, height=float(height))

    @property
    def up_axis(self) -> int:
        """The world axis closest to vertical."""
        return int(np.argmax(np.abs(self.up)))

    def project(self, p_world: np.ndarray, lift: float = 0.0) -> np.ndarray:
        """Points (..., 3) [m] moved along ``up`` onto the plane (raised by ``lift`` [m])."""
        p = np.asarray(p_world, dtype=float)
        return p - ((p @ self.up) - self.height - lift)[..., None] * self.up

    def support_outline(
        self,
        vertices: np.ndarray,
        axes: tuple[int, ...],
        p_world_ref: np.ndarray,
        lift: float = 0.0,
    ) -> np.ndarray:
        """Support boundary points (V, dim) in ground coordinates ``axes`` as world points (V, 3).

        The world coordinates not in ``axes`` are those of ``p_world_ref`` (for a 1D interval, the
        CoM's side coordinate), then every point is projected onto the plane.
        """
        verts = np.atleast_2d(np.asarray(vertices, dtype=float))
        out = np.repeat(np.asarray(p_world_ref, dtype=float)[None, :], len(verts), axis=0)
        out[:, list(axes)] = verts
        return self.project(out, lift)
