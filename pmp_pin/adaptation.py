"""Compliance adaptation (eq. 16): lower the peak joint torque by gradient descent on ``Cvec``.

The paper starts from ``Cvec = 1``, plans the motion, computes ``Q_peak = max |Q_i(t)|`` by inverse
dynamics, and follows the gradient of ``Q_peak`` with respect to ``Cvec``. Plain descent on the raw
max stalls (the max is not differentiable: its gradient jumps between joints and instants), and an
optimiser left free "wins" by not reaching. Our rule, documented here and in ``docs/method.md``:

* **Variables**: ``x = log Cvec`` per *group* of joints (each actuated dof by default, or named
  groups such as legs / torso / arms): steps are relative, Cvec stays positive.
* **Normalisation**: a common scale of Cvec barely changes the path but changes tracking. After each
  change Cvec is rescaled so that the smallest eigenvalue of the task mobility ``J C J^T`` at the
  start posture equals that of ``Cvec = 1``: the hand tracks as tightly as with all ones. Reported
  Cvec values are divided by their largest element.
* **Objective**: a smooth surrogate of the max, the log-sum-exp ``S = s T log sum exp(|Q| / (s T))``
  over joints and samples (``s`` = the initial Q_peak, ``T`` = ``temperature``), plus quadratic
  penalties that make the constraints part of the problem: final error above 80 % of the reach
  tolerance, CoM margin below zero, joint-range margin below zero. A plan that diverges is infeasible.
  With ``objective: effort`` the surrogate is that of the largest effort ratio ``|Q_i| / Q_max,i``
  instead (``s`` = the initial ratio): the figure that matters for actuators of unequal strength.
* **Dynamic constraints** (``constraints``: ``zmp``, ``friction``, ``effort``): an exterior
  quadratic penalty on each per-sample series, ``10 s sum_k max(0, e_k + 0.1)^2``, with the excess
  ``e_k`` in units of :data:`CONSTRAINT_UNITS` (ZMP margin below 0 in cm, ``|F_t| / F_n`` above
  ``mu`` in tenths of ``mu``, ``|Q_i| / Q_max,i`` above 1 in tenths): smooth in the plan, so its
  finite differences exist, and aiming 0.1 unit inside the limit. The reported step satisfies each
  listed constraint exactly, by the plan's own metrics (:mod:`pmp_pin.feasibility`).
* **Gradient**: finite differences in ``x`` (forward by default, central on request), each
  evaluation an independent plan, run on ``workers`` processes when asked: the result does not
  depend on the number of workers.
* **Step rule**: ``x <- x - a g / |g|_inf`` with a backtracking line search: the step is accepted when
  the objective decreases, otherwise ``a`` is halved (at most 5 times); after an accepted step ``a``
  grows by 1.5 (up to ``4 x step_size``).
* **Stopping**: after ``steps`` accepted steps, or when the line search fails. With constraints a
  failed search first retries (twice) with the difference step divided by 4: a forward difference
  that reaches into a penalty the iterate does not pay is not its slope.
* **Result**: the accepted iterate with the lowest true ``Q_peak`` (effort ratio with ``objective:
  effort``) that satisfies the constraints; when none does, the one with the lowest objective.

Everything is deterministic: same config, same history.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import multiprocessing
import os
import sys
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import DivergenceError
from .signals import signals_held


@dataclass(frozen=True)
class Outcome:
    """What one plan with a given compliance achieved.

    Attributes:
        q_peak: Peak |joint torque| [N m].
        surrogate: Smooth surrogate of the peak [N m] (without penalties).
        final_error: Final end-effector error [m].
        com_margin: Smallest CoM margin [m] (inf without a support).
        rom_margin: Smallest joint-range margin [rad] (inf without ranges).
        diverged: The plan blew up.
        effort: Largest effort ratio ``|Q_i| / Q_max,i`` (NaN without effort limits).
        effort_surrogate: Smooth surrogate of ``effort`` (NaN when not computed).
        zmp_margin: Smallest ZMP margin [m] (inf without a ground).
        normal_force: Smallest vertical ground reaction [N] (inf without a ground).
        friction_ratio: Largest ``|F_t| / F_n`` of the ground reaction (0 without a ground).
        contact_ok: The feet's wrench cones balance every sample.
        penalties: Per constraint name, ``sum_k max(0, e_k + 0.1)^2`` over its excess series (see
            :func:`constraint_penalty`).
    """

    q_peak: float
    surrogate: float
    final_error: float
    com_margin: float
    rom_margin: float
    diverged: bool = False
    effort: float = math.nan
    effort_surrogate: float = math.nan
    zmp_margin: float = math.inf
    normal_force: float = math.inf
    friction_ratio: float = 0.0
    contact_ok: bool = True
    penalties: dict[str, float] = field(default_factory=dict)

    @classmethod
    def failed(cls) -> Outcome:
        """The outcome of a plan that diverged."""
        inf = math.inf
        return cls(inf, inf, inf, -inf, -inf, True, inf, inf, -inf, -inf, inf, False)


FD_RETRIES = 2
"""With constraints, a failed line search retries this many times with shorter differences..."""
FD_RETRY_SHRINK = 4.0
"""...each time dividing the difference step by this."""
CONSTRAINTS = ("zmp", "friction", "effort")
"""The dynamic constraints the adaptation can take (``adaptation.constraints``)."""
CONSTRAINT_UNITS = {"zmp": 0.01, "friction": 0.1, "effort": 0.1}
"""Unit of each constraint's excess: 1 cm of ZMP margin, a tenth of ``mu``, a tenth of the effort
limit. A penalty of one unit squared weighs 10 x the objective's scale."""
PENALTY_WEIGHT = 10.0
"""Weight of a squared unit of violation, in the objective's scale (also the margins')."""
PENALTY_GUARD = 0.1
"""The penalties aim this many units inside each limit (1 mm of ZMP margin, 1 % of mu or effort)."""


