"""YAML task files: the schema of the run contract, and the door to loading and its errors.

This module holds the schema: one pydantic model per section (``extra="forbid"``), each key
declared once with its default, meaning and unit (:func:`~pmp_pin.schema_types.option`; the fields'
sections come from :mod:`pmp_pin.fields.registry`). ``docs/config.md`` is generated from it. The
rest of the contract lives next door and is re-exported here:

- :mod:`pmp_pin.config_loading` -- :func:`load_config`, :func:`from_dict`, ``--set`` overrides and
  the :class:`Config` a run reads;
- :mod:`pmp_pin.config_yaml` -- the safe YAML reader, its duplicate keys and its limits;
- :mod:`pmp_pin.config_messages` -- pydantic's errors as one :class:`~pmp_pin.errors.ConfigError`
  naming the file, the dotted key path, what is wrong and the bad value (close names for unknown
  keys).

Paths inside a config (``robot.urdf``, ``robot.srdf``, ``robot.package_dirs``,
``robot.allow_mesh_paths``, ``obstacles[i].mesh``) are relative to the config file.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    field_validator,
    model_validator,
)

from .errors import suggestion
from .fields.registry import (
    ComSpec,
    FeetSpec,
    FieldsSpec,
    FocalSpec,
    ObstacleFieldSpec,
    RomSpec,
    SelfCollisionSpec,
    UserFieldSpec,
)
from .schema_types import (  # noqa: F401  (re-exported: the sweeps' schema builds on them)
    AtKey,
    Axis,
    FiniteFloat,
    Lookahead,
    NonNegativeFloat,
    Number,
    PositiveFloat,
    Spec,
    option,
    show,
    yaml_scalar,
)

_AtKey = AtKey
_Number = Number
_show = show
_yaml_scalar = yaml_scalar


class _Spec(Spec, BaseModel):  # BaseModel named so that linters see a pydantic model
    """A config section (:class:`~pmp_pin.schema_types.Spec`)."""


class RobotSpec(_Spec):
    """``robot:`` the model, its end-effector and its start posture."""

    urdf: str | None = option(
        None,
        "URDF file. Exactly one of `urdf` and `example_robot_data`. The file is checked before "
        "Pinocchio reads it: XML, unique link and joint names, one tree (no cycle), masses > 0 "
        "and positive-definite inertias (massless frames with zero inertia are allowed).",
        kind="path",
        shown="-",
    )
    example_robot_data: str | None = option(
        None,
        "A model name of example-robot-data (`pmp-pin robots` lists them: `talos`, `g1`, `icub`, "
        "...). Close names are suggested for a typo.",
        kind="string",
        shown="-",
    )
    srdf: str | None = option(
        None,
        "SRDF with reference postures; only with `urdf` (example-robot-data models bring theirs).",
        kind="path",
    )
    reference_posture: str | None = option(
        None,
        "SRDF posture the start posture is built on; `neutral` for Pinocchio's neutral "
        "configuration. For example-robot-data models, the loader's posture.",
        kind="string",
        shown="`half_sitting` if the SRDF has it, else the neutral posture",
    )
    package_dirs: list[str] = option(
        [],
        "Extra folders for `package://` URIs. The URDF's folder, its parents, `ROS_PACKAGE_PATH` "
        "and example-robot-data's model folder are always searched. Meshes may be read anywhere "
        "inside these folders (see [Mesh files](#mesh-files-what-a-urdf-may-read)).",
        kind="list of paths",
    )
    allow_mesh_paths: list[str] = option(
        [],
        "Places outside the URDF's package tree and `package_dirs` its meshes may be read from. "
        "Each must exist. Only for a URDF you trust: its meshes (an OBJ's comments included) are "
        "embedded in `scene.html`.",
        kind="list of paths (folders or files)",
    )
    end_effector: str = option(
        ...,
        "Frame pulled to the target (e.g. `hand_tip`, `gripper_right_base_link`).",
        kind="string",
    )
    floating_base: bool | None = option(
        None,
        "Add a free-flyer root joint (a humanoid standing on its feet).",
        kind="bool",
        shown="`false` for `urdf`; the loader's choice for `example_robot_data`",
    )
    locked_joints: list[str] = option(
        [],
        "Joints removed from the model, fixed at the start posture (grippers, head).",
        kind="list of joint names",
    )
    posture: dict[str, FiniteFloat] = option(
        {},
        "Start posture, applied on top of the reference posture; 1-dof joints only.",
        unit="deg (revolute, continuous), m (prismatic)",
        kind="mapping joint -> number",
    )
    task_axes: list[Axis] = option(
        ["x", "y", "z"],
        "World axes of the end-effector task, distinct. A planar body in the y-z plane uses `[y, "
        "z]`.",
        kind="list of `x`, `y`, `z`",
    )

    @model_validator(mode="after")
    def _one_source(self):
        if (self.urdf is None) == (self.example_robot_data is None):
            raise ValueError("give exactly one of 'urdf' and 'example_robot_data'")
        if self.srdf is not None and self.urdf is None:
            raise _AtKey("srdf", "'srdf' goes with 'urdf' (example-robot-data models bring theirs)")
        return self

    @field_validator("task_axes")
    @classmethod
    def _distinct_axes(cls, value: list[str]) -> list[str]:
        if not value:
            raise ValueError("needs at least one axis of x, y, z, got []")
        if len(set(value)) != len(value):
            raise ValueError(f"must be distinct axes of x, y, z, got {value}")
        return value


def _margin(value: Any) -> Any:
    """A support margin is a number or ``auto``: say so for any other string."""
    if isinstance(value, str) and value != "auto":
        raise ValueError(f"must be a number of metres >= 0 or 'auto', got {_yaml_scalar(value)}")
    return value


SupportMargin = Annotated[NonNegativeFloat | Literal["auto"] | None, BeforeValidator(_margin)]
"""The CoM walls' inset [m]: a number, ``auto`` (a share of the support's width) or unset (``auto``
for a robot held by its feet, 0 otherwise: see :func:`pmp_pin.scenario.support_margin`)."""


class SupportSpec(_Spec):
    """``support:`` the balance constraint (omit for no CoM field)."""

    com_interval: tuple[FiniteFloat, FiniteFloat] | None = option(
        None,
        "Interval of the CoM's ground projection along the first task axis, `lower < upper` (the "
        "paper's foot, ankle at the origin: `[-0.05, 0.25]`).",
        unit="m",
        kind="`[lower, upper]`",
    )
    com_frame: str | None = option(
        None,
        "Frame where the balance force acts (the paper: the centre of the pelvis, "
        "`pelvis_center`).",
        kind="frame name",
        shown="null (the CoM itself)",
    )
    feet: list[str] = option(
        [],
        "Frames standing on the ground, distinct. They define the support polygon (convex hull of"
        " their soles on the ground) and, with a floating base, are held at their start "
        "placements by the foot anchors.",
        kind="list of frame names",
    )
    foot_polygon: list[tuple[FiniteFloat, FiniteFloat]] | None = option(
        None,
        "Sole outline in each foot frame's xy plane; needs `feet`.",
        unit="m",
        kind="list of `[x, y]`, at least 3",
        shown="null (read from each foot's collision geometry)",
    )
    margin: SupportMargin = option(
        None,
        "The CoM walls' support inset by this on every side (an exact polygon offset); must leave"
        " a non-empty support. `auto` is 0.2 x the support's smallest width: room for the centre "
        "of pressure beyond the capture point the walls hold (`docs/method.md`, *Room for the "
        "centre of pressure*). The ZMP margin is measured against the physical soles, "
        "`com_min_margin_m` against the inset.",
        unit="m",
        kind="number >= 0, `auto`, or unset",
        shown="unset: `auto` for a floating base held by `feet`, else `0.0`",
    )
    friction: PositiveFloat = option(
        0.7,
        "Coulomb friction coefficient `mu` of the soles on the ground: the feet's contact wrench "
        "cones, the `friction` feasibility limit (see `docs/method.md`) and the physics engine's "
        "(`execution:`).",
        unit="-",
        kind="number > 0",
    )

    @model_validator(mode="after")
    def _consistent(self):
        if self.com_interval is not None and not self.com_interval[0] < self.com_interval[1]:
            raise _AtKey(
                "com_interval",
                f"must be [lower, upper] with lower < upper, got {list(self.com_interval)}",
            )
        if self.foot_polygon is not None and len(self.foot_polygon) < 3:
            raise _AtKey(
                "foot_polygon",
                f"needs at least 3 points [x, y], got {len(self.foot_polygon)}",
            )
        if self.foot_polygon is not None and not self.feet:
            raise _AtKey("foot_polygon", "needs 'feet' (the frames it is given in)")
        if len(set(self.feet)) != len(self.feet):
            raise _AtKey("feet", f"must be distinct frames, got {self.feet}")
        return self


class OrientationSpec(_Spec):
    """``task.orientation:`` an optional hand orientation target (off by default)."""

    rpy_deg: tuple[FiniteFloat, FiniteFloat, FiniteFloat] | None = option(
        None,
        "Target orientation of the end-effector.",
        unit="deg",
        kind="`[roll, pitch, yaw]`",
        shown="null (off)",
    )
    relative: bool = option(
        True,
        "Relative to the start orientation (in the frame's own axes); `false`: absolute, world "
        "frame.",
        kind="bool",
    )
    stiffness: PositiveFloat = option(
        200.0,
        "Stiffness of the orientation attractor.",
        unit="N m/rad",
        kind="number > 0",
    )


class SegmentSpec(_Spec):
    """One entry of ``task.sequence`` (or ``task.effectors[i].sequence``): a move, then a hold."""

    offset: list[FiniteFloat] | None = option(
        None,
        "Target relative to the previous segment's target (the first: to the end-effector's "
        "start). Exactly one of `offset` and `target`.",
        unit="m",
        kind="list, one value per task axis",
        shown="-",
    )
    target: list[FiniteFloat] | None = option(
        None,
        "Absolute target, world frame, along the task axes.",
        unit="m",
        kind="list, one value per task axis",
        shown="-",
    )
    duration: PositiveFloat = option(
        ...,
        "Movement time of the segment.",
        unit="s",
        kind="number > 0",
    )
    hold: NonNegativeFloat = option(
        0.0,
        "Time the target stays at the segment's target before the next segment starts (after the "
        "last: before `settle`).",
        unit="s",
        kind="number >= 0",
    )

    @model_validator(mode="after")
    def _one_goal(self):
        if (self.offset is None) == (self.target is None):
            raise ValueError(
                "give exactly one of 'offset' (relative to the previous segment's target) and "
                "'target'"
            )
        return self


def _one_move(spec) -> None:
    """Exactly one of offset, target and sequence; no duration with a sequence."""
    if spec.sequence is not None and (spec.offset is not None or spec.target is not None):
        both = "offset" if spec.offset is not None else "target"
        raise _AtKey(both, "goes without 'sequence' (the segments give the targets): give one")
    if spec.sequence is None and (spec.offset is None) == (spec.target is None):
        raise ValueError("give exactly one of 'offset' (relative to the start) and 'target'")
    if spec.sequence is not None and "duration" in spec.model_fields_set:
        raise _AtKey("duration", "goes with offset or target: each sequence segment has its own")
    if spec.sequence is not None and not spec.sequence:
        raise _AtKey("sequence", "is empty: list at least one segment")


class EffectorSpec(_Spec):
    """One entry of ``task.effectors``: a frame and where it goes (a focal field of its own)."""

    frame: str = option(
        ...,
        "The frame pulled; distinct across entries.",
        kind="frame name",
    )
    offset: list[FiniteFloat] | None = option(
        None,
        "Target relative to the frame's start. Exactly one of `offset`, `target` and `sequence`.",
        unit="m",
        kind="list, one value per task axis",
        shown="-",
    )
    target: list[FiniteFloat] | None = option(
        None,
        "Absolute target, world frame.",
        unit="m",
        kind="list, one value per task axis",
        shown="-",
    )
    sequence: list[SegmentSpec] | None = option(
        None,
        "The frame's own sequence (as `task.sequence`); each effector may have one, of any length.",
        kind="list of segments",
        shown="-",
    )
    duration: PositiveFloat | None = option(
        None,
        "Movement time (not with `sequence`).",
        unit="s",
        kind="number > 0",
        shown="`task.duration`",
    )
    orientation: OrientationSpec | None = option(
        None,
        "The frame's orientation target, as `task.orientation` (field `orientation:<frame>`).",
        kind="mapping",
        shown="null (off)",
    )
    weight: PositiveFloat = option(
        1.0,
        "Scales `fields.focal.stiffness` and `fields.focal.max_force` for this frame.",
        kind="number > 0",
    )

    @model_validator(mode="after")
    def _one_goal(self):
        _one_move(self)
        return self


class GazeSpec(_Spec):
    """``task.gaze:`` a camera axis of a (head) frame kept pointing at the target."""

    frame: str = option(
        ...,
        "The frame carrying the camera: Talos `head_2_link` (axis `[1, 0, 0]`), iCub `head` (axis"
        " `[-1, 0, 0]`).",
        kind="frame name",
    )
    axis: tuple[FiniteFloat, FiniteFloat, FiniteFloat] = option(
        (1.0, 0.0, 0.0),
        "The camera axis in the frame's own coordinates (normalised).",
        kind="`[x, y, z]`, non-zero",
    )
    target: str | tuple[FiniteFloat, FiniteFloat, FiniteFloat] = option(
        "effector",
        "What is looked at: the moving target of the end-effector (with `effectors`: the first; "
        "or the one whose `frame` is given), so the head follows the hand's commanded path and "
        "ends on its target; or a fixed world point.",
        unit="m",
        kind="`effector`, an effector's frame, or `[x, y, z]`",
    )
    stiffness: PositiveFloat = option(
        50.0,
        "`k` of `U = k (1 - a·u)`.",
        unit="N m",
        kind="number > 0",
    )
    joints: Literal["all", "neck"] | list[str] = option(
        "all",
        "The joints the gaze turns. `all`: every joint that moves the frame (the exact `-dU/dq`; "
        "the trunk helps where the neck's range ends, and the start posture relaxes to look at "
        "the hand before the Go signal, reported in `relaxation`). `neck`: only the joints that "
        "move the frame and no effector or foot (Talos `head_1_joint`, `head_2_joint`; iCub "
        "`neck_*`): the gaze then never moves the body, but stops at the neck's limits.",
        kind="`all`, `neck` or a list of joint names",
    )

    @field_validator("axis")
    @classmethod
    def _not_zero(cls, value):
        if math.hypot(*value) < 1e-9:
            raise ValueError(f"must be a non-zero direction, got {list(value)}")
        return value


class TaskSpec(_Spec):
    """``task:`` where the end-effector goes, how fast, with which load."""

    offset: list[FiniteFloat] | None = option(
        None,
        "Target relative to the end-effector's start. Exactly one of `offset` and `target`.",
        unit="m",
        kind="list, one value per task axis",
        shown="-",
    )
    target: list[FiniteFloat] | None = option(
        None,
        "Absolute target in the world frame, along the task axes. A target out of reach is not an"
        " error: the run completes with `reached: false` and `limiting` says what stopped it.",
        unit="m",
        kind="list, one value per task axis",
        shown="-",
    )
    sequence: list[SegmentSpec] | None = option(
        None,
        "Instead of `offset` / `target`: a chain of moves of the end-effector, below.",
        kind="list of segments",
    )
    effectors: list[EffectorSpec] | None = option(
        None,
        "Instead of `offset` / `target` / `sequence` / `orientation`: several frames at once, "
        "below.",
        kind="list of effectors",
    )
    duration: PositiveFloat = option(
        1.0,
        "Movement time T: the minimum-jerk moving target arrives at T.",
        unit="s",
        kind="number > 0",
    )
    load: NonNegativeFloat = option(
        0.0,
        "Point mass at the end-effector, seen by the CoM and the inverse dynamics.",
        unit="kg",
        kind="number >= 0",
    )
    settle: NonNegativeFloat = option(
        0.0,
        "Extra planned time after T (the target stays at the goal).",
        unit="s",
        kind="number >= 0",
    )
    tolerance: PositiveFloat = option(
        1.0e-3,
        "`reached` is `final_error_m <= tolerance`.",
        unit="m",
        kind="number > 0",
    )
    relax: bool = option(
        True,
        "Relax the start posture before the Go signal until the drift it leaves adds no torque "
        "(see `relaxation` below and `docs/method.md`). A relaxation that moves a joint by more "
        "than 2 deg says so in `notes` (and on the command line); `figures/posture.png` then "
        "draws the configured posture beside the relaxed one. `false` starts the plan exactly at "
        "`robot.posture` (checked as a start like any other: the CoM inside the support, no joint"
        " deep beyond its range); when its fields do not hold it at rest (a joint in its wall), a"
        " note says so and the plan starts with that transient.",
        kind="`true` / `false`",
    )
    orientation: OrientationSpec | None = option(
        None,
        "Optional hand orientation target, below.",
        kind="mapping",
        shown="null (off)",
    )
    gaze: GazeSpec | None = option(
        None,
        "A camera axis of a (head) frame kept pointing at the target, below.",
        kind="mapping",
        shown="null (off)",
    )

    @model_validator(mode="after")
    def _one_goal(self):
        if self.effectors is None:
            _one_move(self)
            return self
        if not self.effectors:
            raise _AtKey("effectors", "is empty: list at least one effector")
        for key in ("offset", "target", "sequence", "orientation"):
            if getattr(self, key) is not None:
                raise _AtKey(
                    key,
                    f"goes with the single-effector form: with 'effectors' give each effector "
                    f"its own (task.effectors[i].{key})",
                )
        frames = [e.frame for e in self.effectors]
        for i, frame in enumerate(frames):
            if frame in frames[:i]:
                raise _AtKey(
                    f"effectors[{i}].frame",
                    f"frame {frame!r} is already effectors[{frames.index(frame)}]: one entry "
                    "per frame",
                )
        return self

    def motion_duration(self) -> float:
        """From the Go signal to the end of the last move (and hold) [s], before ``settle``."""
        if self.effectors is not None:
            return max(_move_duration(e, self.duration) for e in self.effectors)
        return _move_duration(self, self.duration)


def _move_duration(spec, default: float) -> float:
    """Duration of one effector's move: its sequence's total, its own duration or the task's."""
    if spec.sequence is not None:
        return float(sum(seg.duration + seg.hold for seg in spec.sequence))
    own = getattr(spec, "duration", None)
    return float(default if own is None else own)


