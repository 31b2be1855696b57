"""Where the camera looks from: framing every point of the scene.

A planar task (fewer than three task axes) is seen from the side, along the world axis normal to
the task plane (slightly raised and turned, so solid links look solid); a 3D task from the front
right, raised (world ``x`` forward, REP 103). meshcat's camera position property is in three.js'
Y-up coordinates ``[x, z, -y]``; the page converts (see :mod:`pmp_pin.viewer.page`), this module
works in the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FOV_DEG = 75.0
"""meshcat's default vertical field of view [deg]."""
MARGIN = 1.1
"""Framing margin around the scene's bounding sphere."""


@dataclass(frozen=True)
class CameraView:
    """A camera pose in the world frame.

    Attributes:
        target: Point looked at (the orbit centre) [m], shape (3,).
        position: Camera position [m], shape (3,).
    """

    target: np.ndarray
    position: np.ndarray

    def as_dict(self) -> dict:
        """JSON-ready ``{"target": [...], "position": [...]}`` (world frame, metres)."""
        return {"target": self.target.tolist(), "position": self.position.tolist()}


def view_direction(task_axes: tuple[int, ...], up: np.ndarray) -> np.ndarray:
    """Unit vector from the target towards the camera."""
    up_axis = int(np.argmax(np.abs(up)))
    horizontal = [a for a in range(3) if a != up_axis]
    normal = [a for a in horizontal if a not in task_axes]
    e = np.eye(3)
    if len(task_axes) < 3 and normal:
        side = next(a for a in horizontal if a != normal[0])
        d = e[normal[0]] + 0.35 * up - 0.25 * e[side]
    else:
        d = e[horizontal[0]] - 0.8 * e[horizontal[1]] + 0.5 * up
    return d / np.linalg.norm(d)


def frame_points(points: np.ndarray, task_axes: tuple[int, ...], up: np.ndarray) -> CameraView:
    """A camera that sees every point of ``points`` (M, 3) [m]."""
    pts = np.asarray(points, dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    target = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.1)
    distance = MARGIN * radius / np.tan(np.radians(FOV_DEG) / 2.0)
    return CameraView(target, target + distance * view_direction(task_axes, up))
