"""The config's obstacles in the scene: each a grey, half-transparent solid at its pose.

Nodes ``/meshcat/pmp/obstacles/<name>``: the surface of :meth:`pmp_pin.obstacles.Obstacle.triangles`
(a box's 12 triangles, a sphere or capsule tessellated, a mesh's convex hull: what the obstacle
field sees), placed by the obstacle's world transform. Unlike the other overlays they are depth
tested: the robot passes in front of and behind them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .recorder import import_meshcat
from .shapes import material

COLOR = 0x8C8C8C
"""Obstacle colour (grey)."""
OPACITY = 0.55


def add_obstacles(root, obstacles: Sequence, layer) -> None:
    """Draw ``obstacles`` under ``root`` (the overlay root) and add them to ``layer``.

    Args:
        root: The overlay root node (``vis["pmp"]``).
        obstacles: :class:`~pmp_pin.obstacles.Obstacle` objects.
        layer: The :class:`~pmp_pin.viewer.overlays.OverlayLayer` (nodes, legend, points).
    """
    if not obstacles:
        return
    g = import_meshcat().geometry
    for obstacle in obstacles:
        verts, faces = obstacle.triangles()
        node = root["obstacles"][obstacle.name]
        node.set_object(g.TriangularMeshGeometry(verts, faces), material(COLOR, OPACITY))
        node.set_transform(obstacle.placement.homogeneous)
        layer.nodes[f"obstacle:{obstacle.name}"] = node.path.lower()
        layer.points.append(np.asarray(obstacle.world_points()))
    layer.legend.append(("obstacles", COLOR))
