"""From a validated config to the engine's objects: robot, fields, compliance, integrator.

This is the only place where YAML meets the engine. Every engine error raised while building is
re-raised with the config file and the key it comes from. Nothing here is robot-specific: a humanoid
and the planar body go through the same code.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .compliance import compliance_vector
from .composer import Composer
from .config import Config, RunSpec
from .errors import ConfigError, MeshPathError, ModelError, PmpError, suggestion
from .fields import ComField, FocalField, FootAnchorField, RomField
from .fields.base import Field
from .grid import DEFAULT_RECORD_DT
from .integrator import Integrator
from .limits import JointRanges, joint_ranges
from .loading import load_robot, robot_source_key
from .moving_target import Segment
from .robot import Robot
from .support import Support

if TYPE_CHECKING:
    from .fields.distance import DistanceField


@dataclass
class Scenario:
    """A task ready to plan.

    Attributes:
        name: Run name.
        config: The config it came from.
        robot: The robot, load included.
        composer: Fields and compliance (``Cvec`` of the config).
        duration: Movement time T [s].
        settle: Extra time after T [s].
        tolerance: Reach tolerance [m].
        integrator: Method and step.
        record_dt: Sample spacing [s].
        ranges: Ranges of the limited actuated joints.
        feet: Frames held on the ground (floating base), possibly empty.
        surfaces: Contact surfaces of the held feet (floating base), or of the root link standing
            on the ground (fixed base with ``support``), with their wrench cones.
        friction: Coulomb friction coefficient of the ground (``support.friction``).
        support: The support (None without a CoM field), known after the first plan for feet.
        notes: What was adjusted while building.
        compliance: The config's compliance (nv,), the one the start posture is relaxed with.
        obstacles: The config's obstacles (``obstacles:``), possibly none.
        relax: Relax the start posture before the Go signal (``task.relax``); False starts the
            plan exactly at the configured posture.
    """

    name: str
    config: Config
    robot: Robot
    composer: Composer
    duration: float
    settle: float
    tolerance: float
    integrator: Integrator
    record_dt: float
    ranges: JointRanges
    feet: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    compliance: np.ndarray | None = None
    surfaces: tuple = ()
    friction: float = 0.7
    obstacles: list = field(default_factory=list)
    relax: bool = True

    @property
    def support(self) -> Support | None:
        """The CoM field's support region (None without one)."""
        for f in self.composer.fields:
            if isinstance(f, ComField):
                return f.support
        return None

    @property
    def focal(self) -> FocalField:
        """The focal field (with ``task.effectors``: the first effector's)."""
        return next(f for f in self.composer.fields if isinstance(f, FocalField))

    @property
    def focals(self) -> list[FocalField]:
        """Every focal field, one per effector, in the config's order."""
        return [f for f in self.composer.fields if isinstance(f, FocalField)]

    @property
    def per_effector(self) -> bool:
        """Whether the task uses ``task.effectors`` or a sequence (metrics then per effector)."""
        task = self.config.spec.task
        return task.effectors is not None or task.sequence is not None


def _context(config: Config, key: str):
    """Attach the config file and a key to engine errors raised in a block.

    A mesh error (geometry is built on first use, e.g. by the sole outlines) is the model's.
    """

    class _Ctx:
        def __enter__(self):
            return self

        def __exit__(self, kind, exc, tb):
            if isinstance(exc, MeshPathError):
                exc.at(key=robot_source_key(config))
            if isinstance(exc, PmpError):
                exc.at(key=key, file=config.file_label)
            return False

    return _Ctx()


