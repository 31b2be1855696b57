"""Run a config: plan the reach, compute its torques and metrics, adapt the compliance.

``run(config)`` is the Python face of ``pmp-pin run``: it returns a :class:`RunResult` with the
metrics of the run contract and every array; the CLI only adds files. A config with ``variants``
runs each variant (the base is their template) and returns a result whose ``variants`` hold them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from .adaptation import (
    AdaptationResult,
    Adapter,
    Outcome,
    constraint_excess,
    constraint_penalty,
    soft_peak,
)
from .config import Config
from .dynamics import TorqueProfile, torque_profile
from .errors import ConfigError, DivergenceError, PmpError
from .feasibility import DYNAMICS_KEYS, Dynamics, dynamics_profile
from .integrator import Integrator
from .metrics import (
    effector_metrics,
    joint_travel,
    reach_metrics,
    worst_over_effectors,
    worst_reach_error,
)
from .progress import progress_bar
from .robot import Robot
from .scenario import Scenario, build_scenario, load_robot
from .simulate import Trajectory, simulate
from .state import RobotState

ADAPTATION_DT_FACTOR = 2.0
"""The adaptation's plans step ``2 x dt`` with the implicit integrator (Q_peak within ~1 % of the
run's step on the paper and Talos scenarios; the adapted Cvec is re-planned at the run's step)."""
LIMIT_SHARE = 0.05
"""A field limits a reach when it opposes the pull by more than this share of the pull's power."""
RELAX_NOTE_DEG = 2.0
"""[deg] a relaxation that moves a joint further than this from ``robot.posture`` says so in a note."""
AT_REST_SPEED = 0.01
"""[rad/s] an unrelaxed start (``task.relax: false``) whose fields move a joint faster than this
is not at rest: a note says the plan starts with a transient."""
LATE_FACTOR = 2.0
"""A reach that missed by less than this many tolerances may be only late (``limiting: time``,
:func:`settle_needed`); a larger miss is what the fields allow."""


@dataclass
class Plan:
    """One planned motion with its torques, metrics and dynamic feasibility."""

    trajectory: Trajectory
    torques: TorqueProfile
    metrics: dict
    compliance: np.ndarray
    dynamics: Dynamics | None = None


@dataclass
class RunResult:
    """The outcome of a run.

    Attributes:
        name: Run name.
        config: The (resolved) config.
        metrics: Metrics of the run contract (of the adapted plan when adaptation ran).
        scenario: The scenario (None for a suite of variants).
        plan: The final plan (adapted when adaptation ran).
        initial: The plan with the config's compliance, when adaptation ran.
        adaptation: The adaptation history, when it ran.
        variants: Per-variant results of a suite.
        executions: The plans executed in a physics engine (``execution:``), by plan: ``final``
            (the reported plan) and ``initial`` (the config's compliance, when adaptation ran).
    """

    name: str
    config: Config
    metrics: dict
    scenario: Scenario | None = None
    plan: Plan | None = None
    initial: Plan | None = None
    adaptation: AdaptationResult | None = None
    variants: dict[str, RunResult] = field(default_factory=dict)
    executions: dict = field(default_factory=dict)

    @property
    def trajectory(self) -> Trajectory | None:
        """The final planned motion."""
        return None if self.plan is None else self.plan.trajectory

    @property
    def torques(self) -> TorqueProfile | None:
        """Joint torques of the final plan."""
        return None if self.plan is None else self.plan.torques


