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
from .hulls import HullError, convex_hull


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
            hull = convex_hull(pts)
        except HullError as exc:
            raise ModelError("support points are degenerate (no area)") from exc
        verts = pts[hull.vertices]  # counter-clockwise for 2D hulls
        normals, offsets = [], []
        for a, b in zip(verts, np.roll(verts, -1, axis=0), strict=True):
            edge = b - a
            n = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
            normals.append(n)
            offsets.append(n @ a)
        return cls(tuple(int(a) for a in given), np.array(normals), np.array(offsets), verts)

    def inset(self, margin: float) -> Support:
        """The region of the points at least ``margin`` [m] inside every edge.

        Each half-plane ``n_i . p <= b_i`` becomes ``n_i . p <= b_i - margin``; a polygon's corners
        are those of the intersection (clipped edge by edge), so short edges (a sole's rounded
        corners) that the inset swallows disappear.

        Raises:
            ModelError: when nothing is left (``margin`` at least half the smallest width).
        """
        margin = number("support margin", margin, "m", minimum=0.0)
        if margin == 0.0:
            return self
        if self.dim == 1:
            lo, hi = float(self.vertices[0, 0]), float(self.vertices[1, 0])
            if not lo + margin < hi - margin:
                raise ModelError(
                    f"a margin of {margin:g} m on both sides of [{lo:g}, {hi:g}] leaves no support"
                )
            return Support.interval(self.axes[0], lo + margin, hi - margin)
        poly = self.vertices
        for n, b in zip(self.normals, self.offsets - margin, strict=True):
            poly = _clip(poly, n, b)
            if len(poly) < 3:
                break
        if len(poly) < 3 or self._area(poly) < 1e-12:
            raise ModelError(
                f"a margin of {margin:g} m leaves no support inside {self.describe()} "
                f"(smallest width {self.width:.3f} m)"
            )
        return Support.polygon(poly, axes=self.axes)  # type: ignore[arg-type]

    @staticmethod
    def _area(poly: np.ndarray) -> float:
        x, y = poly[:, 0], poly[:, 1]
        return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))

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


def _clip(poly: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """The part of a convex polygon (V, 2), in order, where ``normal . p <= offset``."""
    keep = poly @ normal - offset  # <= 0 inside
    out = []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        da, db = keep[i], keep[(i + 1) % len(poly)]
        if da <= 0:
            out.append(a)
        if (da < 0 < db) or (db < 0 < da):  # the edge crosses the line
            out.append(a + (da / (da - db)) * (b - a))
    return np.array(out).reshape(-1, 2)
