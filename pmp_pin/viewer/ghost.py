"""A second motion as a ghost beside the plan: MuJoCo's robot, or the plan before adaptation.

When a run was executed in a physics engine (``pmp-pin run --execute``), its scene also shows what
the engine did: a second, semi-transparent robot under ``/meshcat/executed`` (a stick figure of the
kinematic tree plus each foot's sole as a plate, so that a foot tipping over is visible), animated
with the executed configurations and the pose of the robot's root (a fixed base's foot moves in the
engine), and the executed hand path. The plan's robot keeps its own nodes and animation; the page's
legend names the ghost and says whether the robot fell. The animation runs to the end of the
longer of the two motions; the one that ends first holds its last pose.

After a compliance adaptation the robot plays the adapted plan and the plan with the config's
(uniform) compliance is a ghost too (:func:`plan_ghost`, under ``/meshcat/uniform_plan``, cyan). Each ghost is one node of meshcat's scene tree: its checkbox in the
controls (Scene) shows or hides it.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .data import SceneData
from .errors import ViewerError
from .frames import Frames
from .robot_nodes import RobotNodes
from .shapes import material, thin_out, tube
from .skeleton import skeleton_geometry

GHOST_ROOT = "executed"
"""Root node of the ghost robot, under ``/meshcat``."""
GHOST_COLOR = 0x9467BD
"""Colour of the ghost and its hand path (purple)."""
GHOST_OPACITY = 0.45
PLATE_THICKNESS = 0.004
"""[m] thickness of a sole plate."""
PLAN_GHOST_ROOT = "uniform_plan"
"""Root node of the ghost of the plan before adaptation, under ``/meshcat``."""
PLAN_GHOST_COLOR = 0x17BECF
"""Its colour (cyan: the scene's hand path is already blue)."""


@dataclass(frozen=True)
class GhostData:
    """An executed motion to show beside the plan.

    Attributes:
        t: Times from the plan's start [s], shape (S,).
        q: Pinocchio configurations, shape (S, nq).
        root_pose: World pose of Pinocchio's root frame ``[x, y, z, qx, qy, qz, qw]``, (S, 7).
        feet: Foot frames.
        sole_min: Lower corner of each sole's box in its foot frame [m], shape (F, 3).
        sole_max: Upper corner of each sole's box in its foot frame [m], shape (F, 3).
        label: Legend entry.
        root: Its node under ``/meshcat`` (its hand path is ``<root>_path``).
        color: Its colour (``0xRRGGBB``).
    """

    t: np.ndarray
    q: np.ndarray
    root_pose: np.ndarray
    feet: tuple[str, ...] = ()
    sole_min: np.ndarray | None = None
    sole_max: np.ndarray | None = None
    label: str = "MuJoCo execution"
    root: str = GHOST_ROOT
    color: int = GHOST_COLOR

    @classmethod
    def from_arrays(
        cls, arrays: Mapping[str, np.ndarray], *, label: str = "MuJoCo execution"
    ) -> GhostData:
        """The ghost of ``executed.npz`` (:func:`pmp_pin.execution.report.executed_arrays`).

        Raises:
            ViewerError: when an array is missing.
        """
        missing = [k for k in ("t", "q", "root_pose") if k not in arrays]
        if missing:
            raise ViewerError(f"executed.npz: missing arrays {', '.join(missing)}")
        feet = tuple(str(f) for f in arrays.get("foot_names", ()))
        has_soles = "sole_min" in arrays and "sole_max" in arrays
        return cls(
            t=np.asarray(arrays["t"], dtype=float),
            q=np.asarray(arrays["q"], dtype=float),
            root_pose=np.asarray(arrays["root_pose"], dtype=float),
            feet=feet,
            sole_min=np.asarray(arrays["sole_min"], dtype=float) if has_soles else None,
            sole_max=np.asarray(arrays["sole_max"], dtype=float) if has_soles else None,
            label=label,
        )

    @property
    def duration(self) -> float:
        """Length of the executed motion [s]."""
        return float(self.t[-1] - self.t[0])

    def extend(self, data: SceneData) -> SceneData:
        """``data`` held at its last sample until the ghost ends (when the ghost is longer)."""
        end = float(data.t[0]) + self.duration
        if end <= float(data.t[-1]) + 1e-9:
            return data
        from dataclasses import replace

        def more(x):
            return np.concatenate([x, x[-1:]], axis=0)

        return replace(
            data,
            t=np.append(data.t, end),
            q=more(data.q),
            p_ee=more(data.p_ee),
            p_target=more(data.p_target),
            com=more(data.com),
        )


def plan_label(robot: Robot, compliance) -> str:
    """``uniform Cvec plan`` or ``plan with the config's Cvec`` (its actuated compliance)."""
    c = np.asarray(compliance, dtype=float)[robot.actuated_v_idx]
    return "uniform Cvec plan" if len(c) and np.allclose(c, c[0]) else "plan with the config's Cvec"


def plan_ghost(robot: Robot, t: np.ndarray, q: np.ndarray, compliance) -> GhostData:
    """The ghost of a planned motion (the plan before adaptation).

    Its configurations hold the base, so its root stays at the world origin.
    """
    identity = np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], (len(t), 1))
    return GhostData(
        t=np.asarray(t, dtype=float),
        q=np.asarray(q, dtype=float),
        root_pose=identity,
        label=f"{plan_label(robot, compliance)} (ghost)",
        root=PLAN_GHOST_ROOT,
        color=PLAN_GHOST_COLOR,
    )