def run(
    config: Config,
    *,
    progress: bool = True,
    on_result: Callable[[str, RunResult], None] | None = None,
) -> RunResult:
    """Run a config (each variant when it has some).

    Args:
        config: A validated config (:func:`pmp_pin.load_config`).
        progress: Show progress bars on a terminal (never when not on a terminal).
        on_result: Called with the name and the result of each run as it finishes (each variant
            of a suite, or the one run); the command line prints its line there.

    Returns:
        The result; for a suite, ``result.variants`` maps names to results and ``result.metrics``
        maps names to their metrics.
    """
    if not isinstance(config, Config):
        raise ConfigError(
            f"run needs a Config (pmp_pin.load_config(path)), got {type(config).__name__}"
        )
    if config.spec.execution is not None:  # before any planning: the engine must be there
        from .execution import check_engine

        check_engine(config.spec.execution.engine)
    if not config.variant_names:
        result = run_scenario(build_scenario(config), progress=progress)
        if on_result is not None:
            on_result(result.name, result)
        return result
    results: dict[str, RunResult] = {}
    robots: dict[str, Robot] = {}
    for index, name in enumerate(config.variant_names):
        sub = config.variant(name)
        key = sub.spec.robot.model_dump_json()
        try:
            if key not in robots:
                robots[key] = load_robot(sub)
            results[name] = run_scenario(build_scenario(sub, robots[key]), progress=progress)
        except PmpError as exc:  # say which variant failed, as its schema errors do
            exc.under(f"variants[{index}]")
            raise
        if on_result is not None:
            on_result(name, results[name])
    metrics = {name: r.metrics for name, r in results.items()}
    return RunResult(name=config.name, config=config, metrics=metrics, variants=results)


def plan(
    scenario: Scenario,
    compliance: np.ndarray | None = None,
    progress=None,
    relaxed=None,
    record_fields: bool = False,
) -> Plan:
    """Plan the scenario's motion with a compliance (default: the config's).

    The start posture is always relaxed with the config's compliance, so plans that compare
    compliances (the adaptation) start from the same posture; ``relaxed`` reuses a relaxation
    already computed (``plan.trajectory.relaxation``). ``record_fields`` keeps every field's torque
    at every sample (the plans a run writes out do; the adaptation's do not).
    """
    traj, torques = _motion(scenario, compliance, progress, relaxed, record_fields)
    comp = scenario.composer
    metrics = reach_metrics(
        traj, scenario.ranges, tolerance=scenario.tolerance, duration=scenario.duration
    )
    metrics["joint_travel_deg"] = joint_travel(scenario.robot, traj)
    if scenario.per_effector:
        per = {p.frame: effector_metrics(p, traj.t, scenario.tolerance) for p in traj.effectors}
        metrics.update(worst_over_effectors(per))
        metrics["effectors"] = per
        if scenario.config.spec.task.sequence is not None:
            metrics["segments"] = per[traj.effectors[0].frame]["segments"]
    several = scenario.config.spec.task.effectors is not None
    for f in comp.fields:  # the state is at the last sample after simulate()
        frame = f.metrics_frame if several else None
        (metrics if frame is None else metrics["effectors"][frame]).update(
            f.plan_metrics(traj, comp.state)
        )
    metrics.update(torque_metrics(torques))
    dynamics = dynamics_profile(scenario, torques)
    metrics.update(dynamics.metrics())
    metrics["limiting"] = limiting(scenario, traj, metrics)
    if scenario.per_effector:
        effector_limits(scenario, traj, metrics)
    return Plan(traj, torques, metrics, comp.compliance.copy(), dynamics)


def _motion(scenario, compliance, progress, relaxed, record_fields, static=True):
    """The planned trajectory and its torques (what :func:`plan` and the adaptation share)."""
    comp = scenario.composer
    if compliance is not None:
        comp.with_compliance(compliance)
    traj = simulate(
        comp,
        scenario.duration,
        scenario.integrator,
        settle=scenario.settle,
        record_dt=scenario.record_dt,
        progress=progress,
        relax_start=scenario.relax,
        relax_compliance=scenario.compliance,
        relaxed=relaxed,
        record_fields=record_fields,
        max_steps=scenario.config.max_steps,
    )
    surfaces = scenario.surfaces if comp.robot.floating_base else None
    torques = torque_profile(
        comp, traj, feet=scenario.feet or None, static=static, surfaces=surfaces
    )
    return traj, torques