class PoseSpec(_Spec):
    """``obstacles[i].pose``: position [m] and roll, pitch, yaw [rad] in the world."""

    xyz: tuple[FiniteFloat, FiniteFloat, FiniteFloat] = option(
        (0.0, 0.0, 0.0),
        "Position of the obstacle's frame (its centre for the primitives) in the world.",
        unit="m",
        kind="`[x, y, z]`",
    )
    rpy: tuple[FiniteFloat, FiniteFloat, FiniteFloat] = option(
        (0.0, 0.0, 0.0),
        "Orientation, the URDF's convention `R = Rz(yaw) Ry(pitch) Rx(roll)`.",
        unit="rad",
        kind="`[roll, pitch, yaw]`",
    )


class ObstacleSpec(_Spec):
    """One entry of ``obstacles:`` (see :mod:`pmp_pin.obstacles`)."""

    name: str = option(
        ...,
        "Unique; a reach it stops ends `limiting: obstacle:<name>`.",
        kind="letters, digits, `_`, `-`, `.`",
    )
    shape: Literal["box", "sphere", "capsule", "mesh"] = option(
        ...,
        "The solid: a primitive sized by `size`, or a mesh file (`mesh`, `scale`).",
        kind="`box`, `sphere`, `capsule` or `mesh`",
    )
    size: list[PositiveFloat] | None = option(
        None,
        "`box`: the full edge lengths `[x, y, z]`; `sphere`: `[radius]`; `capsule`: `[radius, "
        "length]`, `length` the straight part along the capsule's z axis.",
        unit="m",
        kind="list of numbers > 0",
        shown="required (not for `mesh`)",
    )
    mesh: str | None = option(
        None,
        "STL, OBJ, DAE or PLY, relative to the config file; it must lie inside the config's "
        "folder, `robot.package_dirs` or `robot.allow_mesh_paths` and look like its format (as a "
        "URDF's meshes). The field uses its convex hull.",
        kind="path",
        shown="required for `mesh`",
    )
    scale: PositiveFloat | list[PositiveFloat] = option(
        1.0,
        "Scale of the mesh (`mesh` only).",
        kind="number > 0 or 3 of them",
    )
    pose: PoseSpec = PoseSpec()

    @field_validator("name")
    @classmethod
    def _safe(cls, value: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", value):
            raise ValueError(f"must be letters, digits, '_', '-' or '.', got {value!r}")
        return value

    @model_validator(mode="after")
    def _sized(self):
        from .obstacles import SIZE_MEANING, SIZES

        if self.shape == "mesh":
            if self.mesh is None:
                raise _AtKey("mesh", "a mesh obstacle needs 'mesh' (a mesh file)")
            if self.size is not None:
                raise _AtKey("size", "a mesh obstacle takes 'scale', not 'size'")
            if isinstance(self.scale, list) and len(self.scale) not in (1, 3):
                raise _AtKey("scale", f"needs one factor or three (x, y, z), got {len(self.scale)}")
            return self
        if self.mesh is not None:
            raise _AtKey("mesh", f"only a mesh obstacle takes 'mesh' (this one is a {self.shape})")
        if self.scale != 1.0:
            raise _AtKey(
                "scale", f"only a mesh obstacle takes 'scale' (this one is a {self.shape})"
            )
        want = SIZES[self.shape]
        if self.size is None:
            raise _AtKey("size", f"a {self.shape} needs 'size': {SIZE_MEANING[self.shape]}")
        if len(self.size) != want:
            raise _AtKey(
                "size",
                f"a {self.shape} needs {want} value{'s' if want > 1 else ''}, "
                f"{SIZE_MEANING[self.shape]}, got {len(self.size)}: {self.size}",
            )
        return self


class IntegratorSpec(_Spec):
    """``integrator:`` method and step (default: the fast linearly-implicit method)."""

    method: str = option(
        "implicit",
        "`implicit`: linearly-implicit (Rosenbrock-Euler), stable on the stiff walls at large "
        "steps; `euler`: explicit Euler, the paper's method; `rk4`: classical Runge-Kutta 4.",
        kind="`implicit`, `euler` or `rk4`",
    )
    dt: PositiveFloat | None = option(
        None,
        "Step. Too large a step for an explicit method makes the integration diverge: the run "
        "stops with an error that names the field and suggests a smaller `dt` or `method: "
        "implicit`.",
        unit="s",
        kind="number > 0",
        shown="{implicit_dt} for `implicit`, {euler_dt} for `euler` and `rk4`",
    )
    record_dt: PositiveFloat | None = option(
        None,
        "Spacing of the recorded samples (rounded to whole steps).",
        unit="s",
        kind="number > 0",
        shown="max(`dt`, {record_dt})",
    )

    @field_validator("method")
    @classmethod
    def _known(cls, value: str) -> str:
        from .grid import METHODS

        if value not in METHODS:
            raise ValueError(
                f"unknown integrator {value!r}{suggestion(value, METHODS)}; "
                f"use one of {', '.join(METHODS)}"
            )
        return value


class AdaptationSpec(_Spec):
    """``adaptation:`` gradient descent of the compliance on the peak torque."""

    steps: Annotated[int, Field(ge=1, le=1000)] = option(
        15,
        "Accepted descent steps (the paper: 15).",
        kind="integer, 1 to 1000",
    )
    groups: dict[str, list[str]] | None = option(
        None,
        "Joints adapted together (e.g. legs, torso, arms); a joint is in at most one group.",
        kind="mapping name -> list of actuated joints",
        shown="null (one group per actuated joint)",
    )
    step_size: PositiveFloat = option(
        0.5,
        "Initial step.",
        unit="log-compliance",
        kind="number > 0",
    )
    temperature: PositiveFloat = option(
        0.02,
        "Of the log-sum-exp surrogate of the peak, relative to the initial `Q_peak`.",
        unit="-",
        kind="number > 0",
    )
    gradient: Literal["central", "forward"] = option(
        "forward",
        "Finite differences of the gradient.",
        kind="`forward` or `central`",
    )
    workers: Annotated[int, Field(ge=1, le=64)] | None = option(
        None,
        "Processes evaluating the differences (the result does not depend on it).",
        kind="integer, 1 to 64",
        shown="the available cores, at most {max_workers}",
    )
    min_compliance: PositiveFloat = option(
        1.0e-5,
        "Lower bound of a group's compliance relative to the largest.",
        unit="-",
        kind="number > 0",
    )
    dt: PositiveFloat | None = option(
        None,
        "Step of the descent's plans (multi-fidelity); the adapted Cvec is re-planned at "
        "`integrator.dt` and that plan is reported.",
        unit="s",
        kind="number > 0 or null",
        shown="{adaptation_dt_factor} x `integrator.dt` (implicit), else `integrator.dt`",
    )
    objective: Literal["q_peak", "effort"] = option(
        "q_peak",
        "What the descent lowers: the peak torque `Q_peak`, or the largest effort ratio `max "
        "|tau_i| / tau_max,i` over the joints with a URDF effort limit (`effort` needs some).",
        kind="`q_peak` or `effort`",
        shown="`q_peak` (the paper)",
    )
    constraints: list[Literal["zmp", "friction", "effort"]] = option(
        [],
        "Dynamic constraints the reported plan must meet: `zmp` (ground pushes up, ZMP margin >= "
        "0), `friction` (`|F_t| / F_n <= support.friction`, the feet's cones balance every "
        "sample), `effort` (`effort_max_ratio <= 1`); all three = `dynamically_feasible`. "
        "Penalties on the per-sample series guide the descent; the reported step meets them by "
        "the re-planned plan's own metrics. `zmp` and `friction` need a ground (`support:`, with "
        "`feet` for a floating base).",
        kind="list of `zmp`, `friction`, `effort`, distinct",
        shown="`[]` (the paper's rule)",
    )

    @field_validator("constraints")
    @classmethod
    def _distinct_constraints(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError(f"must be distinct, got {value}")
        return value


class ExecutionSpec(_Spec):
    """``execution:`` run the plan in a physics engine (``pmp-pin run --execute``)."""

    engine: Literal["mujoco"] = option(
        "mujoco",
        "The physics engine.",
        kind="`mujoco`",
    )
    dt: PositiveFloat = option(
        1.0e-3,
        "MuJoCo's time step; the plan is interpolated to it.",
        unit="s",
        kind="number > 0",
    )
    hold: NonNegativeFloat = option(
        0.5,
        "Time the last posture is held, at rest, after the plan.",
        unit="s",
        kind="number >= 0",
    )
    settle: NonNegativeFloat = option(
        0.2,
        "Time the robot settles on its soles holding the first posture before the plan starts "
        "(not recorded).",
        unit="s",
        kind="number >= 0",
    )
    kp: PositiveFloat | None = option(
        None,
        "PD stiffness of every actuated joint.",
        unit="N m/rad (N/m)",
        kind="number > 0 or null",
        shown="null: each joint's effort limit / {gain_angle} rad ({default_kp} without a limit)",
    )
    kd: NonNegativeFloat | None = option(
        None,
        "PD damping of every actuated joint.",
        unit="N m s/rad (N s/m)",
        kind="number >= 0 or null",
        shown="null: {damping_time} s x `kp`",
    )
    foot_mass: PositiveFloat = option(
        1.0,
        "A fixed base (the planar body) stands on its root link, which has no mass in Pinocchio: "
        "the mass of that foot in MuJoCo.",
        unit="kg",
        kind="number > 0",
    )
    fall_tilt_deg: Annotated[float, Field(gt=0, lt=90, allow_inf_nan=False), _Number] = option(
        10.0,
        "A foot tilting more than this means the robot fell.",
        unit="deg",
        kind="number in (0, 90)",
    )
    fall_com_ratio: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False), _Number] = option(
        0.5,
        "The CoM's height above the ground dropping below this share of its start value means the"
        " robot fell.",
        unit="-",
        kind="number in (0, 1)",
    )


