"""Plan a reach: relax the start posture, then integrate the PMP flow from the Go signal to T.

:func:`simulate` returns a :class:`Trajectory` with everything later stages need: time, q, the
integrator's own velocity and acceleration at each sample, the end-effector and its moving target,
the CoM, each field's torque, and the constraint margins.

Velocity and acceleration come from the integrator's own steps ``dq_n`` (``q_{n+1} = q_n + dq_n``):
``q_dot_n = (dq_{n-1} + dq_n) / 2 dt`` and ``q_ddot_n = (dq_n - dq_{n-1}) / dt^2``, central and
second-order accurate on the integration grid (before the Go signal the flow is the relaxed drift,
taken by the same integrator; after T one more step is taken). Evaluating ``d/dt [C tau]`` at a sample instead would amplify the
sample's tiny distance from the slow manifold by the square of the stiff rates (``(K_e J C J^T)^2 ~
1e7 s^-2``) and produce spurious torque spikes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .budget import MAX_STEPS, check_max_steps, check_plan
from .checks import number
from .composer import Composer, checked_compliance
from .errors import DivergenceError, TaskError
from .fields.base import Samples
from .grid import DEFAULT_DT, RELAX_DT, RELAX_GROWTH, RELAX_MAX_TIME, SETTLE_TIME
from .integrator import MAX_STEP_RAD, Integrator, check_step
from .kernels import largest_abs, largest_speed, record_sample
from .limits import MAX_BEYOND_WALLS as MAX_BEYOND_WALLS
from .moving_target import MovingTarget, SequenceTarget
from .robot import checked_configuration

RELAX_TORQUE_SHARE = 0.02
"""The start posture is relaxed when what its remaining drift adds to the joint torques (the inverse
dynamics of the drift's velocity and acceleration) is below this share of the start posture's largest
gravity torque: the Go signal then starts no transient a torque profile could show."""
RELAX_TORQUE_FLOOR = 1.0e-3
"""[N m] the smallest drift torque tolerance (a start posture that gravity does not load)."""


@dataclass
class Relaxation:
    """What relaxing the start posture to the fields' equilibrium changed.

    Attributes:
        steps: Relaxation steps taken.
        time_s: Relaxation time [s] (of the flow, not of the computer).
        converged: Whether the remaining drift adds less than ``tolerance_nm`` to the torques.
        speed_before: Largest joint speed ``|C tau|`` of the unrelaxed start [rad/s].
        fastest_dof: The dof that moves fastest at the unrelaxed start (None without dofs).
        speed_after: The remaining drift's largest speed, from the last steps [rad/s].
        drift_torque_nm: What the remaining drift adds to a joint torque [N m] (the inverse
            dynamics of its velocity and acceleration, gravity removed; largest joint), None when
            a single step gave no acceleration.
        tolerance_nm: The drift torque below which the start counts as relaxed [N m].
        max_joint_change_deg: Largest change of an actuated joint [deg].
        max_change_joint: The joint that changed most (None without actuated joints).
        ee_displacement_m: How far the end-effector moved [m].
        q: The relaxed configuration (reusable with ``simulate(..., relaxed=...)``).
        q_start: The configuration it relaxed from (the configured start posture).
        skipped: The plan started at ``q_start`` unrelaxed (``simulate(relax_start=False)``,
            ``task.relax: false``): only ``speed_before`` and ``fastest_dof`` are measured.
    """

    steps: int = 0
    time_s: float = 0.0
    q: np.ndarray | None = field(default=None, repr=False)
    q_start: np.ndarray | None = field(default=None, repr=False)
    converged: bool = True
    speed_before: float = 0.0
    fastest_dof: str | None = None
    speed_after: float = 0.0
    drift_torque_nm: float | None = 0.0
    tolerance_nm: float = 0.0
    max_joint_change_deg: float = 0.0
    max_change_joint: str | None = None
    ee_displacement_m: float = 0.0
    skipped: bool = False

    def as_dict(self) -> dict:
        """Plain-Python view for JSON."""
        return {
            k: (float(v) if isinstance(v, float | np.floating) else v)
            for k, v in vars(self).items()
            if k not in ("q", "q_start")
        }


@dataclass
class EffectorPath:
    """One effector's recorded path and its moving target (``Trajectory.effectors``).

    Attributes:
        frame: The effector's frame.
        field: Name of its focal field (``focal``, or ``focal:<frame>`` with ``task.effectors``).
        p: The frame along its task axes [m], shape (N, k).
        p_target: Its moving target at the samples [m], shape (N, k).
        start: ``p[0]`` [m], shape (k,).
        goal: Its final target [m], shape (k,).
        target: The moving target (a :class:`~pmp_pin.moving_target.MovingTarget`, or a
            :class:`~pmp_pin.moving_target.SequenceTarget` whose ``pieces`` are the segments).
    """

    frame: str
    field: str
    p: np.ndarray
    p_target: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    target: MovingTarget | SequenceTarget

    @property
    def goals(self) -> list[np.ndarray]:
        """Each segment's target [m] (one for a single move)."""
        return [piece.goal for piece in self.target.pieces]


@dataclass
class Trajectory:
    """A planned motion, sampled every few integration steps (and at the end).

    Attributes:
        t: Sample times [s], shape (N,).
        q: Configurations, shape (N, nq).
        v: The integrator's velocity (central difference of its steps), shape (N, nv).
        a: The integrator's acceleration (second difference of its steps), shape (N, nv).
        p_ee: End-effector along the task axes [m], shape (N, k).
        p_target: Moving target along the task axes [m], shape (N, k).
        com: Centre of mass [m], shape (N, 3).
        com_margin: Signed CoM distance to the support boundary [m], shape (N,), or None.
        foot_drift: Largest held-frame drift [m], shape (N,), or None.
        goal: Final target along the task axes [m], shape (k,).
        start: End-effector start along the task axes [m], shape (k,).
        final_torques: Torque of each field at the last sample, name -> (nv,).
        field_torques: Torque of each field at every sample, name -> (N, nv), when recorded
            (``simulate(..., record_fields=True)``), else None.
        integrator: The method and step used.
        steps: Number of integration steps.
        relaxation: What relaxing the start posture did.
        effectors: Each focal field's path and target, in the composer's order (the first is
            ``p_ee`` / ``p_target`` / ``goal`` / ``start``); empty without a focal field.
        series: The per-sample series the fields measured
            (:meth:`~pmp_pin.fields.base.Field.sample_series`), name -> (N,) (``com_margin`` and
            ``foot_drift`` among them, when their fields are there).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    p_ee: np.ndarray
    p_target: np.ndarray
    com: np.ndarray
    com_margin: np.ndarray | None
    foot_drift: np.ndarray | None
    goal: np.ndarray
    start: np.ndarray
    final_torques: dict[str, np.ndarray]
    field_torques: dict[str, np.ndarray] | None
    integrator: Integrator
    steps: int
    relaxation: Relaxation = field(default_factory=Relaxation)
    effectors: tuple[EffectorPath, ...] = ()
    series: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.t[-1] - self.t[0])

    def hand_speed(self) -> np.ndarray:
        """End-effector speed [m/s] from the sampled positions (central differences).

        The second-order differences of ``np.gradient`` on the (possibly uneven) sample times,
        first order at the ends, written out (``np.gradient`` costs more than the plan's metrics).
        """
        return path_speed(self.p_ee, self.t)


def path_speed(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Speed [m/s] of sampled positions ``p`` (N, k) [m] at the times ``t`` (N,) [s].

    The second-order differences of ``np.gradient`` on the (possibly uneven) sample times, first
    order at the ends (see :meth:`Trajectory.hand_speed`).
    """
    if len(t) < 2:
        return np.zeros(len(t))
    vel = np.empty_like(p)
    vel[0] = (p[1] - p[0]) / (t[1] - t[0])
    vel[-1] = (p[-1] - p[-2]) / (t[-1] - t[-2])
    if len(t) > 2:
        h0, h1 = (t[1:-1] - t[:-2])[:, None], (t[2:] - t[1:-1])[:, None]
        vel[1:-1] = (h0**2 * p[2:] - h1**2 * p[:-2] + (h1**2 - h0**2) * p[1:-1]) / (
            h0 * h1 * (h0 + h1)
        )
    return np.sqrt(np.einsum("ij,ij->i", vel, vel))


class _Recorder:
    """Collects samples from the composer's current state into preallocated arrays.

    A sample only copies the state's live views (time, q, the CoM, the frames the fields record:
    :meth:`~pmp_pin.fields.base.Field.recorded_frames`, and the robot's end-effector); the
    fields turn those into effector paths and series, for all samples at once, in :meth:`finish`.
    """

    def __init__(self, composer: Composer, n: int, record_fields: bool):
        self.composer = composer
        robot = composer.robot
        st = composer.state
        frames: list[int] = []
        self._columns: list[list[int]] = []  # each field's recorded frames, as columns of frames
        for f in composer.fields:
            cols = []
            for fid in f.recorded_frames():
                if fid not in frames:
                    frames.append(fid)
                cols.append(frames.index(fid))
            self._columns.append(cols)
        if robot.ee_frame_id not in frames:  # p_ee without an effector field
            frames.append(robot.ee_frame_id)
        self._ee_column = frames.index(robot.ee_frame_id)
        self._frames = st.frames(tuple(frames))[0]  # live translations
        self._com = st.view_com()
        self.n = 0
        self.t = np.zeros(n)
        self.q = np.zeros((n, robot.nq))
        self.v = np.zeros((n, robot.nv))
        self.a = np.zeros((n, robot.nv))
        self.com = np.zeros((n, 3))
        self.frames = np.zeros((n, len(self._frames), 3))
        self.torques = (
            {f.name: np.zeros((n, robot.nv)) for f in composer.fields} if record_fields else None
        )

    def record(self, q: np.ndarray, t: float) -> None:
        """Record the composer's current state (at ``q``, time ``t``)."""
        i = self.n
        record_sample(i, t, q, self._com, self._frames, self.t, self.q, self.com, self.frames)
        st = self.composer.state
        if not st.with_com:  # the state does not compute it
            self.com[i] = pin.centerOfMass(st.model, st.data, q, False)
        if self.torques is not None:
            for f in self.composer.fields:
                self.torques[f.name][i] = f.torque(st, t)

    def motion(self, before: np.ndarray, after: np.ndarray) -> None:
        """Keep the integrator's steps before and after the last sample (for v and a)."""
        self.v[self.n] = before  # turned into velocities and accelerations in finish()
        self.a[self.n] = after
        self.n += 1

    def finish(
        self, integrator: Integrator, steps: int, relaxation: Relaxation, t_end: float, dt: float
    ) -> Trajectory:
        n = self.n
        t, q, com = self.t[:n], self.q[:n], self.com[:n]
        effectors: list[EffectorPath] = []
        series: dict[str, np.ndarray] = {}
        for f, cols in zip(self.composer.fields, self._columns, strict=True):
            samples = Samples(t, q, com, self.frames[:n, cols])
            path = f.effector_path(samples)
            if path is not None:
                effectors.append(path)
            for name, values in f.sample_series(samples).items():
                series.setdefault(name, values)
        if effectors:
            first = effectors[0]
            p_ee, p_target, goal = first.p, first.p_target, first.goal
        else:
            p_ee = self.frames[:n, self._ee_column]
            p_target, goal = p_ee.copy(), np.array(p_ee[n - 1], dtype=float)
        before, after = self.v[:n], self.a[:n]
        self.v, self.a = (before + after) * (0.5 / dt), (after - before) * (1.0 / dt**2)
        st = self.composer.state
        final = {f.name: f.torque(st, t_end) for f in self.composer.fields}
        return Trajectory(
            t=t,
            q=q,
            v=self.v,
            a=self.a,
            p_ee=p_ee,
            p_target=p_target,
            com=com,
            com_margin=series.get("com_margin"),
            foot_drift=series.get("foot_drift"),
            goal=goal,
            start=p_ee[0].copy(),
            final_torques=final,
            field_torques=None
            if self.torques is None
            else {k: v[:n] for k, v in self.torques.items()},
            integrator=integrator,
            steps=steps,
            relaxation=relaxation,
            effectors=tuple(effectors),
            series=series,
        )


def _check_arguments(
    composer, duration, integrator, q0, t0, settle, record_dt, relaxed, relax_compliance
) -> np.ndarray:
    """The checks of :func:`simulate`'s arguments; returns the start configuration."""
    if not isinstance(composer, Composer):
        raise TaskError(f"composer must be a pmp_pin.Composer, got {type(composer).__name__}")
    if not isinstance(integrator, Integrator):
        raise TaskError(
            "integrator must be a pmp_pin.Integrator (e.g. Integrator('rk4', 1e-4)), "
            f"got {integrator!r}"
        )
    number("duration", duration, "s", positive=True, error=TaskError)
    number("settle", settle, "s", minimum=0.0, error=TaskError)
    number("t0", t0, "s", error=TaskError)
    number("record_dt", record_dt, "s", positive=True, error=TaskError)
    robot = composer.robot
    q = checked_configuration(robot, robot.q0 if q0 is None else q0, "q0")
    if relaxed is not None and not (
        isinstance(relaxed, Relaxation) and relaxed.q is not None and relaxed.q.shape == q.shape
    ):
        raise TaskError(
            "relaxed must be the relaxation of an earlier plan of this robot "
            "(trajectory.relaxation)"
        )
    if relax_compliance is not None:
        checked_compliance(robot, relax_compliance, "relax_compliance")
    return q


def check_start(composer: Composer, q: np.ndarray) -> None:
    """Refuse a start posture the fields cannot recover from.

    Each field judges it (:meth:`~pmp_pin.fields.base.Field.check_start`).

    Raises:
        TaskError: e.g. when the CoM's ground projection lies outside the support (giving the
            CoM and the support), or a joint lies deeper than :data:`MAX_BEYOND_WALLS` wall
            lengths beyond a limit.
    """
    state = composer.state.update(q)
    for f in composer.fields:
        f.check_start(state)


def _fastest_dof(composer: Composer, velocity: np.ndarray) -> str | None:
    """Name of the dof with the largest ``|velocity|`` (base dofs included), None without dofs."""
    if not len(velocity):
        return None
    robot = composer.robot
    i = int(np.argmax(np.abs(velocity)))
    act = list(robot.actuated_v_idx)
    return robot.actuated_dof_names[act.index(i)] if i in act else f"base[{i}]"


def unrelaxed(composer: Composer, q: np.ndarray, t0: float = 0.0) -> Relaxation:
    """The report of a start that is not relaxed: how fast the fields move it at the Go signal."""
    velocity, speed = composer.euler_step(t0, 1.0)  # at the current state: q
    return Relaxation(
        q=q.copy(),
        q_start=q.copy(),
        converged=False,
        speed_before=float(speed),
        fastest_dof=_fastest_dof(composer, velocity),
        speed_after=float(speed),
        drift_torque_nm=None,
        skipped=True,
    )


def drift_tolerance(composer: Composer, q: np.ndarray) -> float:
    """The drift torque [N m] below which ``q`` counts as relaxed (see :data:`RELAX_TORQUE_SHARE`)."""
    robot = composer.robot
    data = composer.scratch_state.data
    gravity = pin.computeGeneralizedGravity(robot.model, data, q)[robot.actuated_v_idx]
    return max(RELAX_TORQUE_SHARE * float(np.max(np.abs(gravity), initial=0.0)), RELAX_TORQUE_FLOOR)


def drift_torque(composer: Composer, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """Largest actuated torque [N m] a motion through ``q`` at ``v`` [rad/s], ``a`` [rad/s^2] adds.

    ``rnea(q, v, a) - g(q)``: what a drift left by the relaxation would add to the plan's torques.
    """
    robot = composer.robot
    data = composer.scratch_state.data
    tau = pin.rnea(robot.model, data, q, v, a)
    tau -= pin.computeGeneralizedGravity(robot.model, data, q)
    return float(np.max(np.abs(tau[robot.actuated_v_idx]), initial=0.0))


def relax(
    composer: Composer,
    q: np.ndarray,
    t0: float = 0.0,
    *,
    dt: float = RELAX_DT,
    tolerance: float | None = None,
    max_time: float = RELAX_MAX_TIME,
    integrator: Integrator | None = None,
) -> tuple[np.ndarray, Relaxation]:
    """Relax ``q`` until its drift adds no torque, the moving target held at its start.

    PMP is first order: a torque at the Go signal (a wall touched by the start posture) makes the
    planned motion begin with a fast transient, which inverse dynamics turns into a torque spike.
    Before the Go signal the flow is integrated with time frozen at ``t0`` (the moving target sits at
    the hand, the feet anchors at the feet) with linearly-implicit steps growing geometrically from
    ``dt``, until the drift that remains adds less than ``tolerance`` [N m] to the joint torques
    (default :func:`drift_tolerance`: 2 % of the start's largest gravity torque), or for at most
    ``max_time`` of flow. The drift is measured as the plan measures its motion, from the steps
    themselves (their velocities and the change between them), through inverse dynamics.

    There is no equilibrium to converge to: an exponential wall releases a joint only
    logarithmically (``D ln(1 + u t / D)``, speed ``D / t``) and the redundancy has no restoring
    force, so a speed tolerance is met only after a long flow that moves the posture for nothing
    (see ``docs/method.md``). The torque of the drift falls like ``1 / t^2``: the transient is gone
    after a few tenths of a second of flow. Then, when ``integrator`` is given, the steps come back
    down to the run's own and a few steps of its method settle the fast modes; the drift of those
    last steps is the one reported.

    Walls that look ahead act on the present state meanwhile: the relaxation seeks the
    equilibrium, where the two agree, and its fictitious flow starts with a velocity jump that a
    lookahead would amplify.

    Returns:
        The relaxed configuration and a report.
    """
    look_ahead = composer.look_ahead
    composer.look_ahead = False
    try:
        return _relax(composer, q, t0, dt, tolerance, max_time, integrator)
    finally:
        composer.look_ahead = look_ahead


def _relax(composer, q, t0, dt, tolerance, max_time, integrator):
    robot = composer.robot
    model = robot.model
    q_start = q.copy()
    state = composer.state.update(q)
    ee0 = state.p_world_ee.copy()
    if tolerance is None:
        tolerance = drift_tolerance(composer, q)
    run = integrator or Integrator("implicit", dt)  # what a divergence message names
    steps, elapsed = 0, 0.0

    def advance(h: float) -> np.ndarray:
        """One linearly-implicit step of the frozen-time flow, evaluated at the current state."""
        dq, largest = composer.implicit_step(t0, h)
        if not largest <= MAX_STEP_RAD:  # also NaN
            check_step(composer, dq, t0, run, step_dt=h, phase="relaxation")
        return dq

    def take(q: np.ndarray, dq: np.ndarray, h: float) -> np.ndarray:
        nonlocal steps, elapsed
        composer.accept(dq, h)
        moved = pin.integrate(model, q, dq)
        state.update(moved)
        steps += 1
        elapsed += h
        return moved

    # Up: steps growing from dt, until the drift's torque is below the tolerance.
    h = min(dt, max_time)
    dq = advance(h)  # its evaluation gives the start's speed
    speed_before = largest_speed(composer.compliance, composer.tau)
    fastest = _fastest_dof(composer, composer.compliance * composer.tau)
    previous = None
    drift = math.inf
    while True:
        q = take(q, dq, h)
        v = dq / h
        if previous is not None:
            v_before, h_before = previous
            drift = drift_torque(composer, q, v, (v - v_before) / (0.5 * (h + h_before)))
        previous = (v, h)
        if drift <= tolerance or elapsed >= max_time - 1e-12:
            break
        h = min(h * RELAX_GROWTH, max_time - elapsed)
        dq = advance(h)
    speed_after = float(np.max(np.abs(previous[0])))
    if integrator is not None:
        # Come back down to the run's own step: modes of every time scale between the largest
        # relaxation step and dt settle in turn (a mode settles once the step is near its time
        # constant), so the motion does not start with a transient of the large steps.
        h /= RELAX_GROWTH
        while h > integrator.dt:
            q = take(q, advance(h), h)
            h /= RELAX_GROWTH
        # Then a few steps of the run's own method settle the fast modes (hand lag, walls); their
        # drift is what the plan inherits (its velocity and acceleration, as the plan samples them).
        last = None
        for _ in range(max(5, math.ceil(SETTLE_TIME / integrator.dt))):
            try:
                dq = integrator.step(composer, q, t0 - integrator.dt, integrator.dt)
            except DivergenceError as exc:  # an rk4 stage or an implicit substep
                raise exc.located(phase="relaxation") from None
            check_step(composer, dq, t0, integrator, phase="relaxation")
            q = pin.integrate(model, q, dq)
            state.update(q)
            steps += 1
            elapsed += integrator.dt
            if last is not None:
                v = (last + dq) / (2.0 * integrator.dt)
                drift = drift_torque(composer, q, v, (dq - last) / integrator.dt**2)
                speed_after = float(np.max(np.abs(v)))
            last = dq
    change = pin.difference(model, q_start, q)[robot.actuated_v_idx]
    largest = int(np.argmax(np.abs(change))) if len(change) else None
    report = Relaxation(
        steps=steps,
        time_s=elapsed,
        q=q.copy(),
        q_start=q_start,
        converged=bool(drift <= tolerance),
        speed_before=float(speed_before),
        fastest_dof=fastest,
        speed_after=speed_after,
        drift_torque_nm=float(drift) if math.isfinite(drift) else None,
        tolerance_nm=float(tolerance),
        max_joint_change_deg=float(np.degrees(np.max(np.abs(change), initial=0.0))),
        max_change_joint=None if largest is None else robot.actuated_dof_names[largest],
        ee_displacement_m=float(np.linalg.norm(composer.state.p_world_ee - ee0)),
    )
    return q, report


def simulate(
    composer: Composer,
    duration: float,
    integrator: Integrator | None = None,
    *,
    q0: np.ndarray | None = None,
    t0: float = 0.0,
    settle: float = 0.0,
    relax_start: bool = True,
    relax_compliance: np.ndarray | None = None,
    relaxed: Relaxation | None = None,
    record_dt: float = 1.0e-3,
    record_fields: bool = True,
    progress: Callable[[int], None] | None = None,
    max_steps: int = MAX_STEPS,
) -> Trajectory:
    """Plan a motion with the composer's fields.

    Args:
        composer: Fields and compliance.
        duration: Movement time T [s] (the focal field's moving target arrives at ``t0 + T``).
        integrator: Method and step (default: linearly-implicit, 5 ms).
        q0: Start configuration (default: the robot's start posture).
        t0: Go signal time [s].
        settle: Extra time after T [s] (the target stays at the goal).
        relax_start: Relax the start posture to the fields' equilibrium before the Go signal.
        relax_compliance: Compliance used while relaxing (default: the composer's). Plans that
            compare compliances from the same start posture relax with the same one.
        relaxed: A relaxation already computed for this start posture and these fields (from
            ``trajectory.relaxation`` of an earlier plan): reused instead of relaxing again.
        record_dt: Sample spacing [s] (rounded to whole steps; every step when dt is larger).
        record_fields: Record every field's torque at every sample (one evaluation of each field
            per sample; the adaptation's inner plans turn it off, the last sample's are always
            kept).
        progress: Called with the number of steps done, every few percent of the run.
        max_steps: The most integration steps the plan may take, relaxation included (a plan
            estimated above it, or above :data:`~pmp_pin.budget.MAX_SAMPLES` samples, is refused
            before it starts; see :mod:`pmp_pin.budget`).

    Returns:
        The sampled trajectory (the last sample is the final state).

    Raises:
        TaskError: for a bad argument (a duration <= 0, a start posture that is not finite...) or
            a start posture the fields cannot recover from.
        LimitError: for a plan above the limits.
        DivergenceError: when the integration blows up (naming the step and the field).
    """
    integrator = integrator or Integrator()
    q = _check_arguments(
        composer, duration, integrator, q0, t0, settle, record_dt, relaxed, relax_compliance
    )
    check_plan(
        float(duration),
        float(settle),
        integrator.dt,
        float(record_dt),
        default_dt=DEFAULT_DT[integrator.method],
        default_record_dt=1.0e-3,  # this function's default record_dt
        max_steps=check_max_steps(max_steps),
        relax=relax_start and relaxed is None,
        keys={
            "duration": "duration",
            "settle": "settle",
            "dt": "integrator.dt",
            "record_dt": "record_dt",
        },
    )
    model = composer.robot.model
    composer.start(q, t0)
    if relaxed is None:  # a reused relaxation started from a posture already checked
        check_start(composer, q)
    if relaxed is not None:
        relaxation = relaxed
        assert relaxed.q is not None  # a relaxation that ran
        q = relaxed.q.copy()
    elif not relax_start:
        composer.state.update(q)
        look_ahead = composer.look_ahead
        composer.look_ahead = False  # the start is at rest: the walls on the present state
        try:
            relaxation = unrelaxed(composer, q, t0)
        finally:
            composer.look_ahead = look_ahead
    else:
        # The moving target stays where it held the hand during the relaxation (the hand lags it
        # by a few micrometres): restarting it at the hand would release the focal spring's tension
        # that balances the other fields and start the motion with a transient.
        plan_compliance = composer.compliance
        if relax_compliance is not None:
            composer.with_compliance(relax_compliance)
        try:
            q, relaxation = relax(composer, q, t0, integrator=integrator)
        finally:
            composer.with_compliance(plan_compliance)
    total = duration + settle
    dt = integrator.dt
    n_steps = max(1, math.ceil(total / dt - 1e-9))
    dt = total / n_steps
    every = max(1, round(record_dt / dt))
    report_every = max(1, n_steps // 50)
    rec = _Recorder(composer, n_steps // every + 2, record_fields)
    state = composer.state
    state.update(q)
    state.velocity[:] = 0.0  # the motion starts at rest (whether relaxed now or reused)
    # The step before the Go signal: the relaxed drift, taken by the same integrator (time frozen at
    # t0, as during relaxation) so that q_ddot at t0 is consistent with the steps that follow.
    n = 0
    try:
        previous = integrator.step(composer, q, t0 - dt, dt)
        state.update(q)
        step = integrator.step
        explicit = integrator.method != "implicit"  # implicit steps are checked (and split) inside
        for n in range(n_steps + 1):  # one step past the end gives the last sample's derivatives
            t = t0 + n * dt
            if n:
                state.update(q)
            sample = n % every == 0 or n == n_steps
            if sample:
                rec.record(q, t)
            dq = step(composer, q, t, dt)
            if explicit and not largest_abs(dq) <= MAX_STEP_RAD:  # also catches NaN
                check_step(composer, dq, t, integrator)
            if sample:
                rec.motion(previous, dq)
            if n == n_steps:
                break
            q = pin.integrate(model, q, dq)
            previous = dq
            if progress is not None and (n + 1) % report_every == 0:
                progress(n + 1)
    except DivergenceError as exc:  # say which step of the plan it was
        raise exc.located(step=(n + 1, n_steps)) from None
    if progress is not None:
        progress(n_steps)
    state.update(rec.q[rec.n - 1])
    return rec.finish(integrator, n_steps, relaxation, t0 + total, dt)