def torque_metrics(torques: TorqueProfile) -> dict:
    """Q_peak and where it occurs (of torques with their static part)."""
    assert torques.tau_static is not None  # a plan's torques (static=True)
    out = {
        "q_peak_nm": torques.q_peak,
        "q_peak_joint": torques.peak_joint,
        "q_peak_time_s": torques.peak_time - float(torques.t[0]),
        "q_peak_static_nm": float(np.max(np.abs(torques.tau_static))),
        "joint_peak_nm": torques.per_joint_peak(),
    }
    if torques.contact_wrenches is not None:
        out["base_residual"] = torques.base_residual
    return out


def limiting(scenario: Scenario, traj: Trajectory, metrics: dict) -> str | None:
    """What stopped a reach that did not arrive, from the fields' torques at the end.

    The pull of the focal field moves the robot with velocity ``C tau_focal``; a field that opposes
    it takes power ``-(C tau_focal) . tau_field``. The field (or, for the range walls, the joint)
    taking the largest share names the limit, as the field labels it
    (:meth:`~pmp_pin.fields.base.Field.opposition`, :meth:`~pmp_pin.fields.base.Field.limit_label`):
    ``com``, ``rom:<joint>``, ``feet`` (another effector's pull: its field's name,
    ``focal:<frame>``), ``obstacle:<name>``, ``self_collision:<link>/<link>``. When none takes
    more than :data:`LIMIT_SHARE` of the pull's power the target is simply out of reach: ``reach``.
    With several effectors this is the limit of the one that missed its target by most (see
    :func:`effector_limits`).

    ``time`` when the hand was still converging at the end (:func:`settle_needed`): the fields
    together would hold it within the tolerance, it only needed longer; ``metrics`` then gets
    ``settle_needed_s``, a ``task.settle`` that lets it arrive.

    A reach that arrived is limited by what makes it dynamically infeasible, the first of
    ``metrics["dynamic_violations"]`` (``normal_force``, ``zmp``, ``friction``, ``contact``,
    ``effort:<dof>``, see :mod:`pmp_pin.feasibility`); None when it is also feasible.
    """
    if metrics["reached"]:
        violations = metrics.get("dynamic_violations") or []
        return violations[0] if violations else None
    focal = traj.effectors[0].field  # the first effector's (the composer's first focal field)
    if scenario.per_effector:
        missed = [p for p in traj.effectors if not metrics["effectors"][p.frame]["reached"]]
        if missed:
            focal = max(missed, key=lambda p: metrics["effectors"][p.frame]["final_error_m"]).field
    settle = settle_needed(scenario, traj, focal)
    if settle is not None:
        metrics["settle_needed_s"] = settle
        return "time"
    return _limit(scenario, traj, focal)


def effector_limits(scenario: Scenario, traj: Trajectory, metrics: dict) -> None:
    """Set ``effectors.<frame>.limiting`` of each effector, and ``limiting_effector``.

    ``limiting_effector`` is the frame the top-level ``limiting`` is about (None when all reached).
    """
    per = metrics["effectors"]
    worst, error = None, -1.0
    for p in traj.effectors:
        m = per[p.frame]
        if m["reached"]:
            m["limiting"] = None
        else:
            late = settle_needed(scenario, traj, p.field) is not None
            m["limiting"] = "time" if late else _limit(scenario, traj, p.field)
        if not m["reached"] and m["final_error_m"] > error:
            worst, error = p.frame, m["final_error_m"]
    metrics["limiting_effector"] = worst


