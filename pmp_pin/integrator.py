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
with an error naming ``dt`` and the field responsible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .composer import Composer
from .errors import DivergenceError, PmpError

METHODS = ("implicit", "euler", "rk4")
"""Available methods; the first is the default."""

DEFAULT_DT = {"implicit": 5.0e-3, "euler": 1.0e-4, "rk4": 1.0e-4}
"""Default step [s] per method (the explicit ones at the paper's 0.1 ms)."""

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
        dt: Step [s] (> 0).
    """

    method: str = "implicit"
    dt: float | None = None

    def __post_init__(self):
        if self.method not in METHODS:
            from .errors import suggestion

            raise PmpError(
                f"unknown integrator {self.method!r}{suggestion(self.method, METHODS)}; "
                f"use one of {', '.join(METHODS)}"
            )
        if self.dt is None:
            object.__setattr__(self, "dt", DEFAULT_DT[self.method])
        if not (np.isfinite(self.dt) and self.dt > 0):
            raise PmpError(f"integrator dt must be > 0 s, got {self.dt}")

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
            else rk4_step(composer, q, t, dt)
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


def rk4_step(composer: Composer, q: np.ndarray, t: float, dt: float) -> np.ndarray:
    """Runge-Kutta 4 tangent step; leaves the composer's state at the last stage."""
    model = composer.robot.model
    k1 = composer.velocity(t)
    k2 = composer.velocity_at(pin.integrate(model, q, 0.5 * dt * k1), t + 0.5 * dt)
    k3 = composer.velocity_at(pin.integrate(model, q, 0.5 * dt * k2), t + 0.5 * dt)
    k4 = composer.velocity_at(pin.integrate(model, q, dt * k3), t + dt)
    return (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def check_step(composer: Composer, dq: np.ndarray, t: float, integrator: Integrator) -> None:
    """Raise :class:`DivergenceError` when a step is non-finite or a runaway.

    The message names the method, ``dt``, the time and the field whose ``C tau`` is largest at the
    current state (the field that blew up), and suggests a smaller ``dt``.
    """
    if np.abs(dq).max() <= MAX_STEP_RAD:  # False for NaN too
        return
    culprit, size = "?", -1.0
    with np.errstate(all="ignore"):
        for f in composer.fields:
            v = composer.compliance * f.torque(composer.state, t)
            norm = float(np.max(np.abs(v))) if np.all(np.isfinite(v)) else np.inf
            if norm > size:
                culprit, size = f.name, norm
    what = "a non-finite state" if not np.all(np.isfinite(dq)) else "a runaway step"
    hint = f"use a smaller integrator.dt (e.g. {integrator.dt / 10:g} s)"
    if integrator.method != "implicit":
        hint += " or integrator.method: implicit"
    raise DivergenceError(
        f"integration diverged at t = {t:.4f} s ({integrator.method}, dt = {integrator.dt:g} s): "
        f"{what}, driven by field {culprit!r}; {hint}",
        key="integrator.dt",
    )
