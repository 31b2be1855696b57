"""Obstacles fixed in the world: a box, a sphere, a capsule or a mesh at a pose (``obstacles:``).

Each obstacle is a coal geometry at a world placement (``pose: {xyz [m], rpy [rad]}``, the URDF's
convention: ``R = Rz(yaw) Ry(pitch) Rx(roll)``). Sizes, in the obstacle's own frame:

- ``box``: ``size = [x, y, z]``, the full edge lengths [m];
- ``sphere``: ``size = [radius]`` [m];
- ``capsule``: ``size = [radius, length]`` [m], ``length`` the straight part along its z axis
  (end to end ``length + 2 radius``);
- ``mesh``: ``mesh = file`` (STL, OBJ, DAE or PLY; relative to the config file and confined like a
  URDF's meshes, see :mod:`pmp_pin.mesh_paths`), ``scale`` one factor or three. The distance
  fields use its convex hull, as they do the robot's meshes: a non-convex obstacle is several
  obstacles.

The same objects serve the obstacle field (:mod:`pmp_pin.fields.obstacles`), the figures
(:meth:`Obstacle.outline`) and the page (:meth:`Obstacle.triangles`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from .errors import ConfigError, MeshPathError, ModelError

SHAPES = ("box", "sphere", "capsule", "mesh")
"""Obstacle shapes."""
SIZES = {"box": 3, "sphere": 1, "capsule": 2, "mesh": 0}
"""How many ``size`` values each shape takes."""
SIZE_MEANING = {
    "box": "the full edge lengths [x, y, z] [m]",
    "sphere": "[radius] [m]",
    "capsule": "[radius, length] [m] (length of the straight part along z)",
}


@dataclass(frozen=True)
class Obstacle:
    """An obstacle fixed in the world.

    Attributes:
        name: Its name (``limiting: obstacle:<name>``).
        shape: One of :data:`SHAPES`.
        size: The shape's sizes [m] (see the module), empty for a mesh.
        xyz: Position of its frame in the world [m].
        rpy: Roll, pitch, yaw of its frame [rad].
        mesh: The mesh file (absolute, checked), for a mesh.
        scale: Scale of the mesh along its x, y, z.
    """

    name: str
    shape: str
    size: tuple[float, ...] = ()
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mesh: Path | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise ModelError(f"obstacle {self.name!r}: shape must be one of {', '.join(SHAPES)}")
        want = SIZES[self.shape]
        if not isinstance(self.size, tuple):  # a frozen value: sizes are not changed behind it
            raise ModelError(f"obstacle {self.name!r}: size must be a tuple, got {self.size!r}")
        size = tuple(float(s) for s in self.size)
        if self.shape != "mesh" and (
            len(size) != want or not all(np.isfinite(s) and s > 0 for s in size)
        ):
            raise ModelError(
                f"obstacle {self.name!r}: a {self.shape} needs {want} sizes > 0, "
                f"{SIZE_MEANING[self.shape]}, got {list(size)}"
            )
        if self.shape == "mesh" and self.mesh is None:
            raise ModelError(f"obstacle {self.name!r}: a mesh obstacle needs its mesh file")

    @property
    def placement(self) -> pin.SE3:
        """World placement of the obstacle's frame."""
        return pin.SE3(pin.rpy.rpyToMatrix(*self.rpy), np.array(self.xyz, dtype=float))

    def geometry(self) -> coal.CollisionGeometry:
        """The coal geometry in the obstacle's frame (a mesh: its convex hull).

        Raises:
            MeshPathError: when coal (assimp) cannot read the mesh.
        """
        if self.shape == "box":
            return coal.Box(np.array(self.size))
        if self.shape == "sphere":
            return coal.Sphere(self.size[0])
        if self.shape == "capsule":
            return coal.Capsule(self.size[0], self.size[1])
        return self._hull

    @cached_property
    def _hull(self) -> coal.ConvexBase:
        """The convex hull of the mesh, loaded once."""
        try:
            mesh = coal.MeshLoader().load(str(self.mesh), np.array(self.scale, dtype=float))
        except (RuntimeError, ValueError, OSError) as exc:
            first = (str(exc).strip() or type(exc).__name__).splitlines()[0]
            raise MeshPathError(
                f"obstacle {self.name!r}: cannot load {self.mesh}: {first}"
            ) from None
        if mesh.num_vertices < 4:
            raise MeshPathError(f"obstacle {self.name!r}: {self.mesh} has no volume")
        mesh.buildConvexHull(True, "Qt")
        return mesh.convex

    def geometry_object(self) -> pin.GeometryObject:
        """The obstacle as a Pinocchio geometry fixed to the world (joint 0, frame 0)."""
        return pin.GeometryObject(f"obstacle:{self.name}", 0, 0, self.placement, self.geometry())

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """A triangle mesh of the surface in the obstacle's frame: vertices [m] (V, 3), faces (F, 3).

        Boxes and meshes exactly (a mesh: its hull, what the field sees); spheres and capsules
        with 16 segments around.
        """
        if self.shape in ("sphere", "capsule"):
            return _capsule(self.size[0], self.size[1] if self.shape == "capsule" else 0.0)
        if self.shape == "box":
            return _box_corners(self.size), _BOX_FACES.copy()
        hull = self._hull
        verts = np.array(hull.points(), dtype=float).reshape(-1, 3)
        faces = np.array(
            [[hull.polygons(i)[j] for j in range(3)] for i in range(hull.num_polygons)], dtype=int
        ).reshape(-1, 3)
        return verts, faces

    def world_points(self) -> np.ndarray:
        """Points of the surface in the world [m] (V, 3) (the vertices of :meth:`triangles`)."""
        verts, _ = self.triangles()
        oMo = self.placement
        return verts @ oMo.rotation.T + oMo.translation

    def outline(self, h: int, v: int) -> np.ndarray:
        """The obstacle's outline seen along the third world axis: a convex polygon (M, 2) [m].

        Args:
            h: World axis drawn horizontally.
            v: World axis drawn vertically.
        """
        pts = self.world_points()[:, [h, v]]
        return _hull_2d(pts)

    def describe(self) -> str:
        """``table: box 1.2 x 0.8 x 0.04 m at (0.6, 0, 0.78) m``."""
        if self.shape == "mesh":
            what = f"mesh {self.mesh.name}" if self.mesh is not None else "mesh"
        else:
            what = f"{self.shape} " + " x ".join(f"{s:g}" for s in self.size) + " m"
        return f"{self.name}: {what} at ({', '.join(f'{x:g}' for x in self.xyz)}) m"


