"""Self-collision: the robot's collision geometries pushed apart (``fields.self_collision``).

The pairs are every two collision geometries of the robot (meshes as their convex hulls) minus
those the SRDF disables (``disable_collisions``, when the robot has an SRDF) and minus geometries
on the same body or on a parent and its child joint (adjacent links always touch at their joint).
The repulsion is :class:`~pmp_pin.fields.distance.DistanceField`'s. Off unless a config asks for it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, cast

from ..collision import DistanceSet, convex_collision_geometry, self_collision_pairs
from ..robot import Robot
from .base import Field
from .distance import DistanceField
from .registry import SelfCollisionSpec, default

if TYPE_CHECKING:
    from ..scenario import BuildContext

_FROM_ROBOT = object()


class SelfCollisionField(DistanceField):
    """Keep the robot's links apart.

    Args:
        robot: The robot (loaded from a URDF with collision geometry).
        distance: Activation distance [m].
        gain: Force at contact [N].
        srdf: SRDF whose disabled pairs are skipped (default: the robot's own, if any; None: none).
        enabled: False: no force, the distance is only measured (``self_collision_min_distance_m``).
        name: Field name.

    Raises:
        ModelError: for a robot without collision geometry or an unreadable SRDF.
    """

    metric = "self_collision_min_distance_m"

    def __init__(
        self,
        robot: Robot,
        *,
        distance: float = default(SelfCollisionSpec, "distance"),
        gain: float = default(SelfCollisionSpec, "gain"),
        srdf: str | Path | object | None = _FROM_ROBOT,
        enabled: bool = True,
        name: str = "self_collision",
    ):
        geom = convex_collision_geometry(robot)
        if srdf is _FROM_ROBOT:
            srdf = getattr(robot.source, "srdf", None) if robot.source is not None else None
        pairs = self_collision_pairs(robot.model, geom, cast(str | Path | None, srdf))
        links = [robot.model.frames[o.parentFrame].name for o in geom.geometryObjects]
        super().__init__(
            robot,
            DistanceSet(robot.model, geom, pairs, links),
            distance=distance,
            gain=gain,
            enabled=enabled,
            name=name,
        )


def from_spec(spec: SelfCollisionSpec | None, ctx: BuildContext) -> list[Field]:
    """``fields.self_collision``: the self-collision field (none unless the section is given)."""
    if spec is None:
        return []
    with ctx.at("fields.self_collision"):
        made = SelfCollisionField(
            ctx.robot, distance=spec.distance, gain=spec.gain, enabled=spec.enabled
        )
    ctx.start_geometry(made)
    return [made]