def frames_at(times: np.ndarray, t: np.ndarray, fps: float) -> Frames:
    """Frames at animation ``times`` [s] (from 0) over samples ``t`` (from ``t[0]``), clamped."""
    t = np.asarray(t, dtype=float)
    at = t[0] + np.asarray(times, dtype=float)
    index = np.clip(np.searchsorted(t, at, side="right") - 1, 0, len(t) - 1)
    nxt = np.minimum(index + 1, len(t) - 1)
    span = np.where(nxt > index, t[nxt] - t[index], 1.0)
    alpha = np.where(nxt > index, np.clip((at - t[index]) / span, 0.0, 1.0), 0.0)
    return Frames(times=np.asarray(times, dtype=float), index=index, alpha=alpha, fps=fps)


def ghost_geometry(robot: Robot, ghost: GhostData) -> pin.GeometryModel:
    """A stick figure of the robot plus a plate under each foot (its sole's box)."""
    import coal

    geom = skeleton_geometry(robot.model, robot.ee_frame_id)
    if ghost.sole_min is None:
        return geom
    for foot, lo, hi in zip(ghost.feet, ghost.sole_min, ghost.sole_max, strict=True):
        if not robot.model.existFrame(foot):
            continue
        frame = robot.model.frames[robot.frame_id(foot)]
        size = np.maximum(np.asarray(hi) - np.asarray(lo), PLATE_THICKNESS)
        center = pin.SE3(np.eye(3), (np.asarray(lo) + np.asarray(hi)) / 2)
        plate = pin.GeometryObject(
            f"{foot}_sole", frame.parentJoint, frame.placement * center, coal.Box(*size)
        )
        geom.addGeometryObject(plate)
    return geom


@dataclass
class GhostLayer:
    """The ghost's nodes in a scene.

    Attributes:
        nodes: The ghost robot's nodes.
        clips: Its animation tracks: node path -> (positions (F, 3), quaternions (F, 4)).
        path_node: Node of the executed hand path.
        points: Drawn points [m] (for framing the camera).
    """

    nodes: RobotNodes
    clips: dict[str, tuple[np.ndarray, np.ndarray]]
    path_node: str
    points: np.ndarray


def add_ghost(vis, window, robot: Robot, ghost: GhostData, frames: Frames, size: float):
    """Load and pose the ghost robot and draw its hand path.

    Args:
        vis: A meshcat visualizer at ``/meshcat`` recording into ``window``.
        window: The recording window.
        robot: The robot.
        ghost: The executed motion.
        frames: The scene's animation frames (from the plan's start).
        size: Size of the robot [m] (the path's radius scales with it).

    Returns:
        The ghost's layer.
    """
    from pinocchio.visualize import MeshcatVisualizer

    if ghost.q.shape[1] != robot.nq:
        raise ViewerError(
            f"executed q has {ghost.q.shape[1]} columns but the robot has nq = {robot.nq}"
        )
    geometry = ghost_geometry(robot, ghost)
    viz = MeshcatVisualizer(robot.model, None, geometry)
    first = len(window.entries)
    rgba = [((ghost.color >> s) & 0xFF) / 255 for s in (16, 8, 0)] + [GHOST_OPACITY]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        viz.initViewer(viewer=vis)
        viz.loadViewerModel(rootNodeName=ghost.root, visual_color=rgba)
    loaded = {path for kind, path in window.entries[first:] if kind == "set_object"}
    paths = {}
    for i, obj in enumerate(geometry.geometryObjects):
        path = vis[viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)].path.lower()
        if path in loaded:
            paths[i] = path
    nodes = RobotNodes(robot.model, geometry, paths)
    ghost_frames = frames_at(frames.times, ghost.t, frames.fps)
    q_frames = ghost_frames.configurations(robot.model, ghost.q)
    roots = np.array([pin.XYZQUATToSE3(x).homogeneous for x in ghost.root_pose])
    root_frames = roots[ghost_frames.index]  # the root moves slowly: no blend between samples
    oMg = {
        i: np.einsum("fij,fjk->fik", root_frames, m) for i, m in nodes.placements(q_frames).items()
    }
    nodes.place(vis, oMg)

    data = robot.model.createData()
    hand = np.empty((len(ghost.t), 3))
    for k, (q, root) in enumerate(zip(ghost.q, roots, strict=True)):
        pin.forwardKinematics(robot.model, data, q)
        p = pin.updateFramePlacement(robot.model, data, robot.ee_frame_id).translation
        hand[k] = root[:3, :3] @ p + root[:3, 3]
    node = vis[f"{ghost.root}_path"]
    node.set_object(
        tube(thin_out(hand, 400), 0.004 * size), material(ghost.color, 0.9, on_top=True)
    )
    return GhostLayer(nodes, nodes.clips(oMg), node.path.lower(), hand)
