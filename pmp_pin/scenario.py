"""From a validated config to the engine's objects: robot, fields, compliance, integrator.

This is the only place where YAML meets the engine. Every engine error raised while building is
re-raised with the config file and the key it comes from. Nothing here is robot-specific: a humanoid
and the planar body go through the same code.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from .compliance import compliance_vector
from .composer import Composer
from .config import Config, RunSpec
from .errors import ConfigError, MeshPathError, PmpError, suggestion
from .fields import ComField, FocalField, FootAnchorField, RomField
from .fields.base import Field
from .integrator import Integrator
from .limits import JointRanges, joint_ranges
from .robot import Robot
from .support import Support

DEFAULT_RECORD_DT = 1.0e-2
"""[s] default sample spacing: Q_peak within 0.5 % of the 5 ms samples' on the paper and Talos
scenarios (the derivatives always come from the integration steps themselves)."""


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
        support: The support (None without a CoM field), known after the first plan for feet.
        notes: What was adjusted while building.
        compliance: The config's compliance (nv,), the one the start posture is relaxed with.
        obstacles: The config's obstacles (``obstacles:``), possibly none.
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
    obstacles: list = field(default_factory=list)

    @property
    def support(self) -> Support | None:
        """The CoM field's support region (None without one)."""
        for f in self.composer.fields:
            if isinstance(f, ComField):
                return f.support
        return None

    @property
    def focal(self) -> FocalField:
        """The focal field."""
        return next(f for f in self.composer.fields if isinstance(f, FocalField))


def robot_source_key(config: Config) -> str:
    """The key of the robot's model: ``robot.urdf`` or ``robot.example_robot_data``."""
    return "robot.urdf" if config.spec.robot.urdf is not None else "robot.example_robot_data"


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


def load_robot(config: Config) -> Robot:
    """Load the config's robot (without load), errors naming ``robot.*`` keys."""
    spec = config.spec.robot
    allowed = []
    for i, entry in enumerate(spec.allow_mesh_paths):
        path = config.resolve(entry)
        if not path.exists():
            raise ConfigError(
                f"allowed mesh path not found: {path}",
                key=f"robot.allow_mesh_paths[{i}]",
                file=config.file_label,
            )
        allowed.append(path)
    common = dict(
        posture=dict(spec.posture),
        locked_joints=list(spec.locked_joints),
        task_axes=list(spec.task_axes),
        allow_mesh_paths=allowed,
    )
    with _context(config, "robot"):
        try:
            if spec.urdf is not None:
                robot = Robot.from_urdf(
                    config.resolve(spec.urdf),
                    spec.end_effector,
                    floating_base=bool(spec.floating_base),
                    package_dirs=[config.resolve(d) for d in spec.package_dirs],
                    srdf=config.resolve(spec.srdf) if spec.srdf else None,
                    reference_posture=spec.reference_posture,
                    **common,
                )
            else:
                robot = Robot.from_example_robot_data(
                    spec.example_robot_data,
                    spec.end_effector,
                    floating_base=spec.floating_base,
                    reference_posture=spec.reference_posture,
                    **common,
                )
        except MeshPathError as exc:  # the message holds user filenames: no key guessing from it
            raise exc.at(key=robot_source_key(config)) from None
        except PmpError as exc:
            raise exc.at(key=_robot_key(exc.message, spec)) from None
    return robot


def _named(message: str) -> str | None:
    """The first quoted name of an engine message (``unknown locked joint 'nek'`` -> ``nek``)."""
    found = re.search(r"'([^']*)'", message)
    return found.group(1) if found else None


