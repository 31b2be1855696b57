"""Meshes of the overlays: tubes along paths, filled convex polygons, marker spheres.

WebGL draws lines one pixel wide whatever their ``linewidth``, so paths are thin tubes: rings of
``sides`` vertices around the polyline, carried along it by parallel transport (no twist).
"""

from __future__ import annotations

import numpy as np

from .recorder import import_meshcat

TUBE_SIDES = 8
"""Vertices per ring of a tube."""


def distinct_points(points: np.ndarray, tolerance: float = 1e-6) -> np.ndarray:
    """``points`` (M, 3) without the ones closer than ``tolerance`` [m] to the previous kept one."""
    points = np.asarray(points, dtype=float)
    if len(points) == 0:
        return points.reshape(0, 3)
    keep = [0]
    for i in range(1, len(points)):
        if np.linalg.norm(points[i] - points[keep[-1]]) > tolerance:
            keep.append(i)
    return points[keep]


def thin_out(points: np.ndarray, max_points: int) -> np.ndarray:
    """Every n-th point so that at most ``max_points`` remain (first and last kept)."""
    if len(points) <= max_points:
        return points
    idx = np.unique(np.linspace(0, len(points) - 1, max_points).round().astype(int))
    return points[idx]


def tube(points: np.ndarray, radius: float, sides: int = TUBE_SIDES):
    """A tube of ``radius`` [m] along the polyline ``points`` (M, 3) [m].

    Returns:
        A ``meshcat.geometry.TriangularMeshGeometry``, or None when the points span no length.
    """
    g = import_meshcat().geometry
    pts = distinct_points(points)
    if len(pts) < 2:
        return None
    tangents = np.gradient(pts, axis=0)
    steps = np.diff(pts, axis=0)
    for i, length in enumerate(np.linalg.norm(tangents, axis=1)):
        if length < 1e-9:  # the path turns back on itself here: use the incoming step
            tangents[i] = steps[max(i - 1, 0)]
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    seed = np.eye(3)[np.argmin(np.abs(tangents[0]))]
    normal = np.cross(tangents[0], seed)
    normal /= np.linalg.norm(normal)
    angles = 2.0 * np.pi * np.arange(sides) / sides
    rings = []
    for i, tangent in enumerate(tangents):
        if i:
            normal = normal - (normal @ tangent) * tangent  # parallel transport
            normal /= np.linalg.norm(normal)
        binormal = np.cross(tangent, normal)
        ring = pts[i] + radius * (
            np.cos(angles)[:, None] * normal + np.sin(angles)[:, None] * binormal
        )
        rings.append(ring)
    vertices = np.vstack(rings)
    faces = []
    for i in range(len(pts) - 1):
        a, b = i * sides, (i + 1) * sides
        for s in range(sides):
            s1 = (s + 1) % sides
            faces.append((a + s, b + s, b + s1))
            faces.append((a + s, b + s1, a + s1))
    return g.TriangularMeshGeometry(vertices, np.array(faces))


def polygon(vertices: np.ndarray):
    """A flat filled convex polygon through ``vertices`` (V, 3) [m], in order (a fan).

    Returns:
        A ``meshcat.geometry.TriangularMeshGeometry``, or None for fewer than 3 vertices.
    """
    g = import_meshcat().geometry
    verts = np.asarray(vertices, dtype=float)
    if len(verts) < 3:
        return None
    centre = verts.mean(axis=0)
    n = len(verts)
    faces = [(n, i, (i + 1) % n) for i in range(n)]
    return g.TriangularMeshGeometry(np.vstack([verts, centre]), np.array(faces))


def sphere(radius: float):
    """A marker sphere of ``radius`` [m]."""
    return import_meshcat().geometry.Sphere(radius)


def material(color: int, opacity: float = 1.0, *, on_top: bool = False):
    """A lit, double-sided material.

    Args:
        color: 0xRRGGBB.
        opacity: In [0, 1].
        on_top: Drawn over everything (no depth test): for ground overlays the feet would hide.
    """
    g = import_meshcat().geometry
    if on_top:
        return g.MeshLambertMaterial(
            color=color, opacity=opacity, transparent=True, depthTest=False, depthWrite=False
        )
    return g.MeshLambertMaterial(color=color, opacity=opacity, transparent=opacity < 1.0)
