"""Execute a run's plans: from a scenario and a plan to a MuJoCo execution and its metrics.

:func:`execute_plan` is what ``pmp-pin run --execute`` (or ``execution:`` in a config) does for
each plan of a run: build the MuJoCo model of the scenario's robot (:mod:`.builder`), standing on
the feet the config names (a fixed base stands on its root link), and track the plan with its own
torques (:mod:`.tracker`).
"""

from __future__ import annotations

import numpy as np

from ..errors import ExecutionError, PmpError
from ..robot import Robot
from .builder import MujocoModel, build_model
from .report import execution_metrics
from .tracker import Execution, Motion, Tracking, execute

GAIN_ANGLE = 0.1
"""[rad] default PD stiffness: ``kp = tau_max / GAIN_ANGLE``, an error that alone saturates the
joint (a joint without an effort limit gets :data:`DEFAULT_KP`)."""
DEFAULT_KP = 1000.0
"""[N m/rad] default PD stiffness of a joint without an effort limit."""
DAMPING_TIME = 0.03
"""[s] default PD damping ``kd = DAMPING_TIME kp``."""


def gains(robot: Robot, kp: float | None, kd: float | None) -> tuple[np.ndarray, np.ndarray]:
    """PD gains per actuated dof [N m/rad], [N m s/rad] (``execution.kp`` / ``execution.kd``).

    Args:
        robot: The robot (its effort limits).
        kp: One stiffness for every joint, or None for the effort-scaled default.
        kd: One damping for every joint, or None for ``DAMPING_TIME * kp``.
    """
    effort = np.asarray(robot.model.effortLimit, dtype=float)[robot.actuated_v_idx]
    limited = (effort > 0) & (effort < 1e10)
    if kp is None:
        stiffness = np.where(limited, effort / GAIN_ANGLE, DEFAULT_KP)
    else:
        stiffness = np.full(robot.n_actuated, float(kp))
    damping = DAMPING_TIME * stiffness if kd is None else np.full(robot.n_actuated, float(kd))
    return stiffness, damping


def root_frame(robot: Robot) -> str:
    """The frame of a fixed base's root link (its first body frame; else the world frame)."""
    import pinocchio as pin

    for frame in robot.model.frames:
        if frame.parentJoint == 0 and frame.type == pin.FrameType.BODY:
            return frame.name
    return robot.model.frames[0].name


def foot_outlines(scenario) -> dict[str, np.ndarray]:
    """Sole outline of each foot that stands on the ground, in its frame [m].

    A floating base stands on ``support.feet``; a fixed base on its root link (Pinocchio's world
    frame), unless ``support.feet`` names frames of the root link. ``support.foot_polygon`` gives
    the outline, else it is read from the collision geometry (:func:`pmp_pin.soles.sole_outline`).

    Raises:
        ExecutionError: for a floating base without feet, or a fixed base whose feet move.
    """
    from ..soles import sole_outline

    robot = scenario.robot
    sup = scenario.config.spec.support
    feet = list(scenario.feet)
    key = "support.feet"
    if not robot.floating_base:
        if not feet:
            feet, key = [root_frame(robot)], "support"
        moving = [f for f in feet if robot.model.frames[robot.frame_id(f)].parentJoint != 0]
        if moving:
            raise ExecutionError(
                f"foot {moving[0]!r} is not on the fixed base's root link, which stands on the "
                "ground",
                key="support.feet",
            )
    elif not feet:
        raise ExecutionError(
            "a floating base needs support.feet to stand on the ground", key="support.feet"
        )
    outlines = {}
    for i, foot in enumerate(feet):
        if sup is not None and sup.foot_polygon is not None:
            outlines[foot] = np.array(sup.foot_polygon, dtype=float)
            continue
        try:
            outlines[foot] = sole_outline(robot, foot)
        except PmpError as exc:
            raise exc.at(key=f"{key}[{i}]" if key == "support.feet" else key) from None
    return outlines


def check_execution(scenario) -> None:
    """What executing the scenario's plans needs, checked before any planning.

    Raises:
        ExecutionError: for a missing engine, or feet the robot cannot stand on.
    """
    from .engine import check_engine

    check_engine(scenario.config.spec.execution.engine)
    foot_outlines(scenario)


def mujoco_model(scenario, q_start: np.ndarray) -> tuple[MujocoModel, Tracking]:
    """The MuJoCo model of a scenario's robot and the tracking settings of its config."""
    spec = scenario.config.spec.execution
    robot = scenario.robot
    sup = scenario.config.spec.support
    kp, kd = gains(robot, spec.kp, spec.kd)
    mj = build_model(
        robot,
        q_start,
        foot_outlines(scenario),
        kp=kp,
        kd=kd,
        friction=sup.friction if sup is not None else 0.7,
        dt=spec.dt,
        foot_mass=spec.foot_mass,
    )
    tracking = Tracking(
        kp=kp,
        kd=kd,
        hold=spec.hold,
        settle=spec.settle,
        fall_tilt_deg=spec.fall_tilt_deg,
        fall_com_ratio=spec.fall_com_ratio,
    )
    return mj, tracking


def standing_plan(scenario, duration: float, q: np.ndarray | None = None) -> Motion:
    """A plan that stands still at ``q`` (default: the start posture) for ``duration`` [s].

    Its torques are the plan's own inverse dynamics of a motionless posture: gravity, with the
    contact split of :func:`pmp_pin.dynamics.torque_profile` for a floating base.
    """
    from types import SimpleNamespace

    from ..dynamics import torque_profile

    robot = scenario.robot
    q = robot.q0 if q is None else np.asarray(q, dtype=float)
    t = np.array([0.0, float(duration)])
    still = SimpleNamespace(
        t=t, q=np.array([q, q]), v=np.zeros((2, robot.nv)), a=np.zeros((2, robot.nv))
    )
    torques = torque_profile(scenario.composer, still, feet=scenario.feet or None)  # type: ignore[arg-type]  # t, q, v, a of a trajectory
    return Motion(t, still.q, still.v, torques.tau, tau_hold=torques.tau[-1])


def execute_plan(scenario, plan) -> tuple[Execution, dict]:
    """Execute one plan of a scenario (``scenario.config.spec.execution`` must be set).

    Args:
        scenario: The scenario that planned it.
        plan: A :class:`pmp_pin.runner.Plan`.

    Returns:
        The execution and its ``metrics.json`` entry.
    """
    spec = scenario.config.spec.execution
    traj = plan.trajectory
    mj, tracking = mujoco_model(scenario, traj.q[0])
    static = plan.torques.tau_static
    motion = Motion(
        traj.t,
        traj.q,
        traj.v,
        plan.torques.tau,
        traj.goal,
        tau_hold=None if static is None else static[-1],
    )
    ex = execute(mj, motion, tracking)
    return ex, execution_metrics(ex, scenario.robot.task_axes, traj.goal, spec.engine)