SUITE_ENTRIES = (
    "summary.json",
    "summary.md",
    "config.yaml",
    "figures",
    "NOTES.txt",
    "scene.html",
    "metrics.json",
    "trajectory.npz",
    "executed.npz",
)
"""What a suite's folder holds besides its variants' folders (and what ``pmp-pin view`` reads there):
no variant may be named so, in any letter case (case-insensitive filesystems)."""
VARIANT_NAME_MAX = 100
"""Longest variant name [characters]: it names a folder, and ``<name>_<variant>`` a run."""


class VariantSpec(BaseModel):
    """One entry of ``variants:``: a name and overrides of any other key."""

    model_config = ConfigDict(extra="allow", frozen=True)
    name: str

    @field_validator("name")
    @classmethod
    def _safe(cls, value: str) -> str:
        problem = variant_name_problem(value)
        if problem:
            raise ValueError(problem)
        return value


def variant_name_problem(name: str) -> str | None:
    """What makes ``name`` unfit to name a variant's folder inside its suite's, or None."""
    if (
        not isinstance(name, str)
        or not re.fullmatch(r"[A-Za-z0-9_.-]+", name)
        or name in (".", "..")
    ):
        return f"must be letters, digits, '_', '-' or '.' (it names a folder), got {name!r}"
    if name.startswith("."):
        return f"must not start with '.' (it names a folder), got {name!r}"
    if len(name) > VARIANT_NAME_MAX:
        return f"is {len(name)} characters long, at most {VARIANT_NAME_MAX} (it names a folder)"
    taken = {n.lower(): n for n in SUITE_ENTRIES}
    if name.lower() in taken:
        return (
            f"{name!r} names the suite's own {taken[name.lower()]}; pick another name "
            f"(not {', '.join(SUITE_ENTRIES)})"
        )
    return None


