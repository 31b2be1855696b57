"""Repulsion between pairs of geometries closer than an activation distance.

For each pair of a :class:`~pmp_pin.collision.DistanceSet` at signed distance ``d`` (coal, on
convex hulls) the field adds the barrier of :func:`~pmp_pin.collision.barrier`:

``U = sum_pairs G d_on (1 - d / d_on)^4 / 4``, ``tau = sum_pairs f(d) g``, ``f = G (1 - d / d_on)^3``

below the pair's activation distance ``d_on``, zero above; ``g = n^T (J_b(p_b) - J_a(p_a))`` is the
gradient of ``d`` (the force ``f n`` on ``b`` at its witness point, ``-f n`` on ``a`` at its), so
``tau = -dU/dq``. Its stiffness is the Gauss-Newton ``sum k(d) g g^T``, ``k = -df/dd >= 0``
(symmetric positive semi-definite): the implicit step takes the barrier implicitly.

**The start posture is at rest.** ``d_on = min(distance, d_0 / 2)`` with ``d_0`` the pair's distance
in the start posture: a pair that starts close (Talos' thighs in ``half_sitting``)
gets a shorter barrier and is not pushed before anything moves; a pair already in contact at the
start (``d_0 <= 0``: the model's own geometries overlap, as MoveIt's setup assistant finds for
"default" collisions) is left out and listed in :attr:`DistanceField.ignored`.

Subclasses choose the pairs: :class:`~pmp_pin.fields.self_collision.SelfCollisionField` and
:class:`~pmp_pin.fields.obstacles.ObstacleField`.
"""

from __future__ import annotations

import numpy as np

from ..checks import number
from ..collision import DistanceSet, barrier, repulsion
from ..robot import Robot
from ..state import RobotState
from .base import Field

START_SHARE = 0.5
"""A pair engages at most at this share of its start distance (the start posture stays at rest)."""

_NO_STIFFNESS = np.zeros((1, 1))


