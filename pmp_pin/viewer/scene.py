"""Build a whole scene as recorded meshcat commands: robot, overlays, camera and animation.

:func:`build_scene` is robot-agnostic: it reads the robot's model and visual geometry, the motion's
arrays and the model's gravity (for the ground), nothing else. The commands end with one
``set_animation`` holding a clip per moving node (position and quaternion keys for robot nodes,
positions for markers), looping forever by default. Tracks go as three.js' ``times`` / ``values``
typed arrays (float32, which is what three.js keeps anyway) rather than meshcat's per-key dicts:
smaller pages and ~20 times faster to pack.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .camera import frame_points
from .data import SceneData
from .frames import DEFAULT_FPS, Frames, animation_frames
from .ghost import GHOST_ROOT, GhostData, add_ghost
from .ground import Ground
from .overlays import add_overlays
from .recorder import RecordingWindow, import_meshcat
from .robot_nodes import ROOT_NODE, RobotNodes

ROBOT_SWATCH = 0x7F7F7F
"""Legend swatch of the robot itself (its meshes keep their own colours)."""


@dataclass
class Scene:
    """A recorded scene, ready for a page.

    Attributes:
        commands: Packed meshcat commands, in replay order.
        entries: ``(type, path)`` of each command.
        info: JSON-ready description for the page and its tests (node paths, camera, legend).
    """

    commands: list[bytes]
    entries: list[tuple[str, str]]
    info: dict

    @property
    def nbytes(self) -> int:
        """Size of the packed commands [bytes]."""
        return sum(len(c) for c in self.commands)


FLOAT32_EXT = 0x17
"""msgpack extension type of a ``Float32Array`` (msgpack-lite's, as in meshcat's geometry)."""


class ArrayTrack:
    """An animation track as flat arrays: key times [frames] (F,) and values (F, width)."""

    def __init__(self, name: str, jstype: str, keys: np.ndarray, values: np.ndarray):
        self.name = name
        self.jstype = jstype
        self.keys = np.asarray(keys, dtype="<f4")
        self.values = np.asarray(values, dtype="<f4")

    def lower(self) -> dict:
        """The track as three.js' ``KeyframeTrack`` JSON, with typed arrays."""
        import umsgpack

        return {
            "name": f".{self.name}",
            "type": self.jstype,
            "times": umsgpack.Ext(FLOAT32_EXT, self.keys.tobytes()),
            "values": umsgpack.Ext(FLOAT32_EXT, self.values.ravel().tobytes()),
        }


def end_effector_positions(robot: Robot, q: np.ndarray) -> np.ndarray:
    """World position of the end-effector frame at each configuration [m], shape (N, 3)."""
    data = robot.model.createData()
    out = np.empty((len(q), 3))
    for i, qi in enumerate(q):
        pin.forwardKinematics(robot.model, data, qi)
        out[i] = pin.updateFramePlacement(robot.model, data, robot.ee_frame_id).translation
    return out