def _opposition(scenario: Scenario, traj: Trajectory, focal: str) -> dict[str, float] | None:
    """Each other field's share of the focal pull's power at the end (None: the pull is nil)."""
    comp = scenario.composer
    c = comp.compliance
    torques = traj.final_torques
    pull = c * torques[focal]
    power = float(pull @ torques[focal])
    if power <= 1e-12:
        return None
    scores: dict[str, float] = {}
    state = comp.state.update(traj.q[-1])
    t = float(traj.t[-1])
    for f in comp.fields:
        if f.name == focal:
            continue
        for label, taken in f.opposition(state, t, pull, torques[f.name]).items():
            scores[label] = scores.get(label, 0.0) + taken / power
    return scores


def _limit(scenario: Scenario, traj: Trajectory, focal: str) -> str:
    """The field that opposes the pull of the focal field ``focal`` most (see :func:`limiting`)."""
    scores = _opposition(scenario, traj, focal)
    if not scores:
        return "reach"
    best = max(scores, key=lambda label: scores[label])
    return best if scores[best] > LIMIT_SHARE else "reach"


def settle_needed(scenario: Scenario, traj: Trajectory, focal: str) -> float | None:
    """The ``task.settle`` [s] after which a hand that missed would be within the tolerance.

    Near the end the pull is linear in the hand's error ``e`` (``K_e e``) while what the other
    fields oppose to it barely changes over the last millimetres: taking the share ``s`` of the
    pull's power at ``e`` they balance it at ``e_eq = s e``. A first-order flow approaches that
    equilibrium exponentially, at the rate ``lambda`` the last two samples show. When ``e_eq`` is
    inside the tolerance the hand was only late (a miss of at most :data:`LATE_FACTOR` tolerances:
    the linear estimate holds over the last millimetres only): it arrives after
    ``ln((e - e_eq) / (tol - e_eq)) / lambda``, returned times 3 and rounded up to one digit (at
    most the reach's duration, else None: that is not lateness). None when the hand would not arrive
    (``e_eq`` beyond the tolerance, the hand not approaching, a nil pull).
    """
    scores = _opposition(scenario, traj, focal)
    if scores is None or len(traj.t) < 2:
        return None
    path = next((p for p in traj.effectors if p.field == focal), None)
    p, goal = (traj.p_ee, traj.goal) if path is None else (path.p, path.goal)
    before, error = (float(np.linalg.norm(p[k] - goal)) for k in (-2, -1))
    tol = scenario.tolerance
    rest = max(0.0, sum(scores.values())) * error  # e_eq
    if not (rest < tol < error < before) or error > LATE_FACTOR * tol:
        return None
    rate = math.log((before - rest) / (error - rest)) / float(traj.t[-1] - traj.t[-2])
    needed = math.log((error - rest) / (tol - rest)) / rate
    if not needed <= scenario.duration:
        return None
    suggested = 3.0 * needed
    digit = 10.0 ** math.floor(math.log10(suggested))
    return float(math.ceil(suggested / digit) * digit)


def run_scenario(scenario: Scenario, *, progress: bool = True) -> RunResult:
    """Plan, analyse and (when configured) adapt one scenario."""
    start = time.perf_counter()
    spec = scenario.config.spec
    if spec.execution is not None:  # the engine and the feet, before planning
        from .execution.run import check_execution

        try:
            check_execution(scenario)
        except PmpError as exc:
            raise exc.at(key="execution", file=scenario.config.file_label) from None
    check_adaptation(scenario)
    n_steps = int(np.ceil((scenario.duration + scenario.settle) / scenario.integrator.dt))
    with progress_bar(
        n_steps, f"{scenario.name}: plan", enabled=progress and n_steps >= 2000
    ) as bar:
        first = plan(scenario, progress=bar, record_fields=True)
    result = RunResult(scenario.name, scenario.config, {}, scenario, first)
    final = first
    if spec.adaptation is not None:
        adaptation, final = adapt(scenario, first, progress=progress)
        result.initial = first
        result.plan = final
        result.adaptation = adaptation
    metrics = dict(final.metrics)
    if result.adaptation is not None:
        metrics.update(adaptation_metrics(result.adaptation, first, final))
        metrics["initial_dynamics"] = {k: first.metrics.get(k) for k in DYNAMICS_KEYS}
    if spec.execution is not None:
        metrics.update(execute_plans(scenario, result))
    metrics["notes"] = list(scenario.notes) + relaxation_notes(first.trajectory.relaxation)
    metrics["wall_time_s"] = time.perf_counter() - start
    result.metrics = metrics
    return result