def _box_corners(size: Sequence[float]) -> np.ndarray:
    """The 8 corners of a box of edge lengths ``size`` centred at the origin, index ``4x + 2y + z``."""
    half = 0.5 * np.array(size, dtype=float)
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half


_BOX_FACES = np.array(
    [
        (0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5),  # x = -, x = +
        (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6),  # y = -, y = +
        (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3),  # z = -, z = +
    ]
)  # fmt: skip
"""Triangles of :func:`_box_corners`, outward."""


def _capsule(radius: float, length: float, segments: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """A capsule (a sphere when ``length`` is 0) along z as a closed triangle mesh."""
    rings = []
    half_rings = segments // 2
    for end, sign in ((0.5 * length, 1.0), (-0.5 * length, -1.0)):
        for i in range(half_rings + 1):
            polar = 0.5 * np.pi * i / half_rings  # 0 at the equator, pi/2 at the pole
            z = end + sign * radius * np.sin(polar)
            r = radius * np.cos(polar)
            ring = [
                (r * np.cos(a), r * np.sin(a), z)
                for a in np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
            ]
            rings.append((sign, i, ring))
    top = [ring for sign, i, ring in rings if sign > 0][::-1]  # pole to equator
    bottom = [ring for sign, i, ring in rings if sign < 0]  # equator to pole
    ordered = top + bottom
    verts = np.array([p for ring in ordered for p in ring], dtype=float)
    faces = []
    for k in range(len(ordered) - 1):
        a, b = k * segments, (k + 1) * segments
        for s in range(segments):
            s1 = (s + 1) % segments
            faces.append((a + s, b + s, b + s1))
            faces.append((a + s, b + s1, a + s1))
    return verts, np.array(faces, dtype=int)


def _hull_2d(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points (monotone chain), counter-clockwise, (M, 2)."""
    pts = np.unique(np.round(points, 12), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def obstacles_of(config) -> list[Obstacle]:
    """The obstacles of a config (``obstacles:``), mesh files resolved and confined.

    A mesh is read relative to the config file and must lie inside the config's folder,
    ``robot.package_dirs`` or ``robot.allow_mesh_paths`` (and look like its format).

    Raises:
        ConfigError: naming ``obstacles[i].<key>``.
    """
    from .mesh_paths import MeshRoots, resolve_mesh

    out = []
    label = config.file_label
    specs = config.spec.obstacles or []
    for i, spec in enumerate(specs):
        mesh = None
        if spec.shape == "mesh":
            robot = config.spec.robot
            try:
                roots = MeshRoots.for_urdf(
                    config.path if config.path is not None else config.base_dir / "config.yaml",
                    [config.resolve(d) for d in robot.package_dirs],
                    [config.resolve(d) for d in robot.allow_mesh_paths],
                )
                path = roots.realpath(config.resolve(spec.mesh))
                if not roots.allows(path):
                    raise ConfigError(
                        f"{path} is outside the config's folder ({config.base_dir}) and "
                        "robot.package_dirs; list its folder in robot.allow_mesh_paths to read it",
                        key=f"obstacles[{i}].mesh",
                        file=label,
                    )
                mesh = resolve_mesh(str(path), roots)
            except MeshPathError as exc:
                raise ConfigError(exc.message, key=f"obstacles[{i}].mesh", file=label) from None
        scale = spec.scale if isinstance(spec.scale, list | tuple) else [spec.scale] * 3
        try:
            obstacle = Obstacle(
                name=spec.name,
                shape=spec.shape,
                size=tuple(spec.size or ()),
                xyz=tuple(spec.pose.xyz),
                rpy=tuple(spec.pose.rpy),
                mesh=mesh,
                scale=(float(scale[0]), float(scale[1]), float(scale[2])),
            )
            obstacle.geometry()  # a mesh coal cannot read fails here, at build time
        except (ModelError, MeshPathError) as exc:
            key = f"obstacles[{i}].mesh" if spec.shape == "mesh" else f"obstacles[{i}].size"
            raise ConfigError(exc.message, key=key, file=label) from None
        out.append(obstacle)
    return out