def build_scenario(config: Config, robot: Robot | None = None) -> Scenario:
    """Build the scenario of a config (a single run, not its variants).

    Args:
        config: The validated config.
        robot: A robot already loaded for this config's ``robot:`` section (reused by variants).

    Raises:
        PmpError: naming the file and key.
    """
    spec: RunSpec = config.spec
    if spec.variants:
        raise ConfigError(
            "has variants: build each with config.variant(name)",
            key="variants",
            file=config.file_label,
        )
    base = robot if robot is not None else load_robot(config)
    notes = list(base.notes)
    with _context(config, "task.load"):
        robot = base.with_load(spec.task.load)
    task = spec.task
    fs = spec.fields
    fields: list[Field] = _effector_fields(config, robot)
    if task.gaze is not None:
        fields.append(_gaze_field(config, robot, [f for f in fields if isinstance(f, FocalField)]))
    feet: list[str] = []
    surfaces: tuple = ()
    sup = spec.support
    if sup is not None:
        feet = list(sup.feet)
        for i, foot in enumerate(feet):
            with _context(config, f"support.feet[{i}]"):
                robot.frame_id(foot)
    if fs.rom.enabled:
        with _context(config, "fields.rom.lookahead"):
            lookahead = wall_lookahead(fs.rom.lookahead, robot, feet)
        with _context(config, "robot.locked_joints"):
            fields.append(
                RomField(robot, gain=fs.rom.gain, sharpness=fs.rom.sharpness, lookahead=lookahead)
            )
    if sup is not None:
        if sup.com_frame is not None:
            with _context(config, "support.com_frame"):
                robot.frame_id(sup.com_frame)
        outlines = _outlines(config, robot, feet) if feet else {}
        with _context(config, "support"):
            support = _support(config, robot, feet, outlines)
            surfaces = _surfaces(robot, feet, outlines, sup.friction)
        with _context(config, "fields.com.lookahead"):
            lookahead = wall_lookahead(fs.com.lookahead, robot, feet)
        with _context(config, "fields.com"):
            fields.append(
                ComField(
                    robot,
                    support,
                    gain=fs.com.gain,
                    sharpness=fs.com.sharpness,
                    frame=sup.com_frame,
                    lookahead=lookahead,
                )
            )
        if feet and robot.floating_base:
            with _context(config, "fields.feet"):
                fields.append(
                    FootAnchorField(
                        robot,
                        feet,
                        stiffness=fs.feet.stiffness,
                        rotational_stiffness=fs.feet.rotational_stiffness,
                    )
                )
    obstacles = _geometry_fields(config, robot, fields, notes)
    if robot.floating_base and not (sup and sup.feet):
        notes.append("floating base without support.feet: nothing holds the robot on the ground")
    _check_compliance(config, robot)
    with _context(config, "compliance"):
        comp = compliance_vector(robot, spec.compliance, base=spec.base_compliance)
    with _context(config, "integrator"):
        integrator = Integrator(spec.integrator.method, spec.integrator.dt)  # type: ignore[arg-type]  # None: the method's default
    record_dt = spec.integrator.record_dt or max(integrator.dt, DEFAULT_RECORD_DT)
    if spec.adaptation is not None:
        _check_adaptation_length(config, robot, integrator)
    with _context(config, "robot"):
        ranges = joint_ranges(robot)
    composer = Composer(robot, fields, comp)
    return Scenario(
        compliance=comp.copy(),
        name=config.name,
        config=config,
        robot=robot,
        composer=composer,
        duration=task.motion_duration(),
        settle=task.settle,
        tolerance=task.tolerance,
        integrator=integrator,
        record_dt=record_dt,
        ranges=ranges,
        feet=feet,
        notes=notes,
        surfaces=surfaces,
        friction=sup.friction if sup is not None else 0.7,
        obstacles=obstacles,
        relax=task.relax,
    )


def _checked_vector(config: Config, robot: Robot, value, key: str) -> np.ndarray | None:
    """A target or offset of the config as an array, one value per task axis (naming ``key``)."""
    if value is None:
        return None
    k = len(robot.task_axes)
    if len(value) != k:
        raise ConfigError(
            f"needs {k} values (one per task axis {''.join(config.spec.robot.task_axes)}), "
            f"got {len(value)}",
            key=key,
            file=config.file_label,
        )
    return np.array(value, dtype=float)


def _segments(config: Config, robot: Robot, sequence, key: str) -> list[Segment]:
    """The segments of a ``sequence`` key (``task.sequence`` or ``task.effectors[i].sequence``)."""
    return [
        Segment(
            seg.duration,
            goal=_checked_vector(config, robot, seg.target, f"{key}[{i}].target"),
            offset=_checked_vector(config, robot, seg.offset, f"{key}[{i}].offset"),
            hold=seg.hold,
        )
        for i, seg in enumerate(sequence)
    ]