def _robot_key(message: str, spec) -> str:
    """The ``robot.*`` key an engine error while loading the robot comes from."""
    from_urdf = spec.urdf is not None
    if "no actuated joints" in message and spec.locked_joints:
        return "robot.locked_joints"
    if "unknown frame" in message:
        return "robot.end_effector"
    if "posture joint" in message or "posture of joint" in message:
        name = _named(message)
        return f"robot.posture.{name}" if name in spec.posture else "robot.posture"
    if "locked joint" in message or "lock the floating base" in message:
        name = _named(message)
        if name in spec.locked_joints:
            return f"robot.locked_joints[{spec.locked_joints.index(name)}]"
        return "robot.locked_joints"
    if "task axis" in message:
        return "robot.task_axes"
    if "example-robot-data model" in message:
        return "robot.example_robot_data"
    if "SRDF" in message or "reference posture" in message:
        return "robot.srdf" if from_urdf else "robot.reference_posture"
    return "robot.urdf" if from_urdf else "robot.example_robot_data"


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
    k = len(robot.task_axes)
    for key in ("offset", "target"):
        value = getattr(task, key)
        if value is not None and len(value) != k:
            raise ConfigError(
                f"needs {k} values (one per task axis {''.join(spec.robot.task_axes)}), "
                f"got {len(value)}",
                key=f"task.{key}",
                file=config.file_label,
            )
    fs = spec.fields
    fields: list[Field] = []
    with _context(config, "fields.focal"):
        fields.append(
            FocalField(
                robot,
                task.duration,
                goal=None if task.target is None else np.array(task.target),
                offset=None if task.offset is None else np.array(task.offset),
                stiffness=fs.focal.stiffness,
                max_force=fs.focal.max_force,
            )
        )
    if task.orientation is not None and task.orientation.rpy_deg is not None:
        from .fields.orientation import OrientationField

        with _context(config, "task.orientation"):
            fields.append(
                OrientationField(
                    robot,
                    task.duration,
                    rpy_deg=task.orientation.rpy_deg,
                    relative=task.orientation.relative,
                    stiffness=task.orientation.stiffness,
                )
            )
    feet: list[str] = []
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
        with _context(config, "support"):
            support = _support(config, robot, feet)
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
        integrator = Integrator(spec.integrator.method, spec.integrator.dt)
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
        duration=task.duration,
        settle=task.settle,
        tolerance=task.tolerance,
        integrator=integrator,
        record_dt=record_dt,
        ranges=ranges,
        feet=feet,
        notes=notes,
        obstacles=obstacles,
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
    added = []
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
    inner_dt = ada.dt or (
        ADAPTATION_DT_FACTOR * integrator.dt if integrator.method == "implicit" else integrator.dt
    )
    task = spec.task
    groups = len(ada.groups) if ada.groups else len(robot.actuated_joint_ids)
    with _context(config, "adaptation.steps"):
        check_run(
            plan_steps(task.duration, task.settle, integrator.dt),
            plan_steps(task.duration, task.settle, inner_dt, relax=False),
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


def _support(config: Config, robot: Robot, feet: list[str]):
    """The support region: an interval (planar) or the feet's polygon (built at the start)."""
    sup = config.spec.support
    label = config.file_label
    if sup.com_interval is not None:
        axis = robot.task_axes[0]
        lo, hi = sup.com_interval
        if lo + sup.margin >= hi - sup.margin:
            raise ConfigError(
                f"{sup.margin:g} m on both sides of com_interval [{lo:g}, {hi:g}] "
                "leaves no support; use a margin below half the interval",
                key="support.margin",
                file=label,
            )
        return Support.interval(axis, lo + sup.margin, hi - sup.margin)
    if not feet:
        raise ConfigError(
            "needs com_interval (planar) or feet (support polygon)", key="support", file=label
        )
    from .soles import sole_outline, support_polygon
    from .state import RobotState

    start = RobotState(robot)
    outlines = {}
    for i, foot in enumerate(feet):
        if sup.foot_polygon is not None:
            outlines[foot] = np.array(sup.foot_polygon, dtype=float)
        else:
            with _context(config, f"support.feet[{i}]"):
                outlines[foot] = sole_outline(robot, foot, start)
    margin = sup.margin

    def polygon(state):
        poly = support_polygon(state, feet, outlines)
        if margin > 0:
            shrunk = poly.vertices - margin * _vertex_normals(poly)
            return Support.polygon(shrunk, axes=poly.axes)
        return poly

    return polygon


def _vertex_normals(poly: Support) -> np.ndarray:
    """Outward directions at each polygon vertex (bisectors of the adjacent edge normals)."""
    n = poly.normals
    prev = np.roll(n, 1, axis=0)
    bis = n + prev
    cos_half = np.sqrt(np.maximum((1 + np.sum(n * prev, axis=1)) / 2, 1e-6))
    return bis / np.linalg.norm(bis, axis=1)[:, None] / cos_half[:, None]
