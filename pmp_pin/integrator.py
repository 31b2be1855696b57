"""Time stepping of the PMP flow ``q_dot = C tau(q, t)`` on the configuration manifold.

Three methods, all at a fixed step ``dt`` and all through ``pin.integrate`` (so a floating base's
quaternion stays a rotation):

``euler``
    Explicit Euler, the paper's method and our *reference* at ``dt = 0.1 ms``.
``rk4``
    Classical Runge-Kutta 4 (the paper's alternative), the stages composed with ``pin.integrate``.
``implicit``
    Linearly-implicit (Rosenbrock-Euler) step: the torque is linearised around the current
    configuration, ``tau(q + dq) ~ tau - K dq`` with each field's stiffness ``K`` (``K_e J^T J`` for
    attractors, the walls' exact exponential derivatives), and ``(I + dt C K) dq = dt C tau`` is
    solved for the step. The time-dependent target is taken at the end of the step. It is stable
    for any ``dt`` on the stiff attractors and walls that make explicit Euler diverge, and with
    ``dt = 5 ms`` stays within a fraction of a millimetre of the reference hand path. Where the
    linearisation is poor (a stretched arm pulled by a far, unreachable target: the neglected
    ``dJ^T F`` term is large) a step that would move a joint by more than :data:`MAX_SUBSTEP_RAD`
    is split in halves, recursively, so the method stays robust without slowing ordinary runs.

The explicit methods keep the fixed step of the paper: when they blow up, :func:`check_step` stops
with an error naming ``dt`` and the field responsible. Every method is checked the same way, ``rk4``
at each of its stages (a stage that runs away is not evaluated), and the message says where: the
step of the plan, the stage, or the start posture's relaxation (:func:`divergence_message`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from pydantic import Field, ValidationInfo, field_validator
from pydantic.dataclasses import dataclass

from .composer import Composer
from .errors import ConfigError, DivergenceError
from .grid import DEFAULT_DT, METHODS
from .kernels.linalg import largest_abs

MAX_STEP_RAD = 1.0
"""A step that moves any coordinate by more than this [rad or m] is a runaway."""
MAX_SUBSTEP_RAD = 0.05
"""The implicit method splits a step that would move a coordinate by more than this [rad or m]."""
MAX_SPLITS = 12
"""The implicit method splits a step into at most 2**MAX_SPLITS substeps."""


@dataclass(frozen=True)
class Integrator:
    """A time-stepping method and its step.

    Attributes:
        method: One of :data:`METHODS`.
        dt: Step [s] (> 0; default: the method's, :data:`~pmp_pin.grid.DEFAULT_DT`).
    """

    method: str = "implicit"
    dt: float = Field(default=None, validate_default=True)

    @field_validator("method", mode="before")
    @classmethod
    def _known_method(cls, method: object) -> str:
        if not isinstance(method, str) or method not in METHODS:
            from .errors import suggestion

            hint = suggestion(method, METHODS) if isinstance(method, str) else ""
            raise ConfigError(
                f"unknown integrator {method!r}{hint}; use one of {', '.join(METHODS)}",
                key="integrator.method",
            )
        return method

    @field_validator("dt", mode="before")
    @classmethod
    def _positive_step(cls, dt: object, info: ValidationInfo) -> float:
        if dt is None:
            return DEFAULT_DT[info.data["method"]]
        if isinstance(dt, bool) or not isinstance(dt, int | float | np.floating | np.integer):
            raise ConfigError(
                f"integrator dt must be a number [s], got {dt!r}", key="integrator.dt"
            )
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"integrator dt must be > 0 s, got {dt}", key="integrator.dt")
        return float(dt)

    def step(
        self, composer: Composer, q: np.ndarray, t: float, dt: float | None = None
    ) -> np.ndarray:
        """Advance ``q`` from ``t`` to ``t + dt``; the composer's state must be at ``q``.

        Returns:
            The tangent step ``dq`` (shape (nv,)) such that ``q_next = pin.integrate(q, dq)``; the
            composer has recorded its velocity (:meth:`Composer.accept`).
        """
        dt = self.dt if dt is None else dt
        if self.method == "implicit":
            dq, largest = composer.implicit_step(t + dt, dt)
            if largest <= MAX_SUBSTEP_RAD:  # False for NaN too
                composer.accept(dq, dt)
                return dq
            return self._split(composer, q, t, dt, MAX_SPLITS)
        dq = (
            composer.euler_step(t, dt)[0]
            if self.method == "euler"
            else rk4_step(composer, q, t, dt, self)
        )
        composer.accept(dq, dt)
        return dq

    def _split(self, composer: Composer, q: np.ndarray, t: float, dt: float, depth: int):
        """Two implicit half steps (each split again if still too large)."""
        model = composer.robot.model
        q_mid = q
        for k in range(2):
            tk, h = t + k * 0.5 * dt, 0.5 * dt
            composer.state.update(q_mid)
            dq, largest = composer.implicit_step(tk + h, h)
            if not largest <= MAX_SUBSTEP_RAD and depth > 1:  # also when NaN
                dq = self._split(composer, q_mid, tk, h, depth - 1)
            check_step(composer, dq, tk, self)
            composer.accept(dq, h)
            q_mid = pin.integrate(model, q_mid, dq)
        composer.state.update(q_mid)
        return pin.difference(model, q, q_mid)


def rk4_step(
    composer: Composer, q: np.ndarray, t: float, dt: float, integrator: Integrator | None = None
) -> np.ndarray:
    """Runge-Kutta 4 tangent step; leaves the composer's state at the last stage.

    Every stage is checked like a whole step (:func:`check_step`): a stage that runs away stops the
    step before its state is evaluated, so a blow-up is reported as a divergence naming ``dt``.
    """
    model = composer.robot.model
    integrator = integrator or Integrator("rk4", dt)
    stages = ((0.5, t + 0.5 * dt), (0.5, t + 0.5 * dt), (1.0, t + dt))
    k = composer.euler_step(t, 1.0)[0]  # q_dot
    total = k.copy()
    for i, (share, ts) in enumerate(stages):
        stage = share * dt * k
        if not largest_abs(stage) <= MAX_STEP_RAD:  # also NaN
            check_step(composer, stage, ts - share * dt, integrator, stage=i + 1)
        composer.state.update(pin.integrate(model, q, stage))
        k = composer.euler_step(ts, 1.0)[0]
        total += (2.0 if i < 2 else 1.0) * k
    return (dt / 6.0) * total


def check_step(
    composer: Composer,
    dq: np.ndarray,
    t: float,
    integrator: Integrator,
    *,
    step: tuple[int, int] | None = None,
    stage: int | None = None,
    step_dt: float | None = None,
    phase: str | None = None,
) -> None:
    """Raise :class:`DivergenceError` when a step is non-finite or a runaway.

    Args:
        composer: The composer, its state where the step was evaluated.
        dq: The step (tangent vector).
        t: Time of the step [s].
        integrator: The run's method and step (named by the message).
        step: The step's number and the plan's steps, when known.
        stage: The Runge-Kutta stage (1-4), for ``rk4``.
        step_dt: The step actually taken, when it is not ``integrator.dt`` (the relaxation's).
        phase: ``"relaxation"`` while relaxing the start posture.
    """
    if largest_abs(dq) <= MAX_STEP_RAD:  # False for NaN too
        return
    what = "a non-finite state" if not np.all(np.isfinite(dq)) else "a runaway step"
    culprit, reason = _culprit(composer, t)
    details = {
        "t": float(t),
        "method": integrator.method,
        "dt": float(integrator.dt),
        "what": what,
        "culprit": culprit,
        "reason": reason,
        "step": step,
        "stage": stage,
        "step_dt": step_dt,
        "phase": phase,
    }
    raise DivergenceError(divergence_message(details), key="integrator.dt").with_details(details)


def _culprit(composer: Composer, t: float) -> tuple[str, str]:
    """The field responsible for a blow-up at the composer's state, and why.

    A field whose torque or stiffness is not finite there (an overflowing gain) is responsible;
    otherwise the one whose ``C tau`` is largest (the one that blew up). Returns ``("?", ...)``
    when the state itself is not finite (the posture it started from was not).
    """
    if not np.all(np.isfinite(composer.state.q)):
        return "?", "the configuration is not finite"
    culprit, size = "?", -1.0
    with np.errstate(all="ignore"):
        for f in composer.fields:
            try:
                tau, stiffness = f.linearize(composer.state, t)
            except (ZeroDivisionError, FloatingPointError, OverflowError):
                return f.name, "its torque cannot be evaluated there"
            if not np.all(np.isfinite(tau)):
                return f.name, "its torque is not finite"
            if not np.all(np.isfinite(stiffness)):
                return f.name, "its stiffness is not finite"
            norm = float(np.max(np.abs(composer.compliance * tau), initial=0.0))
            if norm > size:
                culprit, size = f.name, norm
    return culprit, ""


def divergence_message(details: dict) -> str:
    """The message of a :class:`DivergenceError` from its details (see :func:`check_step`)."""
    d = details
    run = f"{d['method']}, dt = {d['dt']:g} s"
    if d.get("phase") == "relaxation":
        inner = d.get("step_dt")
        where = "while relaxing the start posture"
        if inner is not None and inner != d["dt"]:
            where += f", at a relaxation step of {inner:g} s"
        where += f" (the run's integrator: {run})"
    else:
        where = f"at t = {d['t']:.4f} s"
        if d.get("step") is not None:
            where += f", step {d['step'][0]} of {d['step'][1]}"
        if d.get("stage") is not None and d["method"] == "rk4":
            where += f", stage {d['stage']} of 4"
        where += f" ({run})"
    text = f"integration diverged {where}: {d['what']}"
    if d["culprit"] != "?":
        text += f", driven by field {d['culprit']!r}"
    if d["reason"]:
        text += f" ({d['reason']})"
    if d["reason"].startswith("its"):  # an overflowing field: a smaller step cannot help
        return text + "; lower that field's gains"
    if d["reason"]:
        return text + "; check the start posture"
    hint = f"use a smaller integrator.dt (e.g. {d['dt'] / 10:g} s)"
    if d["method"] != "implicit":
        hint += " or integrator.method: implicit"
    return f"{text}; {hint}"