def relaxation_notes(relaxation) -> list[str]:
    """What a run says about its start posture: moved by the relaxation, or not at rest."""
    r = relaxation
    if r.skipped:
        if r.speed_before <= AT_REST_SPEED:
            return []
        return [
            f"task.relax is false: the plan starts at robot.posture, where the fields move "
            f"{r.fastest_dof} at {r.speed_before:.2g} rad/s: expect a transient at the Go signal "
            "(task.relax: true relaxes it first)"
        ]
    if r.max_joint_change_deg <= RELAX_NOTE_DEG:
        return []
    return [
        f"the relaxation before the Go signal moved {r.max_change_joint} by "
        f"{r.max_joint_change_deg:.1f} deg from robot.posture (figures/posture.png draws both; "
        "task.relax: false starts exactly there)"
    ]


def execute_plans(scenario: Scenario, result: RunResult) -> dict:
    """Execute the run's plans in the physics engine; their ``metrics.json`` entries.

    The reported plan gives ``execution``; when adaptation ran, the config's (uniform) plan gives
    ``initial_execution``. The executions go to ``result.executions``.
    """
    from .execution.run import execute_plan

    out = {}
    plans = {"final": result.plan, "initial": result.initial}
    for name, p in plans.items():
        if p is None:
            continue
        try:
            execution, metrics = execute_plan(scenario, p)
        except PmpError as exc:
            raise exc.at(key="execution", file=scenario.config.file_label) from None
        result.executions[name] = execution
        out["execution" if name == "final" else "initial_execution"] = metrics
    return out


def adaptation_metrics(adaptation: AdaptationResult, first: Plan, adapted: Plan) -> dict:
    """The adaptation keys of the run contract, plus the history.

    With ``objective: effort``, ``effort_initial_ratio``, ``effort_adapted_ratio`` and
    ``effort_reduction`` say what it lowered (the ``q_peak_*`` keys stay).
    """
    extra: dict = {
        "adaptation_objective": adaptation.objective,
        "adaptation_constraints": list(adaptation.constraints),
    }
    if adaptation.objective == "effort":
        e0 = first.metrics["effort_max_ratio"]
        e1 = adapted.metrics["effort_max_ratio"]
        extra |= {
            "effort_initial_ratio": e0,
            "effort_adapted_ratio": e1,
            "effort_reduction": 1.0 - e1 / e0,
        }
    return extra | {
        "q_peak_initial_nm": first.torques.q_peak,
        "q_peak_adapted_nm": adapted.torques.q_peak,
        "q_peak_nm": adapted.torques.q_peak,
        "q_peak_reduction": 1.0 - adapted.torques.q_peak / first.torques.q_peak,
        "adaptation_steps": len(adaptation.history) - 1,
        "adaptation_best_step": adaptation.adapted.step,
        "adaptation_evaluations": adaptation.evaluations,
        "adaptation_stop": adaptation.stop_reason,
        "adaptation_groups": adaptation.groups,
        "cvec_initial": adaptation.initial.cvec,
        "cvec_adapted": adaptation.adapted.cvec,
        "adaptation_history": [h.as_dict() for h in adaptation.history],
        "initial": {k: v for k, v in first.metrics.items() if k != "relaxation"},
    }