def constraint_penalty(excess: np.ndarray) -> float:
    """``sum_k max(0, e_k + PENALTY_GUARD)^2`` of an excess series (units; <= 0 is feasible).

    Non-finite entries (a sample where the ground does not push) count as 10 units.
    """
    e = np.asarray(excess, dtype=float).ravel()
    e = np.where(np.isfinite(e), e, 10.0)
    return float(np.sum(np.maximum(0.0, e + PENALTY_GUARD) ** 2))


def constraint_excess(dynamics, friction: float) -> dict[str, np.ndarray]:
    """Per-sample excess of each constraint, in :data:`CONSTRAINT_UNITS` (<= 0 is feasible).

    Args:
        dynamics: The plan's :class:`~pmp_pin.feasibility.Dynamics`.
        friction: The ground's ``mu``.

    Returns:
        ``zmp``: ``-margin / 1 cm`` per sample; ``friction``: ``(|F_t| / F_n - mu) / (0.1 mu)``;
        ``effort``: ``(|Q_i| / Q_max,i - 1) / 0.1`` per sample and limited dof. A series the plan
        does not have (no ground, no effort limits) is empty.
    """
    empty = np.zeros(0)
    out = {"zmp": empty, "friction": empty, "effort": empty}
    if dynamics.zmp_margin is not None:
        out["zmp"] = -dynamics.zmp_margin / CONSTRAINT_UNITS["zmp"]
    if dynamics.friction_ratio is not None:
        out["friction"] = (dynamics.friction_ratio - friction) / (
            CONSTRAINT_UNITS["friction"] * friction
        )
    if dynamics.effort_ratio is not None:
        out["effort"] = (dynamics.effort_ratio - 1.0) / CONSTRAINT_UNITS["effort"]
    return out


@dataclass
class AdaptationStep:
    """One accepted step of the history."""

    step: int
    cvec: list[float]
    log_cvec: list[float]
    q_peak: float
    objective: float
    final_error: float
    com_margin: float
    rom_margin: float
    step_size: float
    evaluations: int
    effort: float = math.nan
    zmp_margin: float = math.inf
    friction_ratio: float = 0.0
    feasible: bool = True

    def as_dict(self) -> dict:
        """Plain-Python view for JSON."""
        return dict(vars(self))


@dataclass
class AdaptationResult:
    """The adaptation's history and its best feasible compliance.

    Attributes:
        history: Accepted iterates, the first being ``Cvec = 1``.
        best: Index in ``history`` of the adapted compliance.
        evaluations: Plans computed in all.
        stop_reason: Why the descent stopped.
        groups: Names of the adapted groups.
        gradients: The objective's gradient [N m per unit log C] per group at each iterate the
            descent stepped from (the first at ``Cvec = 1``).
        objective: What was lowered: ``q_peak`` or ``effort``.
        constraints: The dynamic constraints taken.
    """

    history: list[AdaptationStep]
    best: int
    evaluations: int
    stop_reason: str
    groups: list[str] = field(default_factory=list)
    gradients: list[list[float]] = field(default_factory=list)
    objective: str = "q_peak"
    constraints: list[str] = field(default_factory=list)

    @property
    def initial(self) -> AdaptationStep:
        """The starting point (Cvec = 1)."""
        return self.history[0]

    @property
    def adapted(self) -> AdaptationStep:
        """The adapted point."""
        return self.history[self.best]

    @property
    def reduction(self) -> float:
        """Relative Q_peak reduction from the initial to the adapted point."""
        return 1.0 - self.adapted.q_peak / self.initial.q_peak


