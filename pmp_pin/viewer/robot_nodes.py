"""The robot in the scene: its visual geometry loaded once, then placed frame by frame.

Pinocchio's ``MeshcatVisualizer`` loads each geometry at ``/meshcat/pinocchio/visuals/<name>``.
Its own ``display`` puts ``oMg * diag(meshScale)`` in a node's transform, and meshcat turns a matrix
into a position and a quaternion: a mirrored mesh (a ``-1`` in ``meshScale``, Talos' right limbs)
is not a rotation and comes out mangled. Here the transform (and each animation key) is the
*unscaled* pose ``oMg`` and the scale is a separate ``scale`` property of the node, which the
animation never touches; the node's world matrix is then exactly ``oMg * diag(meshScale)``.

meshcat embeds a mesh file verbatim (and a COLLADA file's textures): only files that
:mod:`pmp_pin.mesh_paths` resolved and checked for this robot are loaded; any other file is an error,
never silently dropped.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import PurePath

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .errors import ViewerError
from .recorder import RecordingWindow, import_meshcat
from .skeleton import skeleton_geometry

ROOT_NODE = "pinocchio"
"""Pinocchio's root node name, under ``/meshcat``."""


@dataclass
class RobotNodes:
    """The robot's visuals, loaded into a recording visualizer.

    Attributes:
        model: The kinematic model.
        geometry: The visual geometry (the URDF's, or a stick figure).
        paths: Node path of each loaded geometry, by geometry index (``/meshcat/...``).
        notes: What went wrong while loading (geometries Pinocchio could not convert).
    """

    model: pin.Model
    geometry: pin.GeometryModel
    paths: dict[int, str] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @classmethod
    def load(cls, robot: Robot, vis, window: RecordingWindow) -> RobotNodes:
        """Load ``robot``'s visuals into ``vis`` (a visualizer recording into ``window``).

        Raises:
            ViewerError: when no geometry at all could be loaded, or a geometry names a mesh file
                the mesh resolver did not check.
        """
        import_meshcat()
        from pinocchio.visualize import MeshcatVisualizer

        geometry = robot.geometry("visual")
        notes = []
        if geometry is None or geometry.ngeoms == 0:
            geometry = skeleton_geometry(robot.model, robot.ee_frame_id)
            notes.append(f"robot {robot.name!r} has no visual geometry: drawn as a stick figure")
        check_mesh_files(robot, geometry)
        viz = MeshcatVisualizer(robot.model, None, geometry)
        first = len(window.entries)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            viz.initViewer(viewer=vis)
            viz.loadViewerModel(rootNodeName=ROOT_NODE)
        notes += [  # the whole warning: Pinocchio puts the reason on the lines after the first
            " ".join(str(w.message).split()) for w in caught if w.category is not DeprecationWarning
        ]
        loaded = {path for kind, path in window.entries[first:] if kind == "set_object"}
        paths = {}
        for i, obj in enumerate(geometry.geometryObjects):
            path = vis[viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)].path.lower()
            if path in loaded:
                paths[i] = path
        if not paths:
            raise ViewerError(
                f"none of the {geometry.ngeoms} visual geometries of {robot.name!r} loaded"
            )
        return cls(robot.model, geometry, paths, notes)

    # ------------------------------------------------------------------ poses
    def placements(self, q_frames: np.ndarray) -> dict[int, np.ndarray]:
        """Unscaled world poses ``oMg`` of the loaded geometries, index -> (F, 4, 4)."""
        data = self.model.createData()
        geom_data = self.geometry.createData()
        out = {i: np.empty((len(q_frames), 4, 4)) for i in self.paths}
        for f, q in enumerate(q_frames):
            pin.forwardKinematics(self.model, data, q)
            pin.updateGeometryPlacements(self.model, data, self.geometry, geom_data)
            for i in self.paths:
                out[i][f] = geom_data.oMg[i].homogeneous
        return out

    def scale(self, i: int) -> list[float]:
        """``meshScale`` of geometry ``i``."""
        return [float(s) for s in self.geometry.geometryObjects[i].meshScale]

    def place(self, vis, oMg: dict[int, np.ndarray]) -> None:
        """Send each node's first pose as its transform, then its scale as a property."""
        for i, path in self.paths.items():
            node = vis[path]
            node.set_transform(oMg[i][0])
            node.set_property("scale", self.scale(i))

    def clips(self, oMg: dict[int, np.ndarray]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Animation tracks: node path -> (positions (F, 3), quaternions ``[x, y, z, w]`` (F, 4))."""
        return {
            path: (oMg[i][:, :3, 3], continuous_quaternions(oMg[i][:, :3, :3]))
            for i, path in self.paths.items()
        }

    def local_corners(self, i: int) -> np.ndarray:
        """Corners of geometry ``i``'s bounding box in its (scaled) frame [m], shape (8, 3).

        A geometry without a bounding box counts as its origin.
        """
        obj = self.geometry.geometryObjects[i]
        try:
            obj.geometry.computeLocalAABB()
            box = obj.geometry.aabb_local
            lo, hi = np.asarray(box.min_, dtype=float), np.asarray(box.max_, dtype=float)
        except (AttributeError, RuntimeError):
            return np.zeros((1, 3))
        signs = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)])
        return (lo + signs * (hi - lo)) * np.asarray(obj.meshScale, dtype=float)

    def corners(self, oMg: dict[int, np.ndarray]) -> dict[int, np.ndarray]:
        """World corners of each geometry's bounding box at each frame [m], index -> (F, 8, 3)."""
        out = {}
        for i, poses in oMg.items():
            local = self.local_corners(i)
            out[i] = np.einsum("fij,kj->fki", poses[:, :3, :3], local) + poses[:, None, :3, 3]
        return out


def check_mesh_files(robot: Robot, geometry: pin.GeometryModel) -> None:
    """Refuse a geometry whose mesh file the robot's mesh resolver did not approve.

    Pinocchio's primitives have a ``meshPath`` without a suffix (``BOX``) or an empty one; every
    other ``meshPath`` is a file meshcat would read and embed.

    Raises:
        ViewerError: naming the geometry and the file.
    """
    table = robot.mesh_table()
    for obj in geometry.geometryObjects:
        path = obj.meshPath
        if not path or not PurePath(path).suffix:
            continue
        if table is None or not table.approves(path):
            raise ViewerError(
                f"geometry {obj.name!r} of {robot.name!r} names the mesh file {path}, which "
                "pmp_pin's mesh resolver did not check: not embedding it"
            )


def continuous_quaternions(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions ``[x, y, z, w]`` of rotations (F, 3, 3), signs kept continuous."""
    out = np.empty((len(rotations), 4))
    for f, rot in enumerate(rotations):
        out[f] = pin.Quaternion(rot).normalized().coeffs()
        if f and out[f] @ out[f - 1] < 0:
            out[f] = -out[f]
    return out
