"""From a validated config to the engine's objects: robot, fields, compliance, integrator.

This is the only place where YAML meets the engine. Every engine error raised while building is
re-raised with the config file and the key it comes from. Nothing here is robot-specific: a humanoid
and the planar body go through the same code.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .compliance import compliance_vector
from .composer import Composer
from .config import Config, RunSpec
from .errors import ConfigError, MeshPathError, ModelError, PmpError, suggestion
from .fields.base import Field
from .fields.registry import UserFieldSpec, build_order, field_class
from .grid import DEFAULT_RECORD_DT
from .integrator import Integrator
from .limits import JointRanges, joint_ranges
from .loading import load_robot, robot_source_key
from .moving_target import Segment
from .robot import Robot
from .support import Support

if TYPE_CHECKING:
    from .fields.com import ComField
    from .fields.distance import DistanceField
    from .fields.focal import FocalField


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
        roles: The fields by role, as their builders made them: ``focal`` (one per effector, in
            the config's order) and ``com`` (the balance field, when there is a support).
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
    roles: dict[str, list[Any]] = field(default_factory=dict)

    @property
    def support(self) -> Support | None:
        """The CoM field's support region (None without one)."""
        com: list[ComField] = self.roles.get("com", [])
        return com[0].support if com else None

    @property
    def focal(self) -> FocalField:
        """The focal field (with ``task.effectors``: the first effector's)."""
        return self.focals[0]

    @property
    def focals(self) -> list[FocalField]:
        """Every focal field, one per effector, in the config's order."""
        return list(self.roles["focal"])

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
    feet: list[str] = []
    sup = spec.support
    if sup is not None:
        feet = list(sup.feet)
        for i, foot in enumerate(feet):
            with _context(config, f"support.feet[{i}]"):
                robot.frame_id(foot)
    ctx = BuildContext(config, robot, feet, notes)
    for entry in build_order():
        made = entry.build(getattr(fs, entry.key), ctx)
        ctx.fields.extend(made)
    for name, user in fs.user_fields().items():
        ctx.fields.append(_user_field(ctx, name, user))
    fields = ctx.fields
    surfaces = ctx.surfaces
    obstacles = ctx.obstacles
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
        roles={k: ctx.roles[k] for k in ("focal", "com") if k in ctx.roles},
    )


class BuildContext:
    """What a field's builder (:mod:`pmp_pin.fields.registry`) is given besides its spec.

    Attributes:
        config: The config.
        robot: The robot, load included.
        feet: The frames held on the ground (``support.feet``), checked.
        notes: The scenario's notes, which a builder may add to.
        fields: The fields built so far, in the composer's order.
        roles: Fields by role, set by their builders: ``focal`` (the effectors' focal fields) and
            ``com`` (the balance field).
    """

    def __init__(self, config: Config, robot: Robot, feet: list[str], notes: list[str]):
        self.config = config
        self.robot = robot
        self.feet = feet
        self.notes = notes
        self.fields: list[Field] = []
        self.roles: dict[str, list[Any]] = {}
        self._support: Any = None
        self._surfaces: tuple | None = None
        self._obstacles: list | None = None

    def at(self, key: str):
        """A block whose engine errors name the config file and ``key``."""
        return _context(self.config, key)

    def vector(self, value, key: str) -> np.ndarray | None:
        """A target or offset as an array, one value per task axis (naming ``key``)."""
        return _checked_vector(self.config, self.robot, value, key)

    def segments(self, sequence, key: str) -> list[Segment]:
        """The segments of a ``sequence`` key (``task.sequence``, ``task.effectors[i].sequence``)."""
        return _segments(self.config, self.robot, sequence, key)

    def lookahead(self, value: float | str | None, key: str) -> float:
        """A wall's lookahead [s] (see :func:`wall_lookahead`), naming ``key``."""
        with self.at(key):
            return wall_lookahead(value, self.robot, self.feet)

    @property
    def support(self):
        """The support region of ``support:`` (a :class:`Support`, or its function of the start).

        Built on first use, with the contact surfaces (:attr:`surfaces`).
        """
        if self._surfaces is None:
            config, robot, feet = self.config, self.robot, self.feet
            sup = config.spec.support
            if sup is None:
                raise ConfigError(
                    "needs a 'support:' section", key="support", file=config.file_label
                )
            if sup.com_frame is not None:
                with self.at("support.com_frame"):
                    robot.frame_id(sup.com_frame)
            outlines = _outlines(config, robot, feet) if feet else {}
            with self.at("support"):
                self._support = _support(config, robot, feet, outlines)
                self._surfaces = _surfaces(robot, feet, outlines, sup.friction)
        return self._support

    @property
    def surfaces(self) -> tuple:
        """The contact surfaces (see :attr:`Scenario.surfaces`); none without a support."""
        if self.config.spec.support is None:
            return ()
        self.support  # noqa: B018 - built with the support
        assert self._surfaces is not None
        return self._surfaces

    @property
    def obstacles(self) -> list:
        """The config's obstacles (``obstacles:``), read on first use."""
        if self._obstacles is None:
            from .obstacles import obstacles_of

            self._obstacles = obstacles_of(self.config)
        return self._obstacles

    def start_geometry(self, f: DistanceField) -> None:
        """Start a distance field on the start posture and note what it ignores or cannot hold.

        The pairs in contact from the start become notes; planning from the same posture reuses
        that start.
        """
        from .state import RobotState

        f.start(RobotState(self.robot, with_com=False), 0.0)
        if f.ignored:
            shown = ", ".join(f"{a}/{b}" for a, b in f.ignored[:6])
            more = f" and {len(f.ignored) - 6} more" if len(f.ignored) > 6 else ""
            self.notes.append(
                f"{f.name}: {len(f.ignored)} pairs already in contact in the start posture are "
                f"ignored: {shown}{more}"
            )
        pull = self.config.spec.fields.focal.max_force
        if f.enabled and (pull is None or pull >= f.gain):
            self.notes.append(
                f"{f.name}: its gain ({f.gain:g} N at contact) does not exceed the focal pull "
                f"(fields.focal.max_force: {pull}): the target can pull the robot into contact"
            )


def _user_field(ctx: BuildContext, name: str, user: UserFieldSpec) -> Field:
    """A user field of ``fields.<name>``: ``Class(robot, **params)`` named ``name``."""
    label = ctx.config.file_label
    try:
        cls = field_class(user.type)
    except ValueError as exc:
        raise ConfigError(str(exc), key=f"fields.{name}.type", file=label) from None
    params = user.params
    try:
        made = cls(ctx.robot, **params)
    except PmpError as exc:
        raise exc.at(key=f"fields.{name}", file=label) from None
    except Exception as exc:  # the user's constructor refused its params
        given = ", ".join(params) if params else "none"
        raise ConfigError(
            f"{user.type} refused its parameters ({given}): {type(exc).__name__}: {exc}",
            key=f"fields.{name}",
            file=label,
        ) from None
    taken = [f.name for f in ctx.fields]
    if name in taken:
        raise ConfigError(
            f"the name {name!r} is taken by a built-in field of this task ({', '.join(taken)})",
            key=f"fields.{name}",
            file=label,
        )
    made.name = name
    return made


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