def _effector_fields(config: Config, robot: Robot) -> list[Field]:
    """The focal fields (one per effector) and their orientation fields.

    The single-effector form (``task.offset|target|sequence`` on ``robot.end_effector``) is one
    focal field named ``focal``; ``task.effectors`` gives one named ``focal:<frame>`` per entry,
    with its own duration (default ``task.duration``), weight (scaling ``fields.focal``'s stiffness
    and max force) and orientation (``orientation:<frame>``).
    """
    from .fields.orientation import OrientationField

    task, focal = config.spec.task, config.spec.fields.focal
    fields: list[Field] = []
    if task.effectors is None:
        goal = _checked_vector(config, robot, task.target, "task.target")
        offset = _checked_vector(config, robot, task.offset, "task.offset")
        segments = None
        if task.sequence is not None:
            segments = _segments(config, robot, task.sequence, "task.sequence")
        with _context(config, "fields.focal"):
            fields.append(
                FocalField(
                    robot,
                    None if segments else task.duration,
                    goal=goal,
                    offset=offset,
                    segments=segments,
                    stiffness=focal.stiffness,
                    max_force=focal.max_force,
                )
            )
        if task.orientation is not None and task.orientation.rpy_deg is not None:
            with _context(config, "task.orientation"):
                fields.append(
                    OrientationField(
                        robot,
                        task.motion_duration(),
                        rpy_deg=task.orientation.rpy_deg,
                        relative=task.orientation.relative,
                        stiffness=task.orientation.stiffness,
                    )
                )
        return fields
    orientations: list[Field] = []
    for i, eff in enumerate(task.effectors):
        key = f"task.effectors[{i}]"
        with _context(config, f"{key}.frame"):
            robot.frame_id(eff.frame)
        segments = None
        if eff.sequence is not None:
            segments = _segments(config, robot, eff.sequence, f"{key}.sequence")
        duration = eff.duration if eff.duration is not None else task.duration
        with _context(config, "fields.focal"):
            effector = FocalField(
                robot,
                None if segments else duration,
                goal=_checked_vector(config, robot, eff.target, f"{key}.target"),
                offset=_checked_vector(config, robot, eff.offset, f"{key}.offset"),
                segments=segments,
                stiffness=eff.weight * focal.stiffness,
                max_force=None if focal.max_force is None else eff.weight * focal.max_force,
                frame=eff.frame,
                name=f"focal:{eff.frame}",
            )
        fields.append(effector)
        if eff.orientation is not None and eff.orientation.rpy_deg is not None:
            with _context(config, f"{key}.orientation"):
                orientations.append(
                    OrientationField(
                        robot,
                        effector.duration,
                        rpy_deg=eff.orientation.rpy_deg,
                        relative=eff.orientation.relative,
                        stiffness=eff.orientation.stiffness,
                        frame=eff.frame,
                        name=f"orientation:{eff.frame}",
                    )
                )
    return fields + orientations


def _gaze_field(config: Config, robot: Robot, focals: list[FocalField]) -> Field:
    """``task.gaze``: look at a world point or at an effector's moving target."""
    from .fields.gaze import GazeField, neck_joints

    gaze = config.spec.task.gaze
    assert gaze is not None  # called for a task with a gaze
    with _context(config, "task.gaze.frame"):
        robot.frame_id(gaze.frame)
    point, follow = None, None
    if isinstance(gaze.target, str):
        frames = [f.frame for f in focals]
        if gaze.target == "effector":
            follow = focals[0]
        elif gaze.target in frames and config.spec.task.effectors is not None:
            follow = focals[frames.index(gaze.target)]
        else:
            listed = ", ".join(repr(f) for f in frames) if config.spec.task.effectors else ""
            raise ConfigError(
                "must be 'effector', [x, y, z] [m]"
                + (f" or an effector's frame ({listed})" if listed else "")
                + f", got {gaze.target!r}{suggestion(gaze.target, ['effector', *frames])}",
                key="task.gaze.target",
                file=config.file_label,
            )
    else:
        point = np.array(gaze.target, dtype=float)
    joints: list[str] | None
    if gaze.joints == "neck":
        others = [f.frame for f in focals] + list(
            config.spec.support.feet if config.spec.support else []
        )
        joints = neck_joints(robot, gaze.frame, others)
        if not joints:
            raise ConfigError(
                f"no actuated joint turns {gaze.frame!r} without moving an effector or a foot "
                "(is the neck in robot.locked_joints?); list the joints instead",
                key="task.gaze.joints",
                file=config.file_label,
            )
    elif gaze.joints == "all":
        joints = None
    else:
        joints = gaze.joints
        for i, name in enumerate(joints):
            with _context(config, f"task.gaze.joints[{i}]"):
                robot.joint_id(name)
    with _context(config, "task.gaze.joints" if isinstance(gaze.joints, list) else "task.gaze"):
        return GazeField(
            robot,
            frame=gaze.frame,
            axis=gaze.axis,
            point=point,
            follow=follow,
            stiffness=gaze.stiffness,
            joints=joints,
        )


