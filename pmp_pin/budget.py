"""How much work a run is, estimated from its settings before it starts, and the limits on it.

A plan integrates ``(duration + settle) / dt`` steps after relaxing its start posture, and keeps one
sample every ``record_dt``; an adaptation plans again about ``steps x (groups + 2)`` times. A typo
(``dt: 1e-9``, a duration in milliseconds) would otherwise run for hours or fill the memory, so the
estimate is compared with :data:`MAX_STEPS` and :data:`MAX_SAMPLES` when a config is loaded (and
again when :func:`pmp_pin.simulate` starts), and a run above them is refused, naming the setting
that makes it long. ``pmp-pin run/validate --max-steps N`` (``max_steps=`` in Python) raises the step
limit for a run that really needs more.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from .errors import LimitError
from .grid import RELAX_DT, RELAX_GROWTH, RELAX_MAX_TIME, SETTLE_TIME

MAX_STEPS = 5_000_000
"""Integration steps a run may take in all (each plan's relaxation included, and every plan of an
adaptation): a few minutes of planning (10-60 us per step, planar body to Talos). The paper's own
reference, explicit Euler at 0.1 ms with 15 adaptation steps on the planar body, is ~1.4e6."""
MAX_SAMPLES = 100_000
"""Samples one plan may record (each holds q, v, a, the frames and every field's torque)."""

REFERENCE_TIME = 1.0
"""[s] the movement time the estimates compare ``duration + settle`` with to blame a key."""

ADAPTATION_LINE_SEARCH = 2
"""Plans the estimate counts per adaptation step for the line search (1 to 6, mostly 1 or 2)."""

PLAN_KEYS = {
    "duration": "task.duration",
    "settle": "task.settle",
    "dt": "integrator.dt",
    "record_dt": "integrator.record_dt",
}
"""The config keys of a plan's settings, for messages (:func:`pmp_pin.simulate` names its
arguments instead)."""


def check_max_steps(max_steps: object, key: str = "max_steps") -> int:
    """``max_steps`` as a positive int (``1e7`` is accepted as a whole number).

    Raises:
        LimitError: for anything else, naming ``key``.
    """
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | float):
        raise LimitError(f"must be a whole number of steps >= 1, got {max_steps!r}", key=key)
    if not (math.isfinite(max_steps) and max_steps >= 1 and float(max_steps).is_integer()):
        raise LimitError(f"must be a whole number of steps >= 1, got {max_steps!r}", key=key)
    return int(max_steps)


def relaxation_steps(dt: float) -> int:
    """Steps of a start posture's relaxation before a plan at ``dt`` [s] (an upper estimate).

    The implicit steps grow from ``RELAX_DT`` by ``RELAX_GROWTH`` up to ``RELAX_MAX_TIME`` of flow,
    come back down to ``dt``, then at least 5 steps (and ``SETTLE_TIME``) of the run's own method
    settle the fast modes (see :func:`pmp_pin.simulate.relax`).
    """
    growth = math.ceil(math.log(RELAX_MAX_TIME / RELAX_DT + 1, RELAX_GROWTH))
    down = max(0, math.ceil(math.log(max(RELAX_MAX_TIME / dt, 1.0), RELAX_GROWTH)))
    return growth + down + max(5, math.ceil(SETTLE_TIME / dt))


def plan_steps(duration: float, settle: float, dt: float, *, relax: bool = True) -> int:
    """Integration steps of one plan: the motion, the steps around it, and the relaxation."""
    steps = max(1, math.ceil((duration + settle) / dt - 1e-9)) + 2
    return steps + (relaxation_steps(dt) if relax else 0)


def plan_samples(duration: float, settle: float, dt: float, record_dt: float) -> int:
    """Samples one plan records (every ``record_dt`` rounded to whole steps, and the last)."""
    n_steps = max(1, math.ceil((duration + settle) / dt - 1e-9))
    every = max(1, round(record_dt / ((duration + settle) / n_steps)))  # as simulate() rounds
    return n_steps // every + 1 + (1 if n_steps % every else 0)  # the last step is always one


