"""What the plan means, drawn over the robot: target, paths, CoM projection, support.

Task coordinates (``p_ee``, ``p_target``, ``goal`` along ``task_axes``) become world points by
taking the world coordinates off the task axes from the end-effector itself (for the planar body:
its plane). Overlays live under ``/meshcat/pmp/<key>``:

- ``goal``: the final target point (sphere);
- ``target`` / ``target_path``: the moving target (animated sphere) and its path;
- ``ee_path``: the end-effector's path;
- ``com`` / ``com_path``: the CoM's ground projection (animated marker) and its path;
- ``support`` / ``support_outline``: the support polygon (filled, outlined), or for a segment a band
  across it (``support``) with a bar at each end (``support_lower`` / ``support_upper``);
- with several effectors, for each after the first (``i`` = 1, 2, ...): ``goal_<i>``,
  ``target_<i>`` / ``target_path_<i>`` and ``ee_path_<i>``, as for the first;
- with a sequence: ``via_<j>``, the target of each segment (small spheres).
- ``obstacles/<name>``: the config's obstacles (:mod:`~pmp_pin.viewer.obstacles`).

Overlays are drawn over the robot (no depth test): the feet stand on the ground overlays and the
end-effector's own geometry holds the target at the end of the reach.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .data import SceneData
from .frames import Frames
from .ground import Ground
from .obstacles import add_obstacles
from .shapes import material, polygon, sphere, thin_out, tube

ROOT = "pmp"
"""Overlay root node, under ``/meshcat``."""
MAX_PATH_POINTS = 400
"""Points kept per drawn path."""
LIFT = 0.002
"""[m] ground overlays sit this far above the ground plane (no z-fighting with the soles)."""

COLORS = {
    "goal": 0xD62728,
    "target": 0xFF7F0E,
    "ee": 0x1F77B4,
    "com": 0x2CA02C,
    "support": 0xE6B800,
}


@dataclass
class OverlayLayer:
    """The overlays sent to a visualizer.

    Attributes:
        nodes: Node path of each overlay, by key.
        tracks: Animated overlays: node path -> position per frame [m], shape (F, 3).
        legend: ``(label, color)`` entries for the page.
        points: Every drawn point [m], shape (M, 3) (for framing the camera).
    """

    nodes: dict[str, str] = field(default_factory=dict)
    tracks: dict[str, np.ndarray] = field(default_factory=dict)
    legend: list[tuple[str, int]] = field(default_factory=list)
    points: list[np.ndarray] = field(default_factory=list)


def lift_task_points(
    p_task: np.ndarray, task_axes: tuple[int, ...], p_world_fill: np.ndarray
) -> np.ndarray:
    """Task coordinates (..., k) [m] as world points (..., 3), other axes from ``p_world_fill``."""
    out = np.array(np.broadcast_to(p_world_fill, (*np.shape(p_task)[:-1], 3)), dtype=float)
    out[..., list(task_axes)] = p_task
    return out


def add_overlays(
    vis,
    data: SceneData,
    frames: Frames,
    p_world_ee: np.ndarray,
    ground: Ground,
    size: float,
) -> OverlayLayer:
    """Draw the overlays of ``data`` into ``vis``.

    Args:
        vis: A meshcat visualizer at ``/meshcat``.
        data: The motion.
        frames: The animation frames.
        p_world_ee: End-effector world position at each sample [m], shape (N, 3).
        ground: The ground plane.
        size: Size of the robot [m]; markers and tubes scale with it.

    Returns:
        The overlay nodes, their animation tracks and legend.
    """
    layer = OverlayLayer()
    root = vis[ROOT]
    axes = data.task_axes
    p_world_target = lift_task_points(data.p_target, axes, p_world_ee)
    p_world_goal = lift_task_points(data.goal, axes, p_world_ee[-1])
    p_world_com = ground.project(data.com, LIFT)
    r_path = 0.005 * size

    def static(key, geometry, color, opacity=1.0, on_top=False):
        if geometry is None:
            return
        node = root[key]
        node.set_object(geometry, material(color, opacity, on_top=on_top))
        layer.nodes[key] = node.path.lower()

    def animated(key, radius, color, p_world_frames, on_top=False):
        node = root[key]
        node.set_object(sphere(radius), material(color, 0.95 if on_top else 1.0, on_top=on_top))
        node.set_transform(_translation(p_world_frames[0]))
        layer.nodes[key] = node.path.lower()
        layer.tracks[node.path.lower()] = p_world_frames

    static("goal", sphere(0.018 * size), COLORS["goal"], 0.85, on_top=True)
    root["goal"].set_transform(_translation(p_world_goal))
    layer.legend.append(("target (goal)", COLORS["goal"]))

    # the hand tracks the target within millimetres: a wide halo keeps both paths visible
    target_path = tube(thin_out(p_world_target, MAX_PATH_POINTS), 1.8 * r_path)
    static("target_path", target_path, COLORS["target"], 0.5, on_top=True)
    animated("target", 0.011 * size, COLORS["target"], frames.points(p_world_target), on_top=True)
    layer.legend.append(("moving target and its path", COLORS["target"]))

    ee_path = tube(thin_out(p_world_ee, MAX_PATH_POINTS), r_path)
    static("ee_path", ee_path, COLORS["ee"], 0.9, on_top=True)
    layer.legend.append(("end-effector path", COLORS["ee"]))

    com_path = tube(thin_out(p_world_com, MAX_PATH_POINTS), r_path)
    static("com_path", com_path, COLORS["com"], 0.9, on_top=True)
    animated("com", 0.014 * size, COLORS["com"], frames.points(p_world_com), on_top=True)
    layer.legend.append(("CoM ground projection", COLORS["com"]))

    layer.points += [p_world_target, p_world_ee, p_world_com, p_world_goal[None, :]]
    _add_effectors(root, data, layer, static, animated, frames, p_world_ee, r_path, size)
    if data.support_vertices is not None:
        outline = ground.support_outline(
            data.support_vertices, data.support_axes, data.com[0], LIFT / 2
        )
        if len(data.support_axes) == 1:
            # a segment: a band across it on the ground, with a bar at each end
            across = _across(ground.up, data.support_axes[0]) * 0.06 * size
            lo, hi = outline
            band = np.array([lo - across, hi - across, hi + across, lo + across])
            static("support", polygon(band), COLORS["support"], 0.45, on_top=True)
            bars = [tube(np.array([p - across, p + across]), 0.6 * r_path) for p in (lo, hi)]
            static("support_lower", bars[0], COLORS["support"], 0.9, on_top=True)
            static("support_upper", bars[1], COLORS["support"], 0.9, on_top=True)
            layer.legend.append(("support segment", COLORS["support"]))
            layer.points.append(band)
        else:
            static("support", polygon(outline), COLORS["support"], 0.45, on_top=True)
            closed = np.vstack([outline, outline[:1]])
            outline_tube = tube(closed, 0.6 * r_path)
            static("support_outline", outline_tube, COLORS["support"], 0.9, on_top=True)
            layer.legend.append(("support polygon", COLORS["support"]))
            layer.points.append(outline)
    add_obstacles(root, data.obstacles, layer)
    return layer


def _add_effectors(root, data, layer, static, animated, frames, p_world_ee, r_path, size) -> None:
    """The other effectors' goals, targets and paths, and a sequence's segment targets."""
    axes = data.task_axes
    if data.effector_p is not None:
        for i in range(1, len(data.effector_goal)):
            p_world = lift_task_points(data.effector_p[i], axes, p_world_ee)
            p_target = lift_task_points(data.effector_p_target[i], axes, p_world_ee)
            goal = lift_task_points(data.effector_goal[i], axes, p_world_ee[-1])
            static(f"goal_{i}", sphere(0.018 * size), COLORS["goal"], 0.85, on_top=True)
            root[f"goal_{i}"].set_transform(_translation(goal))
            path = tube(thin_out(p_target, MAX_PATH_POINTS), 1.8 * r_path)
            static(f"target_path_{i}", path, COLORS["target"], 0.5, on_top=True)
            animated(f"target_{i}", 0.011 * size, COLORS["target"], frames.points(p_target), True)
            ee = tube(thin_out(p_world, MAX_PATH_POINTS), r_path)
            static(f"ee_path_{i}", ee, COLORS["ee"], 0.9, on_top=True)
            layer.points += [p_world, p_target, goal[None, :]]
        layer.legend.append(("other effectors: target, moving target, path", COLORS["ee"]))
    if data.segment_goals is not None:
        for j, g in enumerate(data.segment_goals):
            goal = lift_task_points(g, axes, p_world_ee[-1])
            static(f"via_{j}", sphere(0.010 * size), COLORS["goal"], 0.7, on_top=True)
            root[f"via_{j}"].set_transform(_translation(goal))
            layer.points.append(goal[None, :])
        layer.legend.append(("segment targets (sequence)", COLORS["goal"]))


def _across(up: np.ndarray, axis: int) -> np.ndarray:
    """Unit vector on the ground, normal to world ``axis``."""
    d = np.cross(up, np.eye(3)[axis])
    return d / np.linalg.norm(d)


def _translation(p: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = p
    return m