def _geometry_fields(config: Config, robot: Robot, fields: list[Field], notes: list[str]) -> list:
    """Add the self-collision and obstacle fields a config asks for; returns the obstacles.

    Each is started on the start posture here, so that the pairs it ignores (in contact from the
    start) become notes; planning from the same posture reuses that start.
    """
    from .obstacles import obstacles_of
    from .state import RobotState

    fs = config.spec.fields
    obstacles = obstacles_of(config)
    added: list[DistanceField] = []
    if fs.self_collision is not None:
        from .fields.self_collision import SelfCollisionField

        spec = fs.self_collision
        with _context(config, "fields.self_collision"):
            added.append(
                SelfCollisionField(
                    robot, distance=spec.distance, gain=spec.gain, enabled=spec.enabled
                )
            )
    if obstacles:
        from .fields.obstacles import ObstacleField

        with _context(config, "obstacles"):
            added.append(
                ObstacleField(
                    robot, obstacles, distance=fs.obstacles.distance, gain=fs.obstacles.gain
                )
            )
    if not added:
        return obstacles
    state = RobotState(robot, with_com=False)
    pull = fs.focal.max_force
    for f in added:
        f.start(state, 0.0)
        if f.ignored:
            shown = ", ".join(f"{a}/{b}" for a, b in f.ignored[:6])
            more = f" and {len(f.ignored) - 6} more" if len(f.ignored) > 6 else ""
            notes.append(
                f"{f.name}: {len(f.ignored)} pairs already in contact in the start posture are "
                f"ignored: {shown}{more}"
            )
        if f.enabled and (pull is None or pull >= f.gain):
            notes.append(
                f"{f.name}: its gain ({f.gain:g} N at contact) does not exceed the focal pull "
                f"(fields.focal.max_force: {pull}): the target can pull the robot into contact"
            )
    fields.extend(added)
    return obstacles


def _check_adaptation_length(config: Config, robot: Robot, integrator: Integrator) -> None:
    """Refuse an adaptation whose plans add up to more than ``config.max_steps`` steps."""
    from .budget import check_run, plan_steps
    from .runner import ADAPTATION_DT_FACTOR

    spec = config.spec
    ada = spec.adaptation
    assert ada is not None  # called for a config with an adaptation
    inner_dt = ada.dt or (
        ADAPTATION_DT_FACTOR * integrator.dt if integrator.method == "implicit" else integrator.dt
    )
    task = spec.task
    groups = len(ada.groups) if ada.groups else len(robot.actuated_joint_ids)
    with _context(config, "adaptation.steps"):
        check_run(
            plan_steps(task.motion_duration(), task.settle, integrator.dt),
            plan_steps(task.motion_duration(), task.settle, inner_dt, relax=False),
            ada.steps,
            groups,
            ada.gradient,
            max_steps=config.max_steps,
        )


def wall_lookahead(value: float | str | None, robot: Robot, feet: list[str]) -> float:
    """The lookahead [s] of a wall field (``fields.com.lookahead``, ``fields.rom.lookahead``).

    A number is used as given. ``auto`` is the capture-point time ``sqrt(h / g)``, with ``h`` the
    start posture's CoM height above the held feet (their mean; above the world origin without
    feet: the planar body's ankle). Unset is ``auto`` for a robot held by its feet (a humanoid,
    whose dynamic balance this keeps) and 0 otherwise: the paper's planar body, fixed at the ankle,
    keeps the paper's walls.
    """
    if value is None:
        value = "auto" if feet and robot.floating_base else 0.0
    if value != "auto":
        return float(value)
    from .fields.com import capture_time
    from .state import RobotState

    state = RobotState(robot)
    gravity = np.asarray(robot.model.gravity.linear, dtype=float)
    g = float(np.linalg.norm(gravity))
    up = -gravity / g
    ground = np.zeros(3)
    if feet:
        ground = np.mean([state.view_translation(robot.frame_id(f)) for f in feet], axis=0)
    return capture_time(float((state.view_com() - ground) @ up), g)