def check_plan(
    duration: float,
    settle: float,
    dt: float,
    record_dt: float,
    *,
    default_dt: float,
    default_record_dt: float,
    max_steps: int = MAX_STEPS,
    relax: bool = True,
    keys: Mapping[str, str] = PLAN_KEYS,
) -> int:
    """Refuse a plan above the limits, blaming the setting that makes it long.

    Args:
        duration: Movement time T [s].
        settle: Extra time after T [s].
        dt: Integration step [s].
        record_dt: Sample spacing asked for [s].
        default_dt: The method's default step [s] (a step far below it is blamed first).
        default_record_dt: The default sample spacing [s].
        max_steps: The step limit.
        relax: Whether the plan relaxes its start posture (the adaptation's plans reuse one).
        keys: How messages name ``duration``, ``settle``, ``dt`` and ``record_dt``.

    Returns:
        The estimated integration steps.

    Raises:
        LimitError: above :data:`MAX_STEPS` (``max_steps``) steps or :data:`MAX_SAMPLES` samples.
    """
    total = duration + settle
    steps = plan_steps(duration, settle, dt, relax=relax)
    time_key = keys["duration"] if duration >= settle else keys["settle"]
    span = f"{total:g} s of motion" + (
        f" ({keys['duration']} {duration:g} s + {keys['settle']} {settle:g} s)" if settle else ""
    )
    if steps > max_steps:
        key = keys["dt"] if default_dt / dt >= total / REFERENCE_TIME else time_key
        raise LimitError(
            f"{span} at {keys['dt']} = {dt:g} s is about {steps:.2g} integration steps"
            + (" (its relaxation included)" if relax else "")
            + f", above the limit of {max_steps:.2g}; use a larger {keys['dt']} or a shorter plan, or pass "
            "--max-steps N (max_steps= in Python)",
            key=key,
        )
    samples = plan_samples(duration, settle, dt, record_dt)
    if samples > MAX_SAMPLES:
        rate = default_record_dt / max(record_dt, dt)
        key = keys["record_dt"] if rate >= total / REFERENCE_TIME else time_key
        raise LimitError(
            f"{span} recorded every {max(record_dt, dt):g} s is about {samples:.2g} samples, above "
            f"the limit of {MAX_SAMPLES:.2g}; use a larger {keys['record_dt']}",
            key=key,
        )
    return steps


def adaptation_plans(steps: int, groups: int, gradient: str = "forward") -> int:
    """Plans an adaptation of ``steps`` steps over ``groups`` groups makes (an estimate).

    Each step evaluates the gradient (``groups`` plans, twice as many for central differences) and
    a line search (:data:`ADAPTATION_LINE_SEARCH` plans); the first plan starts the descent.
    """
    per_gradient = groups * (2 if gradient == "central" else 1)
    return 1 + steps * (per_gradient + ADAPTATION_LINE_SEARCH)


def check_run(
    plan: int,
    inner: int,
    adaptation_steps: int,
    groups: int,
    gradient: str,
    *,
    max_steps: int = MAX_STEPS,
) -> int:
    """Refuse an adaptation whose plans add up to more than ``max_steps`` integration steps.

    Args:
        plan: Steps of a plan at the run's step, relaxation included (made twice: the initial plan
            and the adapted one).
        inner: Steps of one of the descent's plans (at ``adaptation.dt``, no relaxation).
        adaptation_steps: ``adaptation.steps``.
        groups: Compliance groups adapted.
        gradient: ``adaptation.gradient``.
        max_steps: The step limit.

    Returns:
        The estimated integration steps of the run.

    Raises:
        LimitError: naming ``adaptation.steps``.
    """
    plans = adaptation_plans(adaptation_steps, groups, gradient)
    total = 2 * plan + plans * inner
    if total > max_steps:
        finer = inner > plan  # the descent's step is finer than the run's: adaptation.dt
        raise LimitError(
            f"{adaptation_steps} steps over {groups} groups are about {plans} plans of "
            f"{inner:.2g} integration steps, {total:.2g} in all, above the limit of "
            f"{max_steps:.2g}; use fewer adaptation.steps or groups, a larger adaptation.dt, or "
            "pass --max-steps N (max_steps= in Python)",
            key="adaptation.dt" if finer else "adaptation.steps",
        )
    return total
