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

A :class:`SequenceTarget` chains such moves end to end (``task.sequence``): one bell per segment,
each starting where the previous one's target ended.
"""

from __future__ import annotations

from dataclasses import dataclass as plain_dataclass
from functools import cached_property

import numpy as np
from pydantic import ConfigDict, ValidationInfo, field_validator
from pydantic.dataclasses import dataclass

from .checks import number, vector
from .errors import TaskError
from .kernels.fields import rho_at

_ARRAYS = ConfigDict(arbitrary_types_allowed=True)
"""Dataclasses holding numpy arrays (each converted by its own validator)."""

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


def minimum_jerk_speed(t: np.ndarray, distance: float, duration: float) -> np.ndarray:
    """Speed of a minimum-jerk point-to-point motion [m/s] (zero outside ``[0, T]``).

    ``d / T * rho_dot(t / T)``: the bell peaks at ``T / 2`` with :data:`PEAK_SPEED_FACTOR` ``d / T``.

    Args:
        t: Time since the Go signal [s].
        distance: Distance covered [m].
        duration: Movement time T [s].
    """
    return distance / duration * np.asarray(rho_dot(np.asarray(t, dtype=float) / duration))


@dataclass(frozen=True, config=_ARRAYS)
class MovingTarget:
    """Minimum-jerk moving target from ``start`` to ``goal`` in ``duration`` seconds.

    Attributes:
        start: Start position [m], shape (k,).
        goal: Goal position [m], shape (k,).
        t0: Go signal time [s]; before it the target stays at ``start``.
        duration: Movement time T [s] (> 0).
    """

    start: np.ndarray
    goal: np.ndarray
    t0: float
    duration: float

    @field_validator("start", mode="before")
    @classmethod
    def _start(cls, start: object) -> np.ndarray:
        return vector("moving target start", start, error=TaskError)

    @field_validator("goal", mode="before")
    @classmethod
    def _goal(cls, goal: object, info: ValidationInfo) -> np.ndarray:
        return vector("moving target goal", goal, len(info.data["start"]), error=TaskError)

    @field_validator("t0", mode="before")
    @classmethod
    def _t0(cls, t0: object) -> float:
        return number("t0", t0, "s", error=TaskError)

    @field_validator("duration", mode="before")
    @classmethod
    def _duration(cls, duration: object) -> float:
        return number("duration", duration, "s", positive=True, error=TaskError)

    @cached_property
    def delta(self) -> np.ndarray:
        """``goal - start`` [m]."""
        return self.goal - self.start

    def progress(self, t: float) -> float:
        """``rho`` of the normalised time: 0 before the Go signal, 1 from ``t0 + T`` on."""
        return rho_at((t - self.t0) / self.duration)

    def phase(self, t: float | np.ndarray) -> float | np.ndarray:
        """Normalised time ``d = (t - t0) / T`` (of one time or an array of them)."""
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

    @property
    def pieces(self) -> tuple[MovingTarget, ...]:
        """The minimum-jerk pieces the target is the sum of: itself (see :class:`SequenceTarget`)."""
        return (self,)

    @property
    def ends(self) -> list[float]:
        """When each piece (and its hold) ends [s]: ``[t0 + T]``."""
        return [self.t0 + self.duration]

    def positions(self, t: np.ndarray) -> np.ndarray:
        """Target positions at the times ``t`` (N,) [m], shape (N, k) (vectorised)."""
        return self.start + np.outer(rho(self.phase(np.asarray(t, dtype=float))), self.delta)


@dataclass(frozen=True, config=_ARRAYS)
class Segment:
    """One segment of a sequence: a minimum-jerk move to ``goal`` (or by ``offset``), then a hold.

    Attributes:
        duration: Movement time of the segment [s] (> 0).
        goal: Absolute target [m], shape (k,), or None to use ``offset``.
        offset: Target relative to the previous segment's target (the first: to the start) [m].
        hold: Time the target stays at the segment's goal before the next segment starts [s].
    """

    duration: float
    goal: np.ndarray | None = None
    offset: np.ndarray | None = None
    hold: float = 0.0

    @field_validator("duration", mode="before")
    @classmethod
    def _duration(cls, duration: object) -> float:
        return number("segment duration", duration, "s", positive=True, error=TaskError)

    @field_validator("goal", "offset", mode="before")
    @classmethod
    def _vector(cls, value: object, info: ValidationInfo) -> np.ndarray | None:
        if value is None:
            return None
        return vector(f"segment {info.field_name}", value, error=TaskError)

    @field_validator("hold", mode="before")
    @classmethod
    def _hold(cls, hold: object) -> float:
        hold = number("segment hold", hold, "s", error=TaskError)
        if hold < 0:
            raise TaskError(f"segment hold must be >= 0 s, got {hold:g}")
        return hold

    def __post_init__(self):
        if (self.goal is None) == (self.offset is None):
            raise TaskError("a segment needs exactly one of goal (absolute target) and offset")


@plain_dataclass(frozen=True)
class SequenceTarget:
    """A piecewise minimum-jerk moving target: one bell per segment, end to end.

    Segment ``i`` moves from goal ``i - 1`` (the first: from ``start``) to goal ``i`` in ``T_i``,
    starting at ``t_i = t0 + sum_{j < i} (T_j + hold_j)``, so the target is the sum of the pieces'
    displacements ``p_mt(t) = start + sum_i (g_i - g_{i-1}) rho((t - t_i) / T_i)``: continuous, with
    a speed that is zero at every boundary (each bell starts and ends at rest).

    Attributes:
        start: Start position [m], shape (k,).
        pieces: One :class:`MovingTarget` per segment (``pieces[i].start`` is goal ``i - 1``).
        holds: Hold after each segment [s].
    """

    start: np.ndarray
    pieces: tuple[MovingTarget, ...]
    holds: tuple[float, ...]

    @classmethod
    def build(cls, start: np.ndarray, segments: list[Segment], t0: float) -> SequenceTarget:
        """The target through ``segments`` from ``start`` [m], the first starting at ``t0`` [s]."""
        start = vector("sequence start", start, error=TaskError)
        if not segments:
            raise TaskError("a sequence needs at least one segment")
        pieces, p, t = [], start, float(t0)
        for i, seg in enumerate(segments):
            goal = seg.goal if seg.goal is not None else p + seg.offset
            if len(goal) != len(start):
                raise TaskError(
                    f"segment {i} has {len(goal)} values, the start {len(start)} (one per task axis)"
                )
            pieces.append(MovingTarget(p, goal, t, seg.duration))
            p, t = pieces[-1].goal, t + seg.duration + seg.hold
        return cls(start, tuple(pieces), tuple(seg.hold for seg in segments))

    @property
    def goal(self) -> np.ndarray:
        """The last segment's goal [m]."""
        return self.pieces[-1].goal

    @property
    def goals(self) -> list[np.ndarray]:
        """Each segment's goal [m]."""
        return [p.goal for p in self.pieces]

    @property
    def t0(self) -> float:
        """Go signal of the first segment [s]."""
        return self.pieces[0].t0

    @property
    def delta(self) -> np.ndarray:
        """``goal - start`` [m]."""
        return self.goal - self.start

    @property
    def duration(self) -> float:
        """From the Go signal to the end of the last segment's hold [s]."""
        return self.pieces[-1].t0 + self.pieces[-1].duration + self.holds[-1] - self.t0

    @property
    def ends(self) -> list[float]:
        """Time each segment's hold ends (the next segment starts) [s]."""
        return [p.t0 + p.duration + h for p, h in zip(self.pieces, self.holds, strict=True)]

    def phase(self, t: float | np.ndarray) -> float | np.ndarray:
        """Normalised time of the whole sequence ``(t - t0) / duration``."""
        return (t - self.t0) / self.duration

    def position(self, t: float) -> np.ndarray:
        """Target position at time ``t`` [m]."""
        out = self.start.copy()
        for p in self.pieces:
            out += p.delta * p.progress(t)
        return out

    def positions(self, t: np.ndarray) -> np.ndarray:
        """Target positions at the times ``t`` (N,) [m], shape (N, k) (vectorised)."""
        t = np.asarray(t, dtype=float)
        out = np.broadcast_to(self.start, (len(t), len(self.start))).copy()
        for p in self.pieces:
            out += np.outer(rho(p.phase(t)), p.delta)
        return out

    def velocity(self, t: float) -> np.ndarray:
        """Target velocity at time ``t`` [m/s] (the pieces' bells do not overlap)."""
        return sum((p.velocity(t) for p in self.pieces), np.zeros(len(self.start)))

    def acceleration(self, t: float) -> np.ndarray:
        """Target acceleration at time ``t`` [m/s^2]."""
        return sum((p.acceleration(t) for p in self.pieces), np.zeros(len(self.start)))

    @property
    def distance(self) -> float:
        """Length of the target's path (the segments' straight lines) [m]."""
        return float(sum(p.distance for p in self.pieces))

    @property
    def peak_speed(self) -> float:
        """Largest of the segments' peak speeds [m/s]."""
        return max(p.peak_speed for p in self.pieces)