def soft_peak(tau: np.ndarray, scale: float, temperature: float) -> float:
    """Log-sum-exp surrogate of ``max |tau|`` [N m], an upper bound within ``s T log N``."""
    z = np.abs(tau).ravel() / (scale * temperature)
    top = z.max()
    return float(scale * temperature * (top + np.log(np.exp(z - top).sum())))


@dataclass
class Adapter:
    """Gradient descent on log-compliance groups.

    Args:
        evaluate: Plans the motion for a full compliance vector (nv,) and returns an outcome.
        base: The compliance of ``Cvec = 1`` (nv,), base rows included.
        groups: Velocity indices of each group of actuated dofs.
        normalize: Rescales a compliance vector (see the module doc); identity if None.
        tolerance: Reach tolerance [m].
        steps: Accepted steps to take.
        step_size: Initial step in log-compliance.
        temperature: Of the log-sum-exp surrogate.
        gradient: ``"forward"`` or ``"central"`` differences.
        fd_step: Difference step in log-compliance.
        workers: Processes for the difference evaluations (1 = in this process).
        min_compliance: Lower bound of a group's compliance relative to the largest.
        objective: ``"q_peak"`` (the paper) or ``"effort"`` (the largest effort ratio).
        constraints: Dynamic constraints of :data:`CONSTRAINTS` the result must satisfy.
        friction: The ground's ``mu`` (the ``friction`` constraint).
        progress: Called after each accepted step with (step, q_peak).
    """

    evaluate: Callable[[np.ndarray], Outcome]
    base: np.ndarray
    groups: list[np.ndarray]
    normalize: Callable[[np.ndarray], np.ndarray] | None = None
    tolerance: float = 1.0e-3
    steps: int = 15
    step_size: float = 0.5
    temperature: float = 0.02
    gradient: str = "forward"
    fd_step: float = 0.02
    workers: int = 1
    min_compliance: float = 1.0e-5
    group_names: Sequence[str] = ()
    objective_name: str = "q_peak"
    constraints: Sequence[str] = ()
    friction: float = 0.7
    progress: Callable[[int, float], None] | None = None
    evaluations: int = 0
    penalize: bool = True
    """Add the constraints' penalties to the objective (False: the constraints only judge which
    steps are feasible, the descent lowers the objective alone)."""

    def __post_init__(self):
        if self.objective_name not in ("q_peak", "effort"):
            raise ValueError(f"objective must be 'q_peak' or 'effort', got {self.objective_name!r}")
        unknown = [c for c in self.constraints if c not in CONSTRAINTS]
        if unknown:
            raise ValueError(f"unknown constraints {unknown}: use {', '.join(CONSTRAINTS)}")

    def compliance(self, x: np.ndarray) -> np.ndarray:
        """The compliance vector (nv,) for log-group values ``x``."""
        c = self.base.copy()
        for idx, value in zip(self.groups, x, strict=True):
            c[idx] = self.base[idx] * math.exp(value)
        return self.normalize(c) if self.normalize is not None else c

    def _clip(self, x: np.ndarray) -> np.ndarray:
        floor = math.log(self.min_compliance)
        return np.maximum(x, x.max() + floor)

    def value(self, out: Outcome) -> float:
        """The true value the adaptation lowers: ``Q_peak`` [N m] or the largest effort ratio."""
        return out.q_peak if self.objective_name == "q_peak" else out.effort

    def objective(self, out: Outcome, scale: float) -> float:
        """Surrogate plus constraint penalties (in the objective's unit); inf for a diverged plan.

        Args:
            out: The plan's outcome.
            scale: The objective's scale: the initial ``Q_peak`` [N m] or effort ratio.
        """
        surrogate = out.surrogate if self.objective_name == "q_peak" else out.effort_surrogate
        if out.diverged or not math.isfinite(surrogate):
            return math.inf
        penalty = 0.0
        err_excess = max(0.0, out.final_error - 0.8 * self.tolerance) / self.tolerance
        penalty += PENALTY_WEIGHT * err_excess**2
        penalty += PENALTY_WEIGHT * (max(0.0, -out.com_margin) / 0.01) ** 2
        penalty += PENALTY_WEIGHT * (max(0.0, -out.rom_margin) / 0.01) ** 2
        for name in self.constraints if self.penalize else ():
            penalty += PENALTY_WEIGHT * out.penalties.get(name, 0.0)
        return surrogate + scale * penalty

    def feasible(self, out: Outcome) -> bool:
        """Whether a plan reached, kept every margin and satisfies the dynamic constraints.

        ``zmp``: the ground pushes up at every sample and the ZMP margin is >= 0; ``friction``:
        ``|F_t| / F_n <= mu`` and the feet's cones balance every sample; ``effort``: no effort
        ratio above 1. With all three, this is the plan's ``dynamically_feasible``.
        """
        if (
            out.diverged
            or out.final_error > self.tolerance
            or out.com_margin < 0
            or out.rom_margin < 0
        ):
            return False
        checks = {
            "zmp": out.normal_force > 0 and out.zmp_margin >= 0,
            "friction": out.friction_ratio <= self.friction and out.contact_ok,
            "effort": not out.effort > 1.0,
        }
        return all(checks[name] for name in self.constraints)

    def _run_many(self, points: list[np.ndarray]) -> list[Outcome]:
        comps = [self.compliance(p) for p in points]
        self.evaluations += len(comps)
        pool = getattr(self, "_pool", None)
        if pool is not None and len(comps) > 1:
            return pool.map(_evaluate_global, comps, chunksize=1)
        return [_safe_evaluate(self.evaluate, c) for c in comps]

    def run(self) -> AdaptationResult:
        """Descend from ``Cvec = 1`` (on ``workers`` forked processes when > 1)."""
        global _EVALUATE
        if self.workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():
            return self._descend()
        _EVALUATE = self.evaluate
        _resolve_prctl()  # in the parent: a forked worker must not load libraries
        self._pool = None
        try:
            with signals_held():  # an interrupt while forking is delivered once the pool exists
                self._pool = multiprocessing.get_context("fork").Pool(self.workers, _worker_init)
            return self._descend()
        finally:
            with signals_held():  # and never cuts the workers' end short
                if self._pool is not None:
                    _end_pool(self._pool)
                self._pool = None
                _EVALUATE = None

    def _descend(self) -> AdaptationResult:
        n = len(self.groups)
        x = np.zeros(n)
        (out,) = self._run_many([x])
        if out.diverged:
            raise DivergenceError("the plan with Cvec = 1 diverged; adaptation cannot start")
        scale = self.value(out)
        if not (math.isfinite(scale) and scale > 0):
            raise DivergenceError(
                f"the plan with Cvec = 1 has {self.objective_name} = {scale}: nothing to lower"
            )
        value = self.objective(out, scale)
        history = [self._entry(0, x, out, value, self.step_size)]
        best = 0
        alpha = self.step_size
        reason = f"{self.steps} steps done"
        accepted = 0
        h = self.fd_step
        gradients: list[list[float]] = []
        while accepted < self.steps:
            grad = self._gradient(x, value, scale, h)
            gradients.append([float(g) for g in grad])
            norm = float(np.max(np.abs(grad)))
            if not math.isfinite(norm) or norm == 0.0:
                reason = "zero or undefined gradient"
                break
            direction = grad / norm
            start_alpha = alpha
            for _ in range(6):
                trial = self._clip(x - alpha * direction)
                (trial_out,) = self._run_many([trial])
                trial_value = self.objective(trial_out, scale)
                if trial_value < value:
                    break
                alpha *= 0.5
            else:
                # A forward difference that reaches into a constraint's penalty is not the slope
                # at the iterate (the penalty is zero there): retry with shorter differences.
                if self.constraints and h > self.fd_step / FD_RETRY_SHRINK**FD_RETRIES * 1.5:
                    h /= FD_RETRY_SHRINK
                    alpha = start_alpha
                    continue
                reason = "line search found no decrease"
                break
            h = self.fd_step
            x, out, value = trial, trial_out, trial_value
            accepted += 1
            history.append(self._entry(accepted, x, out, value, alpha))
            if self._better(history[-1], history[best]):
                best = len(history) - 1
            if self.progress is not None:
                self.progress(accepted, out.q_peak)
            alpha = min(1.5 * alpha, 4.0 * self.step_size)
        return AdaptationResult(
            history,
            best,
            self.evaluations,
            reason,
            list(self.group_names),
            gradients=gradients,
            objective=self.objective_name,
            constraints=list(self.constraints),
        )

    def _better(self, new: AdaptationStep, best: AdaptationStep) -> bool:
        """Whether step ``new`` replaces ``best`` as the result.

        A feasible step beats an infeasible one; among feasible ones the lower true value wins,
        among infeasible ones the lower objective.
        """
        if new.feasible != best.feasible:
            return new.feasible
        if new.feasible:
            key = "q_peak" if self.objective_name == "q_peak" else "effort"
            return getattr(new, key) < getattr(best, key)
        return new.objective < best.objective

    def _gradient(self, x: np.ndarray, value: float, scale: float, h: float) -> np.ndarray:
        eye = np.eye(len(x))
        if self.gradient == "central":
            outs = self._run_many([x + h * e for e in eye] + [x - h * e for e in eye])
            vals = np.array([self.objective(o, scale) for o in outs])
            n = len(x)
            return (vals[:n] - vals[n:]) / (2 * h)
        outs = self._run_many([x + h * e for e in eye])
        vals = np.array([self.objective(o, scale) for o in outs])
        return (vals - value) / h

    def _entry(self, step: int, x: np.ndarray, out: Outcome, value: float, alpha: float):
        c = self.compliance(x)
        cvec = np.array([c[idx].mean() for idx in self.groups])
        cvec = cvec / cvec.max()
        return AdaptationStep(
            step=step,
            cvec=[float(v) for v in cvec],
            log_cvec=[float(v) for v in x],
            q_peak=float(out.q_peak),
            objective=float(value),
            final_error=float(out.final_error),
            com_margin=float(out.com_margin),
            rom_margin=float(out.rom_margin),
            step_size=float(alpha),
            evaluations=self.evaluations,
            effort=float(out.effort),
            zmp_margin=float(out.zmp_margin),
            friction_ratio=float(out.friction_ratio),
            feasible=self.feasible(out),
        )