def _check_compliance(config: Config, robot: Robot) -> None:
    """Names and size of ``compliance`` against the robot's actuated joints, naming the key."""
    cvec = config.spec.compliance
    label = config.file_label
    if isinstance(cvec, dict):
        names = robot.actuated_joint_names
        for name in cvec:
            if name not in names:
                raise ConfigError(
                    f"unknown actuated joint {name!r}{suggestion(name, names)}",
                    key=f"compliance.{name}",
                    file=label,
                )
    elif cvec is not None and len(cvec) != robot.n_actuated:
        dofs = robot.actuated_dof_names
        shown = ", ".join(dofs[:8]) + (", ..." if len(dofs) > 8 else "")
        raise ConfigError(
            f"needs {robot.n_actuated} values, one per actuated dof ({shown}), got {len(cvec)}",
            key="compliance",
            file=label,
        )


AUTO_MARGIN_SHARE = 0.2
"""``support.margin: auto`` insets the CoM walls by this share of the support's smallest width."""


def support_margin(value: float | str | None, robot: Robot, feet: list[str], width: float) -> float:
    """The CoM walls' inset [m] (``support.margin``) for a support of smallest width ``width``.

    A number is used as given. ``auto`` is :data:`AUTO_MARGIN_SHARE` of the width: room for the
    centre of pressure, which the ground needs beyond the capture point the walls hold (the limbs'
    and trunk's angular momentum, and the capture point's own return when the task brakes the
    body; see ``docs/method.md``, *Room for the centre of pressure*). Unset is ``auto`` for a robot
    held by its feet (whose dynamic balance this keeps) and 0 otherwise: the paper's planar body
    keeps the paper's support.
    """
    if value is None:
        value = "auto" if feet and robot.floating_base else 0.0
    if value == "auto":
        return AUTO_MARGIN_SHARE * float(width)
    return float(value)


def _support(config: Config, robot: Robot, feet: list[str], outlines: dict):
    """The support region: an interval (planar) or the feet's polygon (built at the start)."""
    sup = config.spec.support
    assert sup is not None  # called for a config with a support
    label = config.file_label
    if sup.com_interval is not None:
        axis = robot.task_axes[0]
        lo, hi = sup.com_interval
        margin = support_margin(sup.margin, robot, feet, hi - lo)
        if lo + margin >= hi - margin:
            raise ConfigError(
                f"{margin:g} m on both sides of com_interval [{lo:g}, {hi:g}] "
                "leaves no support; use a margin below half the interval",
                key="support.margin",
                file=label,
            )
        return Support.interval(axis, lo + margin, hi - margin)
    if not feet:
        raise ConfigError(
            "needs com_interval (planar) or feet (support polygon)", key="support", file=label
        )
    from .soles import support_polygon

    def polygon(state):
        poly = support_polygon(state, feet, outlines)
        try:
            return poly.inset(support_margin(sup.margin, robot, feet, poly.width))
        except ModelError as exc:
            raise ConfigError(exc.message, key="support.margin", file=label) from None

    return polygon


def _outlines(config: Config, robot: Robot, feet: list[str]) -> dict[str, np.ndarray]:
    """Each foot's sole outline in its frame: ``support.foot_polygon`` or its collision geometry."""
    from .soles import sole_outline
    from .state import RobotState

    sup = config.spec.support
    assert sup is not None  # called for a config with feet
    start = RobotState(robot)
    outlines = {}
    for i, foot in enumerate(feet):
        if sup.foot_polygon is not None:
            outlines[foot] = np.array(sup.foot_polygon, dtype=float)
        else:
            with _context(config, f"support.feet[{i}]"):
                outlines[foot] = sole_outline(robot, foot, start)
    return outlines


def _surfaces(robot: Robot, feet: list[str], outlines: dict, friction: float) -> tuple:
    """Contact surfaces: the held feet (floating base), or the root link resting on the ground.

    A fixed-base robot with a support stands on its root link (the paper body's foot): its sole,
    when it has collision geometry, gives the ground plane and the cone of the single contact.
    """
    from .contact import contact_surface
    from .errors import ModelError

    if robot.floating_base:
        return tuple(contact_surface(robot, f, outlines[f], friction) for f in feet)
    root = root_frame(robot)
    if root is None:
        return ()
    from .soles import sole_outline

    try:
        outline = sole_outline(robot, root)
    except ModelError:  # no geometry on the root link: the ground is z = 0 under it
        return ()
    return (contact_surface(robot, root, outline, friction),)


def root_frame(robot: Robot) -> str | None:
    """The body frame of a fixed-base robot's root link (on the world joint), or None."""
    for frame in robot.model.frames:
        if frame.parentJoint == 0 and frame.type == pin.FrameType.BODY:
            return frame.name
    return None
