"""The moving target of the PMP focal field: a terminal attractor in closed form.

The paper (eqs. 1-2) drives the moving target with ``dp_mt/dt = K_t (target - p_mt) Go(t)``,
``p_mt(t0) = p_e(t0)``. With the terminal-attractor Go signal of Zak (1988) as used in the PMP
literature, ``Go = rho_dot / (1 - rho)`` with the minimum-jerk ``rho(d) = 6 d^5 - 15 d^4 + 10 d^3``,
``d = (t - t0) / T`` and ``K_t = 1``, the equation integrates in closed form to

    p_mt(t) = p0 + (target - p0) rho(d),

a straight minimum-jerk path that arrives at exactly ``t0 + T`` whatever the distance, with a
bell-shaped speed that peaks at ``T/2`` with ``1.875 |target - p0| / T``. (The printed
``Go = rho / (1 - rho)`` lost the dot; it does not arrive at T.) The closed form also avoids
integrating the ``1 / (T - t)`` singularity of Go.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import number, vector
from .errors import TaskError
from .kernels import rho_at

PEAK_SPEED_FACTOR = 1.875
"""``max rho_dot = rho_dot(1/2) = 15/8``: the peak speed is ``1.875 d / T``."""


def rho(d: float | np.ndarray) -> float | np.ndarray:
    """Minimum-jerk time scaling ``6 d^5 - 15 d^4 + 10 d^3``, clipped to [0, 1] outside [0, 1].

    Vectorised; :func:`rho_at` is the same for one float (compiled: the focal field's hot path).
    """
    d = np.clip(d, 0.0, 1.0)
    return d**3 * (10.0 + d * (-15.0 + 6.0 * d))


def rho_dot(d: float | np.ndarray) -> float | np.ndarray:
    """Derivative of :func:`rho` with respect to ``d``: ``30 d^2 (1 - d)^2`` (0 outside)."""
    inside = (np.asarray(d) > 0.0) & (np.asarray(d) < 1.0)
    d = np.clip(d, 0.0, 1.0)
    return np.where(inside, 30.0 * d**2 * (1.0 - d) ** 2, 0.0)


def rho_ddot(d: float | np.ndarray) -> float | np.ndarray:
    """Second derivative of :func:`rho` with respect to ``d`` (0 outside (0, 1))."""
    inside = (np.asarray(d) > 0.0) & (np.asarray(d) < 1.0)
    d = np.clip(d, 0.0, 1.0)
    return np.where(inside, 60.0 * d * (1.0 - d) * (1.0 - 2.0 * d), 0.0)


def go_signal(d: float | np.ndarray) -> float | np.ndarray:
    """The terminal-attractor gain ``Go = rho_dot / (1 - rho)`` per unit of ``d`` (diverges at 1)."""
    d = np.asarray(d, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((d > 0) & (d < 1), rho_dot(d) / (1.0 - rho(d)), 0.0)


@dataclass(frozen=True)
class MovingTarget:
    """Minimum-jerk moving target from ``start`` to ``goal`` in ``duration`` seconds.

    Attributes:
        start: Start position [m], shape (k,).
        goal: Goal position [m], shape (k,).
        t0: Go signal time [s]; before it the target stays at ``start``.
        duration: Movement time T [s] (> 0).
        delta: ``goal - start`` [m] (derived).
    """

    start: np.ndarray
    goal: np.ndarray
    t0: float
    duration: float

    def __post_init__(self):
        start = vector("moving target start", self.start, error=TaskError)
        goal = vector("moving target goal", self.goal, len(start), error=TaskError)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "t0", number("t0", self.t0, "s", error=TaskError))
        duration = number("duration", self.duration, "s", positive=True, error=TaskError)
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "delta", goal - start)

    def progress(self, t: float) -> float:
        """``rho`` of the normalised time: 0 before the Go signal, 1 from ``t0 + T`` on."""
        return rho_at((t - self.t0) / self.duration)

    def phase(self, t: float) -> float:
        """Normalised time ``d = (t - t0) / T``."""
        return (t - self.t0) / self.duration

    def position(self, t: float) -> np.ndarray:
        """Target position at time ``t`` [m]."""
        d = (t - self.t0) / self.duration
        if d <= 0.0:
            return self.start
        if d >= 1.0:
            return self.goal
        return self.start + self.delta * rho_at(d)

    def velocity(self, t: float) -> np.ndarray:
        """Target velocity at time ``t`` [m/s]."""
        return (self.goal - self.start) * (rho_dot(self.phase(t)) / self.duration)

    def acceleration(self, t: float) -> np.ndarray:
        """Target acceleration at time ``t`` [m/s^2]."""
        return (self.goal - self.start) * (rho_ddot(self.phase(t)) / self.duration**2)

    @property
    def distance(self) -> float:
        """Straight-line distance from start to goal [m]."""
        return float(np.linalg.norm(self.goal - self.start))

    @property
    def peak_speed(self) -> float:
        """Peak speed of the target, reached at ``t0 + T/2`` [m/s]."""
        return PEAK_SPEED_FACTOR * self.distance / self.duration
