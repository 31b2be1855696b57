"""Obstacles: the robot's collision geometries pushed away from fixed obstacles (``obstacles:``).

Every collision geometry of the robot (meshes as their convex hulls) is paired with every obstacle
(:class:`~pmp_pin.obstacles.Obstacle`, fixed in the world); the repulsion is
:class:`~pmp_pin.fields.distance.DistanceField`'s, the force acting on the robot's witness point
only. A reach that an obstacle stops names it: ``limiting: obstacle:<name>``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import pinocchio as pin

from ..collision import DistanceSet, convex_collision_geometry
from ..errors import ModelError
from ..obstacles import Obstacle
from ..robot import Robot
from .base import Field
from .distance import DistanceField
from .registry import ObstacleFieldSpec, default

if TYPE_CHECKING:
    from ..scenario import BuildContext


class ObstacleField(DistanceField):
    """Keep the robot away from obstacles.

    Args:
        robot: The robot (loaded from a URDF with collision geometry).
        obstacles: The obstacles (distinct names).
        distance: Activation distance [m].
        gain: Force at contact [N].
        name: Field name.

    Raises:
        ModelError: for a robot without collision geometry, no obstacle or repeated names.
    """

    metric = "obstacle_min_distance_m"

    def __init__(
        self,
        robot: Robot,
        obstacles: Sequence[Obstacle],
        *,
        distance: float = default(ObstacleFieldSpec, "distance"),
        gain: float = default(ObstacleFieldSpec, "gain"),
        name: str = "obstacles",
    ):
        obstacles = list(obstacles)
        if not obstacles or not all(isinstance(o, Obstacle) for o in obstacles):
            raise ModelError(
                f"obstacles must be a non-empty list of pmp_pin.Obstacle, got {obstacles!r}"
            )
        names = [o.name for o in obstacles]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ModelError(f"obstacle names must be unique, repeated: {', '.join(dup)}")
        self.obstacles = obstacles
        body = convex_collision_geometry(robot)
        geom = pin.GeometryModel(body)
        for o in obstacles:
            geom.addGeometryObject(o.geometry_object())
        n = body.ngeoms
        pairs = [(i, n + j) for j in range(len(obstacles)) for i in range(n)]
        links = [robot.model.frames[o.parentFrame].name for o in body.geometryObjects]
        super().__init__(
            robot,
            DistanceSet(robot.model, geom, pairs, [*links, *names]),
            distance=distance,
            gain=gain,
            name=name,
        )

    def pair_label(self, a: str, b: str) -> str:
        """``obstacle:<name>`` (``b`` is the obstacle)."""
        return f"obstacle:{b}"


def from_spec(spec: ObstacleFieldSpec, ctx: BuildContext) -> list[Field]:
    """``fields.obstacles``: the obstacle field (none without ``obstacles:``)."""
    obstacles = ctx.obstacles
    if not obstacles:
        return []
    with ctx.at("obstacles"):
        made = ObstacleField(ctx.robot, obstacles, distance=spec.distance, gain=spec.gain)
    ctx.start_geometry(made)
    return [made]