def dynamic_outcome(scenario, torques, spec, effort_scale, friction) -> dict:
    """The dynamic part of an adaptation plan's :class:`~pmp_pin.adaptation.Outcome`.

    The feasibility series of the plan (:func:`pmp_pin.feasibility.dynamics_profile`, ~0.2 ms on
    Talos): the exact extremes the result is judged by, the effort surrogate and the penalty of
    each of ``spec.constraints``.
    """
    dyn = dynamics_profile(scenario, torques)
    out: dict = {}
    if dyn.effort_ratio is not None:
        out["effort"] = float(dyn.effort_ratio.max())
        if spec.objective == "effort":
            out["effort_surrogate"] = soft_peak(dyn.effort_ratio, effort_scale, spec.temperature)
    if dyn.zmp_margin is not None:
        margin = dyn.zmp_margin
        out["zmp_margin"] = float(np.min(margin)) if np.all(np.isfinite(margin)) else -np.inf
    if dyn.normal_force is not None:
        out["normal_force"] = float(dyn.normal_force.min())
        ratio = dyn.friction_ratio
        assert ratio is not None  # the friction ratio comes with the normal force
        out["friction_ratio"] = float(np.max(ratio)) if np.all(np.isfinite(ratio)) else np.inf
    if dyn.contact_feasible is not None:
        out["contact_ok"] = bool(dyn.contact_feasible.all())
    if dyn.no_support:
        out["contact_ok"] = False
    if spec.constraints:
        excess = constraint_excess(dyn, friction)
        out["penalties"] = {c: constraint_penalty(excess[c]) for c in spec.constraints}
    return out


def check_adaptation(scenario: Scenario) -> None:
    """Refuse an ``adaptation.objective`` or ``constraints`` the scenario has nothing to measure.

    ``effort`` needs actuated joints with a URDF effort limit; ``zmp`` and ``friction`` need a
    ground (``support:``; for a floating base, ``support.feet``).

    Raises:
        ConfigError: naming ``adaptation.objective`` or ``adaptation.constraints``.
    """
    spec = scenario.config.spec.adaptation
    if spec is None:
        return
    robot = scenario.robot
    label = scenario.config.file_label
    limit = np.asarray(robot.model.effortLimit)[robot.actuated_v_idx]
    has_limits = bool(np.any(np.isfinite(limit) & (limit > 0)))
    support = scenario.config.spec.support
    has_ground = support is not None and (not robot.floating_base or bool(scenario.feet))
    for key, names in (("objective", [spec.objective]), ("constraints", spec.constraints)):
        for name in names:
            if name == "effort" and not has_limits:
                raise ConfigError(
                    "effort needs actuated joints with a URDF effort limit; this robot has none",
                    key=f"adaptation.{key}",
                    file=label,
                )
            if name in ("zmp", "friction") and not has_ground:
                raise ConfigError(
                    f"{name} needs the ground: a support (support.com_interval, or support.feet "
                    "for a floating base)",
                    key=f"adaptation.{key}",
                    file=label,
                )


def compliance_groups(scenario: Scenario) -> tuple[list[str], list[np.ndarray]]:
    """Groups of actuated dofs adapted together (``adaptation.groups``, default one per joint)."""
    robot = scenario.robot
    spec = scenario.config.spec.adaptation
    assert spec is not None  # a scenario that adapts
    label = scenario.config.file_label
    if not spec.groups:
        names = list(robot.actuated_joint_names)
        idx = []
        for jid in robot.actuated_joint_ids:
            joint = robot.model.joints[jid]
            idx.append(np.arange(joint.idx_v, joint.idx_v + joint.nv))
        return names, idx
    names, idx, seen = [], [], set()
    for group, joints in spec.groups.items():
        if not joints:
            raise ConfigError(
                "a group needs at least one joint", key=f"adaptation.groups.{group}", file=label
            )
        dofs: list[int] = []
        for j in joints:
            if j not in robot.actuated_joint_names:
                from .errors import suggestion

                raise ConfigError(
                    f"unknown actuated joint {j!r}{suggestion(j, robot.actuated_joint_names)}",
                    key=f"adaptation.groups.{group}",
                    file=label,
                )
            if j in seen:
                raise ConfigError(
                    f"joint {j!r} is in two groups", key=f"adaptation.groups.{group}", file=label
                )
            seen.add(j)
            joint = robot.model.joints[robot.joint_id(j)]
            dofs.extend(range(joint.idx_v, joint.idx_v + joint.nv))
        names.append(group)
        idx.append(np.array(dofs, dtype=int))
    return names, idx