MAX_DEFAULT_WORKERS = 8
"""Most processes :func:`default_workers` gives (``adaptation.workers`` unset)."""


def default_workers() -> int:
    """Processes for the gradient's plans: the available cores, at most :data:`MAX_DEFAULT_WORKERS`."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(MAX_DEFAULT_WORKERS, cores))


_EVALUATE: Callable[[np.ndarray], Outcome] | None = None
"""The evaluator seen by forked workers (set just before the pool forks)."""


POOL_GRACE_S = 2.0
"""How long ending the pool waits for its workers before it kills them [s]."""
_PR_SET_PDEATHSIG = 1
_PRCTL: Callable | None = None


def _resolve_prctl() -> None:
    global _PRCTL
    if _PRCTL is None and sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            _PRCTL = ctypes.CDLL(None, use_errno=True).prctl


def _end_pool(pool) -> None:
    """Terminate the pool's workers; kill those still running after :data:`POOL_GRACE_S`.

    ``Pool.terminate`` waits for each worker to end; a worker that cannot (it died holding the
    task queue's lock, or is stuck in compiled code) would keep it waiting forever, so it runs in
    a helper thread, and what is left after the grace time is killed (the helper is abandoned if
    even that does not free it).
    """
    ender = threading.Thread(target=pool.terminate, name="pmp-pin-end-pool", daemon=True)
    ender.start()
    ender.join(POOL_GRACE_S)
    if ender.is_alive():
        for worker in list(getattr(pool, "_pool", [])):
            with contextlib.suppress(OSError, ValueError):
                worker.kill()
        ender.join(POOL_GRACE_S)
    if not ender.is_alive():
        pool.join()


def _worker_init() -> None:
    """Workers leave signals to the parent: SIGINT ignored, SIGTERM ends them quietly.

    SIGTERM ends a worker by raising ``SystemExit`` rather than by the default action, so a
    worker that holds the pool's queue lock (reading its next task) lets go of it on the way out:
    killed outright it would keep it forever, and ``Pool.terminate`` in the parent would wait for
    it forever (a SIGTERM sent to the whole process group hits the workers too).
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _worker_exit)
    if _PRCTL is not None:  # and SIGTERM when the parent is gone: no orphan waits forever
        _PRCTL(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _worker_exit(signum, frame):
    raise SystemExit(0)


def _evaluate_global(c: np.ndarray) -> Outcome:
    assert _EVALUATE is not None  # set before the pool forks
    return _safe_evaluate(_EVALUATE, c)


def _safe_evaluate(evaluate: Callable[[np.ndarray], Outcome], c: np.ndarray) -> Outcome:
    try:
        return evaluate(c)
    except DivergenceError:
        return Outcome.failed()