def build_scene(
    robot: Robot,
    data: SceneData,
    *,
    fps: float = DEFAULT_FPS,
    loop: bool = True,
    ghost: GhostData | None = None,
    ghosts: tuple[GhostData, ...] = (),
) -> Scene:
    """Record the scene of ``data`` played by ``robot``.

    Args:
        robot: The robot that planned the motion (its model and visual geometry).
        data: The motion.
        fps: Animation frames per second of motion (at most :data:`~.frames.MAX_FPS`).
        loop: Repeat the animation forever (else play once).
        ghost: The motion executed in a physics engine, shown beside the plan
            (:mod:`~.ghost`), or None.
        ghosts: More motions shown beside it (the plan before adaptation, :func:`~.ghost.plan_ghost`).

    Returns:
        The recorded scene.

    Raises:
        ViewerError: for arrays that do not fit the robot, or a robot with no loadable geometry.
    """
    data.check_model(robot.nq)
    shown_ghosts = ([ghost] if ghost is not None else []) + list(ghosts)
    for g in shown_ghosts:
        data = g.extend(data)
    window = RecordingWindow()
    vis = window.visualizer()
    frames = animation_frames(data.t, fps)
    q_frames = frames.configurations(robot.model, data.q)

    nodes = RobotNodes.load(robot, vis, window)
    oMg = nodes.placements(q_frames)
    nodes.place(vis, oMg)
    corners = nodes.corners(oMg)
    up = Ground.of_model(robot.model, 0.0).up
    first = np.vstack([c[0] for c in corners.values()])  # the robot at the first frame
    ground = Ground(up, float(np.min(first @ up)))
    grid = np.eye(4)
    grid[:3, 3] = ground.height * up
    vis["/Grid"].set_transform(grid)
    vis["/Axes"].set_property("visible", False)

    size = max(float(np.max(np.ptp(first, axis=0))), 0.3)
    p_world_ee = end_effector_positions(robot, data.q)
    layer = add_overlays(vis, data, frames, p_world_ee, ground, size)

    clips = nodes.clips(oMg)
    if data.plan:  # which plan the robot plays (the ghosts are the others)
        layer.legend.insert(0, (f"robot: {data.plan}", ROBOT_SWATCH))
    ghost_info = []
    for g in shown_ghosts:
        shown = add_ghost(vis, window, robot, g, frames, size)
        clips.update(shown.clips)
        layer.nodes["ghost_path" if g.root == GHOST_ROOT else f"{g.root}_path"] = shown.path_node
        layer.legend.append((g.label, g.color))
        layer.points.append(shown.points)
        ghost_info.append(
            {"label": g.label, "root": f"/meshcat/{g.root}", "nodes": sorted(shown.clips)}
        )
    if len(frames) > 1:
        _animate(vis, frames, clips, layer.tracks, loop)
    every = np.vstack([c.reshape(-1, 3) for c in corners.values()])
    camera = frame_points(np.vstack([every, *layer.points]), data.task_axes, up)
    info: dict[str, Any] = {
        "title": f"{data.name}: {data.plan}" if data.plan else data.name,
        "plan": data.plan,
        "robot": robot.name,
        "duration_s": frames.duration,
        "fps": frames.fps,
        "frames": len(frames),
        "loop": loop,
        "robot_root": f"/meshcat/{ROOT_NODE}",
        "robot_nodes": {
            path: nodes.geometry.geometryObjects[i].name for i, path in nodes.paths.items()
        },
        "overlays": layer.nodes,
        "legend": [{"label": label, "color": f"#{color:06x}"} for label, color in layer.legend],
        "camera": camera.as_dict(),
        "ground_height_m": ground.height,
        "notes": nodes.notes,
    }
    info["ghosts"] = ghost_info
    executed = next((g for g in ghost_info if g["root"] == f"/meshcat/{GHOST_ROOT}"), None)
    if executed is not None:
        info["ghost_root"] = executed["root"]
        info["ghost_nodes"] = executed["nodes"]
    return Scene(window.commands, window.entries, info)


def _animate(vis, frames: Frames, robot_tracks: dict, marker_tracks: dict, loop: bool) -> None:
    animation = import_meshcat().animation
    keys = frames.keys
    anim = animation.Animation(default_framerate=frames.fps)
    for path, (positions, quaternions) in robot_tracks.items():
        clip = animation.AnimationClip(fps=frames.fps)
        clip.tracks["position"] = ArrayTrack("position", "vector3", keys, positions)
        clip.tracks["quaternion"] = ArrayTrack("quaternion", "quaternion", keys, quaternions)
        anim.clips[vis[path].path] = clip
    for path, positions in marker_tracks.items():
        clip = animation.AnimationClip(fps=frames.fps)
        clip.tracks["position"] = ArrayTrack("position", "vector3", keys, positions)
        anim.clips[vis[path].path] = clip
    vis.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