def mobility_normalizer(scenario: Scenario, base: np.ndarray):
    """Rescale the actuated compliance to keep ``lambda_min(J C J^T)`` at the start of ``base``.

    ``J`` stacks the task rows of every effector's frame Jacobian (one effector: its own).
    """
    robot = scenario.robot
    state = RobotState(robot)
    jac = np.vstack([state.frame_jacobian(f.frame_id)[list(f.axes)] for f in scenario.focals])
    act = robot.actuated_v_idx

    def smallest(c):
        return float(np.linalg.eigvalsh((jac * c) @ jac.T)[0])

    target = smallest(base)

    def normalize(c: np.ndarray) -> np.ndarray:
        c = c.copy()
        for _ in range(4):  # fixed point: exact for a fixed base, converges fast with base rows
            lam = smallest(c)
            if lam <= 0:
                break
            c[act] *= target / lam
        return c

    return normalize


def adapt(scenario: Scenario, first: Plan, *, progress: bool = True):
    """Adapt the compliance of a scenario (see :mod:`pmp_pin.adaptation`)."""
    spec = scenario.config.spec.adaptation
    assert spec is not None  # a scenario that adapts
    base = first.compliance.copy()
    names, groups = compliance_groups(scenario)
    scale = first.torques.q_peak

    relaxed = first.trajectory.relaxation
    # The descent's plans may use a coarser step (multi-fidelity); the adapted Cvec is re-planned
    # with the run's own integrator and that plan is what is reported.
    inner = scenario.integrator
    if spec.dt is not None:
        inner = Integrator(inner.method, spec.dt)
    elif inner.method == "implicit":
        inner = Integrator("implicit", ADAPTATION_DT_FACTOR * inner.dt)
    quick = replace(scenario, integrator=inner)

    effort_scale = first.metrics.get("effort_max_ratio")
    friction = float(scenario.friction)

    def evaluate(c: np.ndarray) -> Outcome:
        # Only what the descent reads: a plan's full metrics cost as much as a tenth of it.
        try:
            traj, torques = _motion(quick, c, None, relaxed, False, static=False)
        except DivergenceError:
            return Outcome.failed()
        rom, _ = quick.ranges.min_margin(traj.q)
        return Outcome(
            q_peak=torques.q_peak,
            surrogate=soft_peak(torques.tau, scale, spec.temperature),
            final_error=worst_reach_error(traj),
            com_margin=np.inf if traj.com_margin is None else float(traj.com_margin.min()),
            rom_margin=float(rom) if np.isfinite(rom) else np.inf,
            **dynamic_outcome(quick, torques, spec, effort_scale, friction),
        )

    from .adaptation import default_workers

    with progress_bar(spec.steps, f"{scenario.name}: adapt C", enabled=progress) as bar:
        adapter = Adapter(
            evaluate,
            base,
            groups,
            normalize=mobility_normalizer(scenario, base),
            tolerance=scenario.tolerance,
            steps=spec.steps,
            step_size=spec.step_size,
            temperature=spec.temperature,
            gradient=spec.gradient,
            workers=spec.workers or default_workers(),
            min_compliance=spec.min_compliance,
            group_names=names,
            objective_name=spec.objective,
            constraints=tuple(spec.constraints),
            friction=friction,
            progress=lambda step, q: bar(step),
        )
        try:
            result = adapter.run()
            if spec.constraints and not result.adapted.feasible:
                result, adapter = _without_penalties(scenario, adapter, result)
        except DivergenceError as exc:  # the first plan of the descent, at its own step
            raise DivergenceError(
                f"{exc.message} (the descent's plans use {inner.method}, dt = {inner.dt:g} s; "
                f"the run's plan at integrator.dt = {scenario.integrator.dt:g} s did not "
                "diverge): use a smaller adaptation.dt",
                key="adaptation.dt",
            ) from None
    # The reported plan is re-planned at the run's step; with constraints it must meet them by its
    # own metrics, so the next feasible steps of the history stand in when the finer plan does not.
    order = replan_order(result)[:REPLAN_TRIES] if spec.constraints else [result.best]
    adapted = None
    for index in order:
        candidate = plan(
            scenario,
            adapter.compliance(np.array(result.history[index].log_cvec)),
            relaxed=relaxed,
            record_fields=True,
        )
        if adapted is None:  # the adapted step's plan, reported when no step meets them
            adapted = candidate
        if not spec.constraints or meets_constraints(candidate.metrics, spec.constraints, friction):
            result.best, adapted = index, candidate
            break
    assert adapted is not None
    scenario.composer.with_compliance(first.compliance)
    return result, adapted


