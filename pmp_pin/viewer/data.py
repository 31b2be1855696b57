"""The arrays a scene animates, from a planned :class:`~pmp_pin.simulate.Trajectory` or a saved run.

:class:`SceneData` is the single input of the exporter: a live run and a run folder's
``trajectory.npz`` both become one, so both go through the same code (:func:`pmp_pin.viewer.export`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .errors import ViewerError

REQUIRED_KEYS = ("t", "q", "p_ee", "p_target", "com", "goal", "start", "task_axes")
"""Keys of ``trajectory.npz`` the viewer reads (``support_vertices`` / ``support_axes`` optional)."""
EFFECTOR_KEYS = ("effector_p", "effector_p_target", "effector_goal")
"""Optional keys of several effectors (and ``effector_segment_goals``: the sequences' targets)."""


@dataclass(frozen=True)
class SceneData:
    """One planned motion, as arrays.

    Attributes:
        t: Sample times [s], shape (N,), increasing.
        q: Configurations, shape (N, nq).
        p_ee: End-effector along the task axes [m], shape (N, k).
        p_target: Moving target along the task axes [m], shape (N, k).
        com: Centre of mass in the world [m], shape (N, 3).
        goal: Final target along the task axes [m], shape (k,).
        start: End-effector start along the task axes [m], shape (k,).
        task_axes: World axes of the task coordinates, e.g. ``(1, 2)``.
        support_vertices: Support boundary in ground coordinates [m], shape (V, dim), or None.
        support_axes: World axes of the ground coordinates, e.g. ``(1,)`` or ``(0, 1)``, or None.
        name: Title of the scene (the run's name).
        source: Where the arrays came from, for error messages (a file, or None).
        effector_p: Every effector along the task axes [m], shape (E, N, k), or None (one
            effector: ``p_ee``). The first is ``p_ee``'s.
        effector_p_target: Their moving targets [m], shape (E, N, k), or None.
        effector_goal: Their final targets [m], shape (E, k), or None.
        segment_goals: The targets of a sequence's segments [m], shape (S, k), or None.
        obstacles: The run's obstacles (:class:`pmp_pin.obstacles.Obstacle`), drawn as they are.
        plan: Which plan the motion is (``adapted Cvec plan``), or None: the page's title and
            legend say it.
    """

    t: np.ndarray
    q: np.ndarray
    p_ee: np.ndarray
    p_target: np.ndarray
    com: np.ndarray
    goal: np.ndarray
    start: np.ndarray
    task_axes: tuple[int, ...]
    support_vertices: np.ndarray | None = None
    support_axes: tuple[int, ...] | None = None
    name: str = "scene"
    source: str | None = None
    effector_p: np.ndarray | None = None
    effector_p_target: np.ndarray | None = None
    effector_goal: np.ndarray | None = None
    segment_goals: np.ndarray | None = None
    obstacles: tuple = ()
    plan: str | None = None

    def __post_init__(self):
        def fail(message: str):
            raise ViewerError(message, file=self.source)

        for key in ("t", "q", "p_ee", "p_target", "com", "goal", "start"):
            value = np.asarray(getattr(self, key), dtype=float)
            if not np.all(np.isfinite(value)):
                fail(f"{key} has non-finite values")
            object.__setattr__(self, key, value)
        axes = tuple(int(a) for a in np.atleast_1d(self.task_axes))
        if not axes or any(a not in (0, 1, 2) for a in axes) or len(set(axes)) != len(axes):
            fail(f"task_axes must be distinct world axes 0, 1, 2, got {axes}")
        object.__setattr__(self, "task_axes", axes)
        n, k = len(self.t), len(axes)
        if self.t.ndim != 1 or n == 0:
            fail(f"t must be a non-empty 1D array of times, got shape {self.t.shape}")
        if np.any(np.diff(self.t) <= 0):
            fail("t must be strictly increasing")
        expected = {"q": (n, None), "p_ee": (n, k), "p_target": (n, k), "com": (n, 3)}
        for key, (rows, cols) in expected.items():
            shape = getattr(self, key).shape
            if len(shape) != 2 or shape[0] != rows or (cols is not None and shape[1] != cols):
                want = f"({rows}, {'nq' if cols is None else cols})"
                fail(
                    f"{key} has shape {shape}, expected {want} for {n} samples and task axes {axes}"
                )
        for key in ("goal", "start"):
            if getattr(self, key).shape != (k,):
                fail(f"{key} has shape {getattr(self, key).shape}, expected ({k},)")
        self._check_support(fail)
        self._check_effectors(fail, n, k)
        object.__setattr__(self, "obstacles", tuple(self.obstacles))

    def _check_effectors(self, fail, n: int, k: int) -> None:
        given = [key for key in EFFECTOR_KEYS if getattr(self, key) is not None]
        if given and len(given) != len(EFFECTOR_KEYS):
            fail(f"{', '.join(EFFECTOR_KEYS)} come together (given: {', '.join(given)})")
        for key in (*given, "segment_goals"):
            value = getattr(self, key)
            if value is None:
                continue
            value = np.asarray(value, dtype=float)
            if not np.all(np.isfinite(value)):
                fail(f"{key} has non-finite values")
            object.__setattr__(self, key, value)
        if given:
            e = len(self.effector_goal)
            for key, shape in (
                ("effector_p", (e, n, k)),
                ("effector_p_target", (e, n, k)),
                ("effector_goal", (e, k)),
            ):
                if getattr(self, key).shape != shape:
                    fail(f"{key} has shape {getattr(self, key).shape}, expected {shape}")
        if self.segment_goals is not None and (
            self.segment_goals.ndim != 2 or self.segment_goals.shape[1] != k
        ):
            fail(f"segment_goals has shape {self.segment_goals.shape}, expected (S, {k})")

    def _check_support(self, fail) -> None:
        if (self.support_vertices is None) != (self.support_axes is None):
            fail("support_vertices and support_axes come together (one is missing)")
        if self.support_vertices is None:
            return
        verts = np.atleast_2d(np.asarray(self.support_vertices, dtype=float))
        axes = tuple(int(a) for a in np.atleast_1d(self.support_axes))
        if not axes or any(a not in (0, 1, 2) for a in axes) or len(set(axes)) != len(axes):
            fail(f"support_axes must be distinct world axes 0, 1, 2, got {axes}")
        if verts.ndim != 2 or verts.shape[1] != len(axes) or not np.all(np.isfinite(verts)):
            fail(f"support_vertices has shape {verts.shape}, expected (V, {len(axes)}) finite")
        object.__setattr__(self, "support_vertices", verts)
        object.__setattr__(self, "support_axes", axes)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_trajectory(
        cls, trajectory, task_axes, support=None, *, name: str = "scene", obstacles=()
    ) -> SceneData:
        """Arrays of a planned motion.

        Args:
            trajectory: A :class:`pmp_pin.simulate.Trajectory` (or anything with its ``t``, ``q``,
                ``p_ee``, ``p_target``, ``com``, ``goal`` and ``start``).
            task_axes: World axes of the task coordinates (``robot.task_axes``).
            support: A :class:`pmp_pin.support.Support`, or None.
            name: Title of the scene.
            obstacles: The run's obstacles.

        Raises:
            ViewerError: for a ``trajectory`` without those arrays.
        """
        missing = [k for k in ("t", "q", "p_ee", "p_target", "com") if not hasattr(trajectory, k)]
        if missing:
            raise ViewerError(
                f"SceneData.from_trajectory needs a Trajectory (simulate()), got "
                f"{type(trajectory).__name__} without {', '.join(missing)}"
            )
        return cls(
            t=trajectory.t,
            q=trajectory.q,
            p_ee=trajectory.p_ee,
            p_target=trajectory.p_target,
            com=trajectory.com,
            goal=trajectory.goal,
            start=trajectory.start,
            task_axes=tuple(task_axes),
            support_vertices=None if support is None else support.vertices,
            support_axes=None if support is None else tuple(support.axes),
            name=name,
            **_effector_fields(getattr(trajectory, "effectors", ())),
            obstacles=tuple(obstacles),
        )

    @classmethod
    def from_arrays(
        cls,
        arrays: Mapping[str, np.ndarray],
        *,
        name: str = "scene",
        source: str | None = None,
        obstacles=(),
    ) -> SceneData:
        """Arrays of a run folder's ``trajectory.npz`` (see :func:`pmp_pin.output.trajectory_arrays`).

        The obstacles come from the folder's ``config.yaml`` (``obstacles``).

        Raises:
            ViewerError: naming ``source`` and the missing keys.
        """
        missing = [k for k in REQUIRED_KEYS if k not in arrays]
        if missing:
            raise ViewerError(f"missing arrays {', '.join(missing)}", file=source)
        has_support = "support_vertices" in arrays and "support_axes" in arrays
        return cls(
            **{k: np.asarray(arrays[k]) for k in REQUIRED_KEYS if k != "task_axes"},
            task_axes=tuple(int(a) for a in np.atleast_1d(arrays["task_axes"])),
            support_vertices=np.asarray(arrays["support_vertices"]) if has_support else None,
            support_axes=(
                tuple(int(a) for a in np.atleast_1d(arrays["support_axes"]))
                if has_support
                else None
            ),
            name=name,
            source=source,
            **_saved_effector_fields(arrays),
            obstacles=tuple(obstacles),
        )

    # ------------------------------------------------------------------ reads
    @property
    def duration(self) -> float:
        """Time spanned by the samples [s]."""
        return float(self.t[-1] - self.t[0])

    def check_model(self, nq: int) -> None:
        """Check the configurations against a model's ``nq``.

        Raises:
            ViewerError: when ``q`` has another width.
        """
        if self.q.shape[1] != nq:
            raise ViewerError(
                f"q has {self.q.shape[1]} columns but the robot has nq = {nq} "
                "(a trajectory of another robot?)",
                file=self.source,
            )


def _effector_fields(paths) -> dict:
    """The optional effector arrays of a trajectory's ``effectors`` (several, or a sequence)."""
    paths = tuple(paths)
    out: dict = {}
    if len(paths) > 1:
        out["effector_p"] = np.array([p.p for p in paths])
        out["effector_p_target"] = np.array([p.p_target for p in paths])
        out["effector_goal"] = np.array([p.goal for p in paths])
    goals = [piece.goal for p in paths for piece in p.target.pieces]
    if len(goals) > len(paths):
        out["segment_goals"] = np.array(goals)
    return out


def _saved_effector_fields(arrays: Mapping[str, np.ndarray]) -> dict:
    """The optional effector arrays of a ``trajectory.npz`` (see :func:`_effector_fields`)."""
    out: dict = {}
    if not all(key in arrays for key in EFFECTOR_KEYS):
        return out
    goal = np.asarray(arrays["effector_goal"])
    if len(goal) > 1:
        out = {key: np.asarray(arrays[key]) for key in EFFECTOR_KEYS}
    segments = arrays.get("effector_segment_goals")
    if segments is not None and len(segments) > len(goal):
        out["segment_goals"] = np.asarray(segments)
    return out
