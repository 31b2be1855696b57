"""YAML task files: schema, validation and clear errors (the run contract).

A config is read with PyYAML's safe loader only (libyaml's ``CSafeLoader`` when installed), merged
with ``--set`` overrides, and validated by pydantic models with ``extra="forbid"``. Every problem becomes a :class:`~pmp_pin.errors.ConfigError`
naming the file, the dotted key path, what is wrong and the bad value (and close names for unknown
keys). Paths inside a config (``robot.urdf``, ``robot.srdf``, ``robot.package_dirs``,
``robot.allow_mesh_paths``, ``obstacles[i].mesh``) are relative to the config file. See ``docs/config.md`` for every key and its default.
"""

from __future__ import annotations

import copy
import math
import re
import sys
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from .budget import MAX_STEPS, check_max_steps
from .errors import ConfigError, LimitError, suggestion
from .fields.registry import (  # noqa: F401  (the fields' sections, re-exported)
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


# ---------------------------------------------------------------------- loading
@dataclass
class Config:
    """A validated config.

    Attributes:
        spec: The validated content.
        raw: The content as plain data (overrides applied), as written to ``config.yaml``.
        path: The file it came from (None for a config built in code).
        base_dir: Directory that relative paths are resolved against.
        max_steps: Integration steps the run may take in all (:data:`pmp_pin.budget.MAX_STEPS`;
            ``--max-steps`` raises it); not part of the file.
    """

    spec: RunSpec
    raw: dict
    path: Path | None = None
    base_dir: Path = field(default_factory=Path.cwd)
    max_steps: int = MAX_STEPS

    @property
    def name(self) -> str:
        """The run's name: ``name:`` or the file's stem."""
        if self.spec.name:
            return self.spec.name
        return self.path.stem if self.path is not None else "run"

    @property
    def file_label(self) -> str:
        """How error messages name this config."""
        return str(self.path) if self.path is not None else "<config>"

    def resolve(self, value: str) -> Path:
        """A path of the config, relative to its folder."""
        path = Path(value).expanduser()
        return path if path.is_absolute() else (self.base_dir / path).resolve()

    @property
    def variant_names(self) -> list[str]:
        """Names of the variants (empty for a single run)."""
        return [v.name for v in self.spec.variants or []]

    def variant(self, name: str) -> Config:
        """The config of one variant: the base merged with the variant's overrides."""
        names = self.variant_names
        if name not in names:
            raise ConfigError(
                f"no variant {name!r}{suggestion(str(name), names)}",
                key="variants",
                file=self.file_label,
            )
        index = names.index(name)
        overrides = dict(self.raw["variants"][index])
        overrides.pop("name")
        base = {k: v for k, v in self.raw.items() if k != "variants"}
        merged = deep_merge(base, overrides)
        merged["name"] = f"{self.name}_{name}" if "name" not in overrides else merged["name"]
        return from_dict(
            merged,
            path=self.path,
            base_dir=self.base_dir,
            prefix=f"variants[{index}]",
            max_steps=self.max_steps,
        )

    def resolved(self) -> dict:
        """The config's data with every default filled in and file paths made absolute.

        This is what a run folder's ``config.yaml`` holds: loading it from anywhere reproduces the
        run (``robot.urdf``, ``robot.srdf``, ``robot.package_dirs`` and ``robot.allow_mesh_paths``
        no longer depend on the original file's folder).
        """
        data = self.spec.model_dump(mode="json", exclude_none=False)
        robot = data["robot"]
        for key in ("urdf", "srdf"):
            if robot.get(key):
                robot[key] = str(self.resolve(robot[key]))
        for key in ("package_dirs", "allow_mesh_paths"):
            robot[key] = [str(self.resolve(d)) for d in robot.get(key, [])]
        for obstacle in data.get("obstacles") or []:
            if obstacle.get("mesh"):  # absolute, and readable from the run folder's copy too
                obstacle["mesh"] = str(self.resolve(obstacle["mesh"]))
                if obstacle["mesh"] not in robot["allow_mesh_paths"]:
                    robot["allow_mesh_paths"].append(obstacle["mesh"])
        if self.spec.variants:
            data["variants"] = copy.deepcopy(self.raw["variants"])
        if self.spec.sweep is None:
            data.pop("sweep", None)
        else:
            data["sweep"] = copy.deepcopy(self.raw["sweep"])
        return data

    def dump(self) -> str:
        """The resolved config as YAML (what ``config.yaml`` of a run holds)."""
        return yaml.safe_dump(self.resolved(), sort_keys=False, default_flow_style=None)


def deep_merge(base: dict, overrides: dict) -> dict:
    """``base`` with ``overrides`` merged in (mappings recursively, everything else replaced)."""
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def parse_override(text: str) -> tuple[list[str], Any]:
    """Parse ``key.path=value`` (the value is YAML: numbers, lists, mappings work).

    Raises:
        ConfigError: when there is no ``=`` or the key path is empty.
    """
    if "=" not in text:
        raise ConfigError(f"needs key.path=value, got {text!r}", key="--set")
    key, value = text.split("=", 1)
    parts = [p for p in key.strip().split(".")]
    if not key.strip() or any(not p for p in parts):
        raise ConfigError(f"needs key.path=value, got {text!r}", key="--set")
    if len(value) > MAX_CONFIG_BYTES:
        raise LimitError(
            f"the value is longer than {MAX_CONFIG_BYTES // 1024} KiB", key=key.strip()
        )
    try:
        parsed = read_yaml(value, "--set") if value.strip() else None
    except ConfigError as exc:
        where = "" if exc.key == TOP else f" at {exc.key}"
        problem = exc.message
        for prefix in ("YAML syntax error: ", "YAML error: "):
            if problem.startswith(prefix):
                problem = f"is not valid YAML ({problem[len(prefix) :]}{where})"
                break
        else:
            problem = f"is refused{where}: {problem}"
        raise type(exc)(f"value {_show(value)} {problem}", key=key.strip()) from None
    return parts, parsed


def apply_overrides(raw: dict, overrides: list[str]) -> dict:
    """Apply ``--set`` overrides to raw config data."""
    out = copy.deepcopy(raw)
    for text in overrides:
        parts, value = parse_override(text)
        node = out
        for i, part in enumerate(parts[:-1]):
            if part not in node or node[part] is None:
                node[part] = {}
            if not isinstance(node[part], dict):
                raise ConfigError(
                    f"cannot set {'.'.join(parts)}: {'.'.join(parts[: i + 1])} is not a mapping",
                    key=".".join(parts),
                )
            node = node[part]
        node[parts[-1]] = value
    return out


def load_config(
    path: str | Path,
    overrides: list[str] | tuple[str, ...] = (),
    *,
    max_steps: int = MAX_STEPS,
) -> Config:
    """Read and validate a config file.

    Args:
        path: The YAML file.
        overrides: ``key.path=value`` strings applied before validation.
        max_steps: Integration steps a run may take in all (``pmp-pin --max-steps``); a config
            estimated above it is refused (see :mod:`pmp_pin.budget`).

    Returns:
        The validated config (each variant is validated too).

    Raises:
        ConfigError: naming the file and key for any problem (:class:`LimitError` for a file or
            a run beyond a limit).
    """
    max_steps = check_max_steps(max_steps)
    if isinstance(overrides, str):  # one override given as a string, not a list of them
        overrides = [overrides]
    if not isinstance(overrides, list | tuple) or not all(isinstance(o, str) for o in overrides):
        raise ConfigError(
            f"overrides must be a list of 'key.path=value' strings, got {overrides!r}"
        )
    if not isinstance(path, str | PathLike):
        raise ConfigError(f"the config path must be a file path, got {path!r}")
    path = Path(path)
    label = str(path)
    if not path.is_file():
        raise ConfigError(
            "config file not found" if not path.exists() else "not a file", file=label
        )
    try:
        with path.open("rb") as stream:
            data = stream.read(MAX_CONFIG_BYTES + 1)
        if len(data) > MAX_CONFIG_BYTES:
            raise LimitError(
                f"the file is larger than {MAX_CONFIG_BYTES // 1024} KiB: not a task config",
                key=TOP,
                file=label,
            )
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read: {exc}", file=label) from exc
    raw = read_yaml(text, label)
    if raw is None:
        raise ConfigError("the file is empty (no keys)", key=TOP, file=label)
    if not isinstance(raw, dict):
        raise ConfigError(
            f"the file must hold a mapping of keys (robot:, task:, ...), got {_kind(raw)}",
            key=TOP,
            file=label,
        )
    try:
        raw = apply_overrides(raw, list(overrides))
    except ConfigError as exc:
        raise exc.at(file=label) from None
    config = from_dict(raw, path=path, base_dir=path.resolve().parent, max_steps=max_steps)
    for name in config.variant_names:
        config.variant(name)  # validate every variant up front
    return config


def from_dict(
    raw: dict,
    *,
    path: Path | None = None,
    base_dir: Path | None = None,
    prefix: str = "",
    max_steps: int = MAX_STEPS,
) -> Config:
    """Validate config data given as a mapping.

    Args:
        raw: The data.
        path: The file it came from (for messages).
        base_dir: Directory for relative paths (default: the file's folder or the cwd).
        prefix: Key path prefix for messages (a variant's ``variants[i]``).
        max_steps: Integration steps a run may take in all (see :func:`load_config`).

    Raises:
        ConfigError: naming the key for any problem.
    """
    max_steps = check_max_steps(max_steps)
    label = str(path) if path is not None else "<config>"
    if not isinstance(raw, dict):
        raise ConfigError(
            f"the config must be a mapping of keys (robot:, task:, ...), got {_kind(raw)}",
            key=_key(prefix, ()),
            file=label,
        )
    _check_numbers(raw, label, prefix)
    try:
        spec = RunSpec.model_validate(raw)
    except ValidationError as exc:
        raise _translate(exc, raw, label, prefix) from None
    if not spec.variants:  # a suite's base is only the template of its variants
        try:
            check_length(spec, max_steps)
        except ConfigError as exc:
            if prefix and exc.key:
                exc.key = f"{prefix}.{exc.key}"
            raise exc.at(file=label) from None
    base = base_dir or (path.resolve().parent if path is not None else Path.cwd())
    return Config(spec=spec, raw=copy.deepcopy(raw), path=path, base_dir=base, max_steps=max_steps)


def check_length(spec: RunSpec, max_steps: int = MAX_STEPS) -> int:
    """Refuse a config whose plan takes too many steps or samples (see :mod:`pmp_pin.budget`).

    Returns:
        The estimated integration steps of one plan.

    Raises:
        LimitError: naming ``task.duration``, ``task.settle``, ``integrator.dt`` or
            ``integrator.record_dt``.
    """
    from .budget import PLAN_KEYS, check_plan
    from .grid import DEFAULT_DT, DEFAULT_RECORD_DT

    task, integ = spec.task, spec.integrator
    dt = integ.dt or DEFAULT_DT[integ.method]
    return check_plan(
        task.motion_duration(),
        task.settle,
        dt,
        integ.record_dt or max(dt, DEFAULT_RECORD_DT),
        default_dt=DEFAULT_DT[integ.method],
        default_record_dt=DEFAULT_RECORD_DT,
        max_steps=max_steps,
        keys={**PLAN_KEYS, "duration": _duration_key(task)},
    )


def _duration_key(task: TaskSpec) -> str:
    """The key that sets a task's length: ``task.duration``, or the sequence / effectors."""
    if task.effectors is not None:
        durations = [_move_duration(e, task.duration) for e in task.effectors]
        i = durations.index(max(durations))
        eff = task.effectors[i]
        if eff.sequence is not None:
            return f"task.effectors[{i}].sequence"
        return f"task.effectors[{i}].duration" if eff.duration is not None else "task.duration"
    return "task.sequence" if task.sequence is not None else "task.duration"


# ---------------------------------------------------------------------- YAML
TOP = "<top>"
"""Key path of the whole document in messages (an empty file, a list instead of a mapping...)."""


MAX_CONFIG_BYTES = 256 * 1024
"""[bytes] largest config file read (the repository's largest is under 3 kB)."""
MAX_YAML_DEPTH = 100
"""Deepest nesting of mappings and lists, aliases expanded (a config needs 4)."""
MAX_YAML_NODES = 20_000
"""Most values (scalars, mappings, lists) a config may hold once its aliases are expanded."""
MAX_INT_CHARS = 400
"""Longest integer literal read; an integer must also lie within the float range (~1.8e308)."""


def read_yaml(text: str, label: str) -> Any:
    """Parse YAML safely, refusing duplicate keys and bombs, with errors naming the key path.

    ``yaml.safe_load`` keeps the last of two equal keys without a word; a config with ``task:``
    twice would silently lose the first. The text is first walked as parser events, which locates
    a syntax error inside the key path it interrupts, finds duplicate keys, and bounds what loading
    would build: nesting deeper than :data:`MAX_YAML_DEPTH`, more than :data:`MAX_YAML_NODES`
    values once aliases are expanded (an alias bomb), a recursive alias, and integer literals
    longer than :data:`MAX_INT_CHARS` are refused before anything is built. Then it is loaded.

    Raises:
        ConfigError: for a syntax error, a duplicate key or a limit, naming the key path and line.
    """
    fast = _FastLoader is not None
    if fast:
        try:
            places = _walk_events(text, label, yaml.CSafeLoader)
        except _SyntaxError:  # the pure-Python parser words syntax errors (and the tests pin them)
            fast = False
    if not fast:
        places = _walk_events(text, label, yaml.SafeLoader)
    try:
        return yaml.load(text, Loader=_FastLoader if fast else _Loader)  # safe loaders
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        key = places.get((mark.line, mark.column), TOP) if mark is not None else TOP
        raise ConfigError(f"YAML error: {_yaml_problem(exc)}", key=key, file=label) from exc


class _SyntaxError(Exception):
    """libyaml refused the text: the pure-Python parser walks it again for the message."""


class _ValueErrors:
    """A safe loader whose value errors (``2001-13-45`` as a date) are YAML errors."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, OverflowError) as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {_show(node.value)}: {exc}", node.start_mark
            ) from exc


class _Loader(_ValueErrors, yaml.SafeLoader):
    """``yaml.SafeLoader`` (pure Python)."""


_FastLoader: type | None = None
"""``yaml.CSafeLoader`` (libyaml: the same events and values, ~20 times faster), when installed."""
if getattr(yaml, "CSafeLoader", None) is not None:

    class _FastLoader(_ValueErrors, yaml.CSafeLoader):  # type: ignore[no-redef]
        """``yaml.CSafeLoader``."""


_RESOLVER = yaml.resolver.Resolver()
_INT_TAG = "tag:yaml.org,2002:int"


class _Node:
    """A mapping or sequence being parsed: its current key or index and the keys seen."""

    def __init__(self, kind: str, anchor: str | None = None, start: int = 0):
        self.kind = kind
        self.key: Any = None
        self.index = -1
        self.expect_key = True
        self.seen: dict[str, int] = {}
        self.anchor = anchor
        self.start = start
        """Values counted before this one (its size is the count at its end minus this)."""
        self.height = 1
        """Levels of nesting inside it, itself included (aliases expanded)."""


def _path_of(stack: list[_Node], inner: bool = False) -> str:
    """The key path of the parser's position; ``inner`` keeps the innermost key/index."""
    loc: list = []
    for i, node in enumerate(stack):
        keep = inner or i < len(stack) - 1  # the innermost key only while its value is parsed
        if node.kind == "map" and node.key is not None and (keep or not node.expect_key):
            loc.append(str(node.key))
        elif node.kind == "seq" and node.index >= 0 and keep:
            loc.append(node.index)
    return _key("", tuple(loc[:_PATH_PARTS])) if loc else TOP


_PATH_PARTS = 6
"""A key path in a message names at most this many levels (a 100-deep list is not spelled out)."""


def _walk_events(text: str, label: str, parser: type) -> dict[tuple[int, int], str]:
    """Check the parser events of ``text`` (see :func:`read_yaml`), parsed by ``parser``.

    Returns:
        The key path of each scalar, by its (line, column): where a value that fails to load is.

    Raises:
        ConfigError: for a syntax error (``parser`` is ``yaml.SafeLoader``), a duplicate key or
            a limit.
        _SyntaxError: for a syntax error found by another parser (libyaml).
    """
    stack: list[_Node] = []
    places: dict[tuple[int, int], str] = {}
    expanded: dict[str, tuple[int, int]] = {}  # anchor -> (values, height) once complete
    count = 0  # values so far, aliases expanded
    node_events = (
        yaml.ScalarEvent,
        yaml.AliasEvent,
        yaml.MappingStartEvent,
        yaml.SequenceStartEvent,
    )

    def refuse(message: str, event, kind: type[ConfigError] = LimitError) -> ConfigError:
        mark = event.start_mark
        return kind(
            f"{message} (line {mark.line + 1}, column {mark.column + 1})",
            key=_path_of(stack, inner=True),
            file=label,
        )

    try:
        for event in yaml.parse(text, Loader=parser):
            if isinstance(event, node_events) and stack:
                top = stack[-1]
                if top.kind == "seq":
                    top.index += 1
                elif top.expect_key:
                    top.expect_key = False
                    if isinstance(event, yaml.ScalarEvent):
                        key, line = event.value, event.start_mark.line + 1
                        top.key = key
                        if key in top.seen and key != "<<":
                            raise ConfigError(
                                f"duplicate key {key!r} (lines {top.seen[key]} and {line}): "
                                "YAML would keep only the last one",
                                key=_path_of(stack, inner=True),
                                file=label,
                            )
                        top.seen[key] = line
                        count += 1
                        continue
                else:
                    top.expect_key = True
            if isinstance(event, node_events):
                size, height = 1, 0
                if isinstance(event, yaml.AliasEvent):
                    if event.anchor in (n.anchor for n in stack):
                        raise refuse(
                            f"alias *{event.anchor} refers to a value that contains it "
                            "(a recursive structure)",
                            event,
                            ConfigError,
                        )
                    size, height = expanded.get(event.anchor, (1, 0))
                    if len(stack) + height > MAX_YAML_DEPTH:
                        raise refuse(
                            f"alias *{event.anchor} nests values more than {MAX_YAML_DEPTH} "
                            "levels deep",
                            event,
                        )
                count += size
                if count > MAX_YAML_NODES:
                    raise refuse(
                        f"the document holds more than {MAX_YAML_NODES} values"
                        + (" once its aliases are expanded" if expanded else ""),
                        event,
                    )
                if stack and height:
                    stack[-1].height = max(stack[-1].height, height + 1)
            if isinstance(event, yaml.ScalarEvent):
                places[(event.start_mark.line, event.start_mark.column)] = _path_of(
                    stack, inner=True
                )
                if event.anchor is not None:
                    expanded[event.anchor] = (1, 0)
                if len(event.value) > MAX_INT_CHARS and _is_int(event):
                    raise refuse(
                        f"an integer of {len(event.value)} characters: numbers must lie "
                        f"within the float range (about {sys.float_info.max:.1e})",
                        event,
                    )
            elif isinstance(event, yaml.MappingStartEvent | yaml.SequenceStartEvent):
                if len(stack) >= MAX_YAML_DEPTH:
                    raise refuse(
                        f"mappings and lists nest more than {MAX_YAML_DEPTH} levels deep", event
                    )
                kind = "map" if isinstance(event, yaml.MappingStartEvent) else "seq"
                stack.append(_Node(kind, event.anchor, count - 1))
            elif isinstance(event, yaml.MappingEndEvent | yaml.SequenceEndEvent):
                node = stack.pop()
                if node.anchor is not None:
                    expanded[node.anchor] = (count - node.start, node.height)
                if stack:
                    stack[-1].height = max(stack[-1].height, node.height + 1)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        if parser is not yaml.SafeLoader and "maximum nesting depth" in str(exc) and mark:
            raise LimitError(  # libyaml's own limit (1000 levels) is far beyond ours
                f"mappings and lists nest more than {MAX_YAML_DEPTH} levels deep "
                f"(line {mark.line + 1}, column {mark.column + 1})",
                key=_path_of(stack, inner=True),
                file=label,
            ) from exc
        if parser is not yaml.SafeLoader:
            raise _SyntaxError from exc
        raise ConfigError(
            f"YAML syntax error: {_yaml_problem(exc)}", key=_path_of(stack), file=label
        ) from exc
    return places


def _is_int(event: yaml.ScalarEvent) -> bool:
    """Whether a scalar event would load as an integer (plain and resolved, or tagged ``!!int``)."""
    if event.tag not in (None, "!"):
        return event.tag == _INT_TAG
    return bool(event.implicit[0]) and (
        _RESOLVER.resolve(yaml.ScalarNode, event.value, (True, False)) == _INT_TAG
    )


# ---------------------------------------------------------------------- messages
def _kind(value: Any) -> str:
    """``a list [1, 2]``: the YAML kind of a value and the value, for messages."""
    if value is None:
        return "nothing (null)"
    kinds = {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}
    kind = next((k for t, k in kinds.items() if isinstance(value, t)), None)
    if kind is None:
        kind = "a number" if isinstance(value, int | float) else f"a {type(value).__name__}"
    return f"{kind} {_show(value)}"


def _yaml_problem(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if mark is not None:
        return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"
    return problem


def _check_numbers(node: Any, label: str, prefix: str, path: tuple = ()) -> None:
    """Refuse NaN, infinities (YAML's ``.nan``/``.inf``) and integers beyond the float range.

    The walk uses its own stack (no recursion), so any nesting :func:`read_yaml` admits is fine.
    """
    todo: list[tuple[Any, tuple]] = [(node, path)]
    seen: set[int] = set()  # containers checked (aliases share them; data built in code may loop)
    while todo:
        value, loc = todo.pop()
        if isinstance(value, dict | list | tuple):
            if id(value) in seen:
                continue
            seen.add(id(value))
            if len(loc) - len(path) >= MAX_YAML_DEPTH:
                raise LimitError(
                    f"mappings and lists nest more than {MAX_YAML_DEPTH} levels deep",
                    key=_key(prefix, loc[: len(path) + _PATH_PARTS]),
                    file=label,
                )
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(
                f"must be a finite number, got {value}", key=_key(prefix, loc), file=label
            )
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _FLOAT_MAX:
            raise LimitError(
                f"the integer {_show(value)} ({len(str(abs(value)))} digits) lies beyond the "
                f"float range (about {_FLOAT_MAX:.1e})",
                key=_key(prefix, loc),
                file=label,
            )
        if isinstance(value, dict):
            todo.extend((v, (*loc, k)) for k, v in reversed(value.items()))
        elif isinstance(value, list | tuple):
            todo.extend((v, (*loc, i)) for i, v in reversed(list(enumerate(value))))


_FLOAT_MAX = sys.float_info.max


def _key(prefix: str, loc: tuple) -> str:
    parts = [prefix] if prefix else []
    for item in loc:
        if isinstance(item, int):
            if parts:
                parts[-1] += f"[{item}]"
            else:
                parts.append(f"[{item}]")
        else:
            parts.append(str(item))
    return ".".join(parts) or "<top>"


def _known_keys(loc: tuple) -> list[str]:
    model: Any = RunSpec
    for item in loc[:-1]:
        if isinstance(item, int):
            continue
        fld = getattr(model, "model_fields", {}).get(item)
        if fld is None:
            return []
        model = _model_of(fld.annotation)
        if model is None:
            return []
    return list(getattr(model, "model_fields", {}))


def _model_of(annotation) -> Any:
    import typing

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


_TYPES = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "a whole number",
    "int_parsing": "a whole number",
    "int_from_float": "a whole number",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "string_type": "a string",
    "list_type": "a list",
    "tuple_type": "a list",
    "dict_type": "a mapping (key: value)",
    "model_type": "a mapping of keys",
    "model_attributes_type": "a mapping of keys",
}
"""What a pydantic type error expected, in YAML words."""

_BOUNDS = {
    "greater_than": ">",
    "greater_than_equal": ">=",
    "less_than": "<",
    "less_than_equal": "<=",
}

_UNITS = {
    "task.duration": " s",
    "task.settle": " s",
    "task.load": " kg",
    "task.tolerance": " m",
    "task.orientation.stiffness": " N m/rad",
    "task.sequence.duration": " s",
    "task.sequence.hold": " s",
    "task.effectors.duration": " s",
    "task.effectors.orientation.stiffness": " N m/rad",
    "task.effectors.sequence.duration": " s",
    "task.effectors.sequence.hold": " s",
    "task.gaze.stiffness": " N m",
    "support.margin": " m",
    "integrator.dt": " s",
    "integrator.record_dt": " s",
    "fields.focal.stiffness": " N/m",
    "fields.focal.max_force": " N",
    "fields.com.gain": " N",
    "fields.rom.gain": " N m",
    "fields.feet.stiffness": " N/m",
    "fields.feet.rotational_stiffness": " N m/rad",
    "execution.dt": " s",
    "execution.hold": " s",
    "execution.settle": " s",
    "execution.kp": " N m/rad",
    "execution.kd": " N m s/rad",
    "execution.foot_mass": " kg",
    "execution.fall_tilt_deg": " deg",
    "fields.self_collision.distance": " m",
    "fields.self_collision.gain": " N",
    "fields.obstacles.distance": " m",
    "fields.obstacles.gain": " N",
    "obstacles.size": " m",
}
"""Units of the bounded keys, for the messages of out-of-range values."""

_SECTION_NEEDS = {
    ("robot",): "end_effector and one of urdf, example_robot_data",
    ("task",): "offset or target, and duration",
}
"""What the required sections must hold, for the message of an empty or missing one."""


def _clean_loc(loc: tuple, raw: Any, missing: bool = False) -> tuple:
    """The location of an error as keys of the data, without pydantic's union-branch labels.

    A union reports its branches as labels (``list[constrained-float]``, ``constrained-float``)
    inside the location; only the items that are keys or indices of the data are kept (and the
    last one of a ``missing`` error, which by definition is not in the data).
    """
    out = []
    node = raw
    for i, item in enumerate(loc):
        in_map = isinstance(node, dict) and item in node
        in_list = isinstance(node, list | tuple) and isinstance(item, int) and item < len(node)
        if in_map or in_list:
            node = node[item]
        elif not (missing and i == len(loc) - 1):
            continue
        out.append(item)
    return tuple(out)


def _value_at(raw: Any, loc: tuple) -> Any:
    node = raw
    for item in loc:
        node = node[item]
    return node


def _translate(exc: ValidationError, raw: dict, label: str, prefix: str) -> ConfigError:
    errors: list[dict[str, Any]] = [dict(e) for e in exc.errors(include_url=False)]
    for e in errors:
        e["clean"] = _clean_loc(e["loc"], raw, missing=e["type"] == "missing")
    # Prefer unknown keys, then the most specific error (longest location); a union reports
    # one error per branch.
    errors.sort(key=lambda e: (e["type"] != "extra_forbidden", -len(e["clean"])))
    err = errors[0]
    loc = err["clean"]
    kind = err["type"]
    value: Any = err.get("input")
    ctx = err.get("ctx") or {}
    key = _key(prefix, loc)
    if kind == "extra_forbidden":
        name = str(loc[-1])
        known = _known_keys(loc)
        hint = suggestion(name, known) if known else ""
        listing = f"; known keys: {', '.join(known)}" if known and not hint else ""
        return ConfigError(f"unknown key {name!r}{hint}{listing}", key=key, file=label)
    if kind == "missing" and loc and isinstance(loc[-1], int):  # a fixed-size list too short
        given = _value_at(raw, loc[:-1])
        count = len(given) + sum(
            1 for e in errors if e["type"] == "missing" and e["clean"][:-1] == loc[:-1]
        )
        return ConfigError(
            f"needs {count} values, got {len(given)}: {_show(given)}",
            key=_key(prefix, loc[:-1]),
            file=label,
        )
    if kind == "missing":
        needs = _SECTION_NEEDS.get(loc)
        what = f"missing required section (it needs {needs})" if needs else "missing required key"
        return ConfigError(what, key=key, file=label)
    if kind in ("too_long", "too_short"):
        length = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        word = "at most" if kind == "too_long" and "min_length" not in ctx else ""
        return ConfigError(
            f"needs {word + ' ' if word else ''}{length} values, got {len(value)}: {_show(value)}",
            key=key,
            file=label,
        )
    if kind in ("model_type", "model_attributes_type") and value is None:
        needs = _SECTION_NEEDS.get(loc)
        keys = ", ".join(_known_keys((*loc, "?")))
        return ConfigError(
            "the section is empty: it needs " + (needs if needs else f"its keys ({keys})"),
            key=key,
            file=label,
        )
    if kind in _TYPES:
        types = [_TYPES[kind]]
        for e in errors[1:]:  # the other branches of a union at the same key
            other = _TYPES.get(e["type"])
            if e["clean"] == loc and other and other not in types:
                types.append(other)
        return ConfigError(f"must be {' or '.join(types)}, got {_kind(value)}", key=key, file=label)
    if kind in _BOUNDS:
        bound = next(iter(ctx.values()))
        unit = _UNITS.get(".".join(str(x) for x in loc if not isinstance(x, int)), "")
        return ConfigError(
            f"must be {_BOUNDS[kind]} {bound:g}{unit}, got {_show(value)}", key=key, file=label
        )
    if kind == "finite_number":
        return ConfigError(f"must be a finite number, got {_show(value)}", key=key, file=label)
    if kind == "literal_error":
        options = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        hint = suggestion(str(value), options) if isinstance(value, str) else ""
        return ConfigError(
            f"must be one of {', '.join(options)}, got {_show(value)}{hint}", key=key, file=label
        )
    if kind == "invalid_key":  # a YAML key that is a number or null (the key is the input)
        parent = loc[:-1] if loc and loc[-1] == value else loc
        return ConfigError(
            f"keys must be names (strings), got {_yaml_scalar(value)}",
            key=_key(prefix, (*parent, str(value))),
            file=label,
        )
    if kind == "value_error" and isinstance(ctx.get("error"), _AtKey):
        return ConfigError(
            str(ctx["error"]), key=_key(prefix, (*loc, ctx["error"].key)), file=label
        )
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    elif msg.startswith("Assertion failed, "):
        msg = msg[len("Assertion failed, ") :]
    else:
        msg = msg[0].lower() + msg[1:]
        msg = f"{msg}, got {_show(value)}"
    return ConfigError(msg, key=key, file=label)


from .sweeps.spec import SweepSpec  # noqa: E402  (it builds on the models above)

RunSpec.model_rebuild()
