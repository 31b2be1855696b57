"""Support regions on the ground: the planar body's interval and a humanoid's support polygon.

A support is a convex region of the ground plane written as half-planes ``n_i . p <= b_i`` with
outward unit normals ``n_i``, in *ground coordinates*: the world axes listed in ``axes`` (``(1,)``,
the y axis, for the planar body; ``(0, 1)`` for a 3D humanoid standing on the xy plane). The same
description serves the CoM field (one exponential wall per edge) and the CoM margin metric.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import number
from .errors import ModelError


@dataclass(frozen=True)
class Support:
    """A convex support region.

    Attributes:
        axes: World axes of the ground coordinates, e.g. ``(1,)`` or ``(0, 1)``.
        normals: Outward unit normals, shape (E, len(axes)).
        offsets: Offsets ``b_i``, shape (E,): inside when ``normals @ p <= offsets``.
        vertices: Boundary points in order (interval ends, polygon corners), shape (V, len(axes)).
    """

    axes: tuple[int, ...]
    normals: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray

    # ------------------------------------------------------------------ constructors
    @classmethod
    def interval(cls, axis: int, lower: float, upper: float) -> Support:
        """The interval ``[lower, upper]`` [m] along one world axis (the planar body's foot)."""
        if isinstance(axis, bool) or axis not in (0, 1, 2):
            raise ModelError(f"support axis must be a world axis 0, 1 or 2 (x, y, z), got {axis!r}")
        lower = number("support interval lower end", lower, "m")
        upper = number("support interval upper end", upper, "m")
        if not lower < upper:
            raise ModelError(f"support interval must satisfy lower < upper, got [{lower}, {upper}]")
        return cls(
            axes=(int(axis),),
            normals=np.array([[1.0], [-1.0]]),
            offsets=np.array([upper, -lower]),
            vertices=np.array([[lower], [upper]]),
        )

    @classmethod
    def polygon(cls, points: np.ndarray, axes: tuple[int, int] = (0, 1)) -> Support:
        """Convex hull of ground points [m], shape (N, 2), counter-clockwise.

        Raises:
            ModelError: when the points do not span an area.
        """
        from scipy.spatial import ConvexHull, QhullError

        given = tuple(axes) if isinstance(axes, tuple | list) else axes
        if (
            not isinstance(given, tuple)
            or len(given) != 2
            or any(isinstance(a, bool) or a not in (0, 1, 2) for a in given)
            or given[0] == given[1]
        ):
            raise ModelError(
                f"polygon axes must be two distinct world axes of 0, 1, 2, got {given!r}"
            )
        try:
            pts = np.array(points, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"support polygon points must be [x, y] numbers: {exc}") from None
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3 or not np.all(np.isfinite(pts)):
            raise ModelError(
                f"a support polygon needs >= 3 finite 2D points, got shape {pts.shape}"
            )
        try:
            hull = ConvexHull(pts)
        except QhullError as exc:
            raise ModelError("support points are degenerate (no area)") from exc
        verts = pts[hull.vertices]  # counter-clockwise for 2D hulls
        normals, offsets = [], []
        for a, b in zip(verts, np.roll(verts, -1, axis=0), strict=True):
            edge = b - a
            n = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
            normals.append(n)
            offsets.append(n @ a)
        return cls(tuple(int(a) for a in given), np.array(normals), np.array(offsets), verts)

    # ------------------------------------------------------------------ geometry
    @property
    def dim(self) -> int:
        """Number of ground coordinates (1 or 2)."""
        return len(self.axes)

    def ground(self, p_world: np.ndarray) -> np.ndarray:
        """Ground coordinates of world points, shape (..., dim)."""
        return np.asarray(p_world)[..., list(self.axes)]

    def edge_distances(self, p: np.ndarray) -> np.ndarray:
        """``b_i - n_i . p`` for ground points ``p`` (..., dim): > 0 inside each half-plane."""
        return self.offsets - np.asarray(p) @ self.normals.T

    def signed_distance(self, p: np.ndarray) -> np.ndarray:
        """Signed Euclidean distance of ground points to the boundary [m]; > 0 inside.

        Args:
            p: Ground points, shape (dim,) or (N, dim).
        """
        p = np.asarray(p, dtype=float)
        d = self.edge_distances(p).min(axis=-1)
        if self.dim == 1:
            return d
        outside = d < 0
        if np.any(outside):
            pts = np.atleast_2d(p)[np.atleast_1d(outside)]
            dist = self._distance_to_boundary(pts)
            d = np.array(d, dtype=float, copy=True)
            if d.ndim == 0:
                return -dist[0]
            d[outside] = -dist
        return d

    def _distance_to_boundary(self, x: np.ndarray) -> np.ndarray:
        """Euclidean distance of points (M, 2) to the polygon's edges, shape (M,)."""
        a = self.vertices
        ab = np.roll(a, -1, axis=0) - a  # (E, 2)
        rel = x[:, None, :] - a[None, :, :]  # (M, E, 2)
        s = np.clip(np.sum(rel * ab, axis=2) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        gap = rel - s[..., None] * ab
        return np.sqrt(np.sum(gap * gap, axis=2)).min(axis=1)

    @property
    def width(self) -> float:
        """Smallest width [m]: the interval's length, or the polygon's minimum caliper width."""
        if self.dim == 1:
            return float(self.offsets.sum())
        proj = self.vertices @ self.normals.T  # (V, E)
        return float(np.min(self.offsets - proj.min(axis=0)))

    @property
    def center(self) -> np.ndarray:
        """Centroid of the boundary points (ground coordinates)."""
        return self.vertices.mean(axis=0)

    def describe(self) -> str:
        """Readable description for messages."""
        names = "xyz"
        if self.dim == 1:
            lo, hi = self.vertices[:, 0]
            return f"{names[self.axes[0]]} in [{lo:.3f}, {hi:.3f}] m"
        corners = ", ".join(f"({x:.3f}, {y:.3f})" for x, y in self.vertices)
        return f"polygon [{corners}] m"