class DistanceField(Field):
    """Push apart pairs of geometries closer than an activation distance.

    Args:
        robot: The robot.
        distances: The pairs and their geometry.
        distance: Activation distance ``d_on`` [m] (> 0).
        gain: ``G``, the force at contact [N] (> 0).
        enabled: False: the field exerts nothing (its metric is still measured).
        name: Field name.
    """

    symmetric_stiffness = True
    metric = "min_distance_m"
    """Name of the plan's smallest distance in ``metrics.json``."""

    def __init__(
        self,
        robot: Robot,
        distances: DistanceSet,
        *,
        distance: float = 0.05,
        gain: float = 400.0,
        enabled: bool = True,
        name: str = "distance",
    ):
        self.robot = robot
        self.name = name
        self.distances = distances
        self.distance = number(f"{name} distance", distance, "m", positive=True)
        self.gain = number(f"{name} gain", gain, "N", positive=True)
        self.enabled = bool(enabled)
        self.d_on: np.ndarray | None = None
        """Activation distance of each pair [m] (P,), set at :meth:`start`; 0 for ignored pairs."""
        self.active: np.ndarray | None = None
        """Which pairs the field acts on (P,) bool (not in contact at the start)."""
        self.ignored: list[tuple[str, str]] = []
        """The pairs in contact at the start, as ``(a, b)`` names."""
        self._reach: np.ndarray | None = None
        self._started_at: np.ndarray | None = None
        self._scratch: RobotState | None = None

    # ------------------------------------------------------------------ start
    def start(self, state: RobotState, t0: float) -> None:
        """Measure every pair in the start posture and set its activation distance."""
        q = np.array(state.q)
        if self._started_at is not None and np.array_equal(q, self._started_at):
            return  # the same start posture (each plan of an adaptation): the same field
        ds = self.distances
        ds.place(state.data)
        d0 = np.full(ds.n_pairs, np.inf)
        near = ds.candidates(np.full(ds.n_pairs, 2.0 * self.distance)).copy()
        if len(near):
            d0[near] = ds.distances(near)[0]
        self.active = d0 > 0.0
        self.d_on = np.where(self.active, np.minimum(self.distance, START_SHARE * d0), 0.0)
        self._reach = np.where(self.active, self.d_on, -np.inf)
        self.ignored = [(ds.names[a], ds.names[b]) for a, b in ds.pairs[~self.active]]
        self._started_at = q

    def _started(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The activation distances, the active pairs and the broad phase's reach (started)."""
        if self.d_on is None or self.active is None or self._reach is None:
            raise self.not_started()
        return self.d_on, self.active, self._reach

    # ------------------------------------------------------------------ evaluation
    def _near(self, state: RobotState):
        """Indices, distances, witness points and normals of the pairs the broad phase keeps.

        A superset of the pairs within their activation distance (the others add nothing).
        """
        ds = self.distances
        ds.place(state.data)
        ks = ds.candidates(self._started()[2]).copy()
        return (ks, *ds.distances(ks))

    def _add(self, state, near, tau, stiffness) -> float:
        ks, d, p_a, p_b, normal = near
        ds = self.distances
        return repulsion(
            state.joint_jacobians,
            ds.cols,
            ds.col_ptr,
            ds.pairs,
            ks,
            d,
            p_a,
            p_b,
            normal,
            self.d_on,
            self.gain,
            tau,
            _NO_STIFFNESS if stiffness is None else stiffness,
            stiffness is not None,
            ds._jac,
        )

    def accumulate(self, state, t, tau, stiffness=None) -> None:
        """Add the pairs' repulsion and its Gauss-Newton stiffness."""
        self._started()
        if not self.enabled:
            return
        near = self._near(state)
        if len(near[0]):
            self._add(state, near, tau, stiffness)

    def potential(self, state: RobotState, t: float) -> float:
        """``sum G d_on (1 - d / d_on)^4 / 4`` over the pairs within ``d_on`` [J]."""
        d_on = self._started()[0]
        if not self.enabled:
            return 0.0
        ks, d, *_ = self._near(state)
        return float(sum(barrier(di, d_on[k], self.gain)[0] for k, di in zip(ks, d, strict=True)))

    # ------------------------------------------------------------------ reports
    def margin(self, state: RobotState) -> float | None:
        """The smallest signed distance over the field's pairs [m] (negative: they overlap)."""
        active = self._started()[1]
        self.distances.place(state.data)
        best, _ = self.distances.closest(active, self.distance)
        return best if np.isfinite(best) else None

    def closest_pair(self, state: RobotState) -> tuple[float, str, str] | None:
        """The smallest distance [m] and the names of its pair, or None without pairs."""
        active = self._started()[1]
        ds = self.distances
        ds.place(state.data)
        best, k = ds.closest(active, self.distance)
        if k < 0:
            return None
        a, b = ds.pairs[k]
        return best, ds.names[a], ds.names[b]

    def plan_metrics(self, trajectory, state: RobotState) -> dict:
        """The plan's smallest distance over its samples [m] and its pair (None without pairs).

        ``{metric: d_min, metric + "_pair": "<a>/<b>"}``, e.g. ``self_collision_min_distance_m``
        and ``self_collision_min_distance_pair``.
        """
        self._started()
        if self._scratch is None:
            self._scratch = RobotState(self.robot, with_com=False)
        best: tuple[float, str, str] | None = None
        for q in trajectory.q:
            found = self.closest_pair(self._scratch.update(q))
            if found is not None and (best is None or found[0] < best[0]):
                best = found
        pair = self.metric.removesuffix("_m") + "_pair"
        if best is None:
            return {self.metric: None, pair: None}
        return {self.metric: float(best[0]), pair: f"{best[1]}/{best[2]}"}

    def pair_label(self, a: str, b: str) -> str:
        """The ``limiting`` label of a pair of geometries named ``a`` and ``b``."""
        return f"{self.name}:{a}/{b}"

    def limit_label(self, state: RobotState, t: float, pull: np.ndarray) -> str:
        """The label of the pairs taking the largest share of the pull's power ``pull . tau``."""
        self._started()
        ds = self.distances
        ks, d, p_a, p_b, normal = self._near(state)
        scores: dict[str, float] = {}
        tau = np.zeros(self.robot.nv)
        for i, k in enumerate(ks):
            tau[:] = 0.0
            one = np.array([i], dtype=np.int64)
            self._add(state, (np.array([k]), d[one], p_a[one], p_b[one], normal[one]), tau, None)
            a, b = ds.pairs[k]
            label = self.pair_label(ds.names[a], ds.names[b])
            scores[label] = scores.get(label, 0.0) - float(pull @ tau)
        if not scores:
            return self.name
        return max(scores, key=lambda label: scores[label])