class RunSpec(_Spec):
    """The whole config file."""

    name: str | None = option(
        None,
        "Run name: the default output folder is `runs/<name>`.",
        kind="letters, digits, `_`, `-`, `.`",
        shown="the file's stem",
    )
    description: str | None = option(
        None,
        "Free text.",
        kind="string",
    )
    robot: RobotSpec
    support: SupportSpec | None = None
    task: TaskSpec
    fields: FieldsSpec = FieldsSpec()
    compliance: list[NonNegativeFloat] | dict[str, NonNegativeFloat] | None = option(
        None,
        "The paper's `Cvec`: `q_dot = C tau`. A list has one value per actuated dof in model "
        "order (`pmp-pin validate` prints the count); a mapping names actuated joints, the others"
        " get 1. At least one value must be > 0.",
        unit="rad/(N m s) (m/(N s) for prismatic joints)",
        kind="list of numbers >= 0, or mapping joint -> number >= 0",
        shown="null (all 1)",
    )
    base_compliance: NonNegativeFloat | list[NonNegativeFloat] = option(
        1.0,
        "Compliance of the floating base rows (x y z translation, then rotation); ignored with a "
        "fixed base.",
        unit="m/(N s) for translation, rad/(N m s) for rotation",
        kind="number >= 0, or list of 6",
    )
    integrator: IntegratorSpec = IntegratorSpec()
    adaptation: AdaptationSpec | None = None
    execution: ExecutionSpec | None = None
    obstacles: list[ObstacleSpec] | None = None
    variants: list[VariantSpec] | None = option(
        None,
        "A suite: each entry has a `name` (same characters as `name`, at most 100, not starting "
        "with `.`, unique even ignoring letter case, and none of the suite's own entries "
        "`summary.json`, `summary.md`, `config.yaml`, `figures`, `NOTES.txt`, `scene.html`, "
        "`metrics.json`, `trajectory.npz` in any case: it names the variant's folder) and "
        "overrides of any other key, merged into the rest of the file (mappings key by key, other"
        " values replaced). Each variant is validated up front and runs as its own task, named "
        "`<name>_<variant name>` unless it sets `name`. Errors in a variant carry its key path, "
        "`variants[i].<key>`, from `validate` and `run` alike.",
        kind="list of mappings",
    )
    sweep: SweepSpec | None = None  # pmp_pin/sweeps/spec.py (``pmp-pin sweep``)

    @field_validator("obstacles")
    @classmethod
    def _distinct_obstacles(cls, value):
        if value:
            names = [o.name for o in value]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"obstacle names must be unique, repeated: {', '.join(dup)}")
        return value

    @field_validator("name")
    @classmethod
    def _safe_name(cls, value: str | None) -> str | None:
        if value is not None and (
            not re.fullmatch(r"[A-Za-z0-9_.-]+", value) or value in (".", "..")
        ):
            raise ValueError(
                f"must be letters, digits, '_', '-' or '.' (it names a folder), got {value!r}"
            )
        return value

    @field_validator("base_compliance")
    @classmethod
    def _base_size(cls, value):
        if isinstance(value, list) and len(value) != 6:
            raise ValueError(
                "needs one value or 6 (base translation x y z, rotation x y z), "
                f"got {len(value)}: {value}"
            )
        return value

    @field_validator("variants")
    @classmethod
    def _unique(cls, value):
        if value is not None:
            names = [v.name for v in value]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"variant names must be unique, repeated: {', '.join(dup)}")
            lower = [n.lower() for n in names]
            same = sorted({n for n in names if lower.count(n.lower()) > 1})
            if same:
                raise ValueError(
                    "variant names must differ in more than letter case (they name folders), "
                    f"repeated: {', '.join(same)}"
                )
            if not value:
                raise ValueError("is empty: list at least one variant or remove 'variants'")
        return value