def _without_penalties(scenario: Scenario, adapter: Adapter, result: AdaptationResult):
    """A second descent when the penalised one ended outside a constraint.

    An exterior penalty can lead the descent into a basin that it cannot leave at a small
    violation (the paper's Fig. 3 under ``zmp``: 4.6 mm past the heel), while lowering the
    objective alone reaches plans that meet every constraint (the ankle torque, hence the
    centre of pressure, falls with Q_peak). This descent lowers the objective alone, the
    constraints judging which of its steps are feasible; its result is kept when it found a
    feasible step, and a note says so.

    Returns:
        The result kept and the adapter that produced it.
    """
    free = replace(adapter, penalize=False, evaluations=0)
    second = free.run()
    if not second.adapted.feasible:
        return result, adapter
    second.evaluations += result.evaluations
    scenario.notes.append(
        "adaptation: the descent with the constraints' penalties ended outside "
        f"{', '.join(result.constraints)}; the descent on the objective alone met them: kept "
        f"(step {second.best} of {len(second.history) - 1})"
    )
    return second, free


REPLAN_TRIES = 3
"""Steps of the history re-planned at the run's step before reporting the best one anyway."""


def replan_order(result: AdaptationResult) -> list[int]:
    """The adapted step first, then the other feasible steps by their value (best first)."""
    key = "q_peak" if result.objective == "q_peak" else "effort"
    others = sorted(
        (i for i, h in enumerate(result.history) if h.feasible and i != result.best),
        key=lambda i: getattr(result.history[i], key),
    )
    return [result.best, *others] if result.adapted.feasible else [result.best]


def meets_constraints(metrics: dict, constraints, friction: float) -> bool:
    """Whether a plan's metrics satisfy the adaptation's dynamic constraints (and reach).

    The same tests as :meth:`pmp_pin.adaptation.Adapter.feasible`, on the reported plan.
    """
    if not metrics["reached"]:
        return False
    for key in ("com_min_margin_m", "rom_min_margin_rad"):
        if metrics.get(key) is not None and metrics[key] < 0:
            return False
    checks = {
        "zmp": lambda m: (
            (m["normal_force_min_n"] is None or m["normal_force_min_n"] > 0)
            and (m["zmp_min_margin_m"] is None or m["zmp_min_margin_m"] >= 0)
        ),
        "friction": lambda m: (
            (m["friction_max_ratio"] is None or m["friction_max_ratio"] <= friction)
            and not m["contact_infeasible_samples"]
        ),
        "effort": lambda m: m["effort_max_ratio"] is None or m["effort_max_ratio"] <= 1.0,
    }
    return all(checks[c](metrics) for c in constraints)
