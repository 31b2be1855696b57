"""Sole outlines and the support polygon of a robot standing on its feet.

A foot's sole outline is read from its collision geometry: every geometry attached to the foot frame's
joint is turned into points (mesh vertices, box corners, samples on spheres, cylinders and capsules),
expressed in the foot frame; the points within :data:`SOLE_SLAB` of the lowest one *in the world* (at
the start posture: a foot frame's z axis need not be vertical, iCub's is not) are the sole, kept as 3D
points of the foot frame. A config can give the outline instead (``support.foot_polygon``: points of
the foot frame's xy plane). The support polygon is the convex hull of every foot's outline placed at
the foot's pose, projected on the ground (world xy).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .errors import ModelError
from .hulls import HullError, convex_hull
from .robot import Robot
from .support import Support

if TYPE_CHECKING:  # the state brings the compiled kernels: imported where a state is built
    from .state import RobotState

SOLE_SLAB = 0.005
"""[m] points this close to the lowest point of a foot's geometry belong to the sole."""


def _sphere_points(n: int = 12) -> np.ndarray:
    golden = np.pi * (3.0 - np.sqrt(5.0))
    k = np.arange(n * n)
    z = 1 - 2 * (k + 0.5) / (n * n)
    r = np.sqrt(1 - z**2)
    return np.stack([r * np.cos(golden * k), r * np.sin(golden * k), z], axis=1)


def geometry_points(geometry) -> np.ndarray:
    """Points on a coal/hpp-fcl collision geometry, in its own frame, shape (M, 3)."""
    kind = type(geometry).__name__
    if hasattr(geometry, "vertices") and callable(geometry.vertices):
        return np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
    if kind == "Box":
        half = np.asarray(geometry.halfSide, dtype=float)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return signs * half
    if kind == "Sphere":
        return geometry.radius * _sphere_points()
    if kind in ("Cylinder", "Capsule", "Cone"):
        radius, half = geometry.radius, geometry.halfLength
        ang = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        ring = np.stack([radius * np.cos(ang), radius * np.sin(ang)], axis=1)
        pts = [np.column_stack([ring, np.full(len(ang), z)]) for z in (-half, half)]
        if kind == "Capsule":
            pts += [radius * _sphere_points() + [0, 0, z] for z in (-half, half)]
        return np.vstack(pts)
    raise ModelError(f"cannot read a sole outline from a {kind} geometry")


def sole_outline(
    robot: Robot, frame: str, state: RobotState | None = None, slab: float = SOLE_SLAB
) -> np.ndarray:
    """Sole points of a foot in the foot frame [m], shape (K, 3).

    Args:
        robot: The robot.
        frame: The foot frame.
        state: The posture that defines "down" (default: the robot's start posture).
        slab: Points within this height [m] of the lowest one form the sole.

    Raises:
        ModelError: when the foot has no collision geometry or its sole has no area.
    """
    fid = robot.frame_id(frame)
    fr = robot.model.frames[fid]
    geom = robot.geometry("collision")
    if geom is None:
        raise ModelError(
            f"foot {frame!r}: the model has no collision geometry; give support.foot_polygon"
        )
    frame_inv = fr.placement.inverse()
    clouds = []
    for obj in geom.geometryObjects:
        if obj.parentJoint != fr.parentJoint:
            continue
        pts = geometry_points(obj.geometry)
        to_frame = frame_inv * obj.placement
        clouds.append(pts @ to_frame.rotation.T + to_frame.translation)
    if not clouds:
        raise ModelError(
            f"foot {frame!r}: no collision geometry on its link; give support.foot_polygon"
        )
    pts = np.vstack(clouds)
    if state is None:
        from .state import RobotState

        state = RobotState(robot)
    rotation = state.frame_rotation(fid)
    height = pts @ rotation[2]  # world z of each point, up to the frame's own height
    sole = pts[height <= height.min() + slab]
    ground = sole @ rotation[:2].T
    try:
        hull = convex_hull(ground)
    except HullError as exc:
        raise ModelError(
            f"foot {frame!r}: its sole has no area; give support.foot_polygon"
        ) from exc
    return sole[hull.vertices]


def support_polygon(state: RobotState, feet: list[str], outlines: dict[str, np.ndarray]) -> Support:
    """Convex hull of the feet's outlines at their current poses, on the ground (world xy)."""
    points = []
    for foot in feet:
        oMf = state.frame_placement(state.robot.frame_id(foot))
        local = np.asarray(outlines[foot], dtype=float)
        if local.shape[1] == 2:  # a polygon of the foot frame's xy plane
            local = np.column_stack([local, np.zeros(len(local))])
        points.append((local @ oMf.rotation.T + oMf.translation)[:, :2])
    return Support.polygon(np.vstack(points), axes=(0, 1))