# The loading, the YAML reader and the messages are modules of their own (one idea each); their
# public names are pmp_pin.config's too.
from .config_loading import (  # noqa: E402
    Config,
    apply_overrides,
    check_length,
    deep_merge,
    from_dict,
    load_config,
    parse_override,
)
from .config_yaml import (  # noqa: E402
    MAX_CONFIG_BYTES,
    MAX_INT_CHARS,
    MAX_YAML_DEPTH,
    MAX_YAML_NODES,
    TOP,
    read_yaml,
)
from .sweeps.spec import SweepSpec  # noqa: E402  (it builds on the models above)

RunSpec.model_rebuild()

__all__ = [
    "MAX_CONFIG_BYTES",
    "MAX_INT_CHARS",
    "MAX_YAML_DEPTH",
    "MAX_YAML_NODES",
    "SUITE_ENTRIES",
    "TOP",
    "VARIANT_NAME_MAX",
    "AdaptationSpec",
    "ComSpec",
    "Config",
    "EffectorSpec",
    "ExecutionSpec",
    "FeetSpec",
    "FieldsSpec",
    "FocalSpec",
    "GazeSpec",
    "IntegratorSpec",
    "ObstacleFieldSpec",
    "ObstacleSpec",
    "OrientationSpec",
    "PoseSpec",
    "RobotSpec",
    "RomSpec",
    "RunSpec",
    "SegmentSpec",
    "SelfCollisionSpec",
    "SupportSpec",
    "SweepSpec",
    "TaskSpec",
    "UserFieldSpec",
    "VariantSpec",
    "apply_overrides",
    "check_length",
    "deep_merge",
    "from_dict",
    "load_config",
    "parse_override",
    "read_yaml",
    "variant_name_problem",
]
