"""The ``sweep:`` block of a config: its schema and its expansion into tasks.

A sweep crosses three optional parts, in this order (the last one varies fastest):

* ``grid``: a cartesian product over config key paths, ``{task.duration: [0.6, 1.0]}``;
* ``random``: ``n`` samples of key paths drawn uniformly in ``ranges`` with a ``seed``;
* ``targets``: target offsets from the start hand position, in the task axes, over a ``box`` or a
  ``disc``, as a grid (``n``) or a random set (``random``).

Every task is the base config with its overrides applied (:func:`expand`); each task is validated
before anything runs, and an error names the sweep key it comes from (``sweep.grid.task.duraton``).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
from pydantic import Field, field_validator, model_validator

from ..config import FiniteFloat, NonNegativeFloat, PositiveFloat, _AtKey, _Spec
from ..errors import ConfigError

if TYPE_CHECKING:
    from ..config import Config

RESERVED = ("name", "description", "variants", "sweep")
"""Top-level keys a sweep cannot vary."""
MAX_TASKS = 10_000_000
"""Most tasks a sweep may expand to (a typo in ``n`` should fail fast, not fill the memory)."""
_PATH = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*(\.[A-Za-z0-9_][A-Za-z0-9_-]*)*")
Count = Annotated[int, Field(ge=1, le=MAX_TASKS)]


class DiscSpec(_Spec):
    """``sweep.targets.disc``: a disc (2 task axes) or a ball (3 task axes) around the start."""

    radius: PositiveFloat
    inner_radius: NonNegativeFloat = 0.0
    angles_deg: tuple[FiniteFloat, FiniteFloat] | None = None

    @model_validator(mode="after")
    def _radii(self):
        if self.inner_radius > self.radius:
            raise _AtKey(
                "inner_radius",
                f"must be <= radius ({self.radius:g} m), got {self.inner_radius:g}",
            )
        if self.angles_deg is not None and not self.angles_deg[0] < self.angles_deg[1]:
            raise _AtKey(
                "angles_deg",
                f"must be [from, to] with from < to, got {list(self.angles_deg)}",
            )
        return self


class TargetsSpec(_Spec):
    """``sweep.targets``: target offsets [m] from the start hand position, in the task axes."""

    box: tuple[list[FiniteFloat], list[FiniteFloat]] | None = None
    disc: DiscSpec | None = None
    n: Count | list[Count] | None = None
    random: Count | None = None
    seed: Annotated[int, Field(ge=0)] = 0

    @model_validator(mode="after")
    def _one_region(self):
        if (self.box is None) == (self.disc is None):
            raise ValueError("give exactly one of 'box' and 'disc'")
        if (self.n is None) == (self.random is None):
            raise ValueError("give exactly one of 'n' (a grid) and 'random' (a number of samples)")
        if self.box is not None:
            lo, hi = self.box
            if len(lo) != len(hi) or not lo:
                raise _AtKey("box", f"needs [[lower...], [upper...]] of one size, got {[lo, hi]}")
            if any(a > b for a, b in zip(lo, hi, strict=True)):
                raise _AtKey("box", f"needs lower <= upper on every axis, got {[lo, hi]}")
            if isinstance(self.n, list) and len(self.n) != len(lo):
                raise _AtKey(
                    "n", f"needs one count per axis of the box ({len(lo)}), got {len(self.n)}"
                )
        if self.disc is not None and isinstance(self.n, list) and len(self.n) != 2:
            raise _AtKey("n", f"of a disc is [radii, angles], got {self.n}")
        return self


class RandomSpec(_Spec):
    """``sweep.random``: ``n`` samples of key paths, uniform in their ranges."""

    n: Count
    seed: Annotated[int, Field(ge=0)] = 0
    ranges: dict[str, tuple[FiniteFloat, FiniteFloat]]

    @field_validator("ranges")
    @classmethod
    def _ranges(cls, value):
        if not value:
            raise ValueError("needs at least one key path: [lower, upper]")
        for key, (lo, hi) in value.items():
            if lo > hi:
                raise _AtKey(key, f"must be [lower, upper] with lower <= upper, got {[lo, hi]}")
        return value


class SweepSpec(_Spec):
    """``sweep:`` what to vary (see the module doc)."""

    targets: TargetsSpec | None = None
    grid: dict[str, list[Any]] | None = None
    random: RandomSpec | None = None

    @field_validator("grid")
    @classmethod
    def _grid(cls, value):
        if value is not None:
            if not value:
                raise ValueError("is empty: give key.path: [values...] or remove 'grid'")
            for key, values in value.items():
                if not values:
                    raise _AtKey(key, "needs at least one value")
        return value

    @model_validator(mode="after")
    def _something(self):
        if self.targets is None and self.grid is None and self.random is None:
            raise ValueError("needs at least one of targets, grid, random")
        return self


# ---------------------------------------------------------------------------------- tasks
@dataclass(frozen=True)
class Task:
    """One task of a sweep.

    Attributes:
        index: Position in the task order (the row's ``task`` column).
        values: Swept key path -> value (grid, then random), in column order.
        offset: Target offset along the task axes [m], or None without ``targets``.
    """

    index: int
    values: dict[str, Any] = field(default_factory=dict)
    offset: tuple[float, ...] | None = None

    def overrides(self) -> dict[str, Any]:
        """Key path -> value of everything this task changes in the base config."""
        out = dict(self.values)
        if self.offset is not None:
            out["task.offset"] = list(self.offset)
        return out


@dataclass(frozen=True)
class Sweep:
    """A config's sweep, expanded.

    Attributes:
        config: The base config (with its ``sweep:`` block).
        base: The base config's data without ``sweep`` (every task starts from it).
        tasks: Every task, in order.
        columns: The swept key paths (the table's parameter columns), then ``offset_<axis>``.
        axes: The task axes (``["y", "z"]``).
        fingerprint: A digest of the base config and the task list (``--resume`` checks it).
    """

    config: Config
    base: dict
    tasks: list[Task]
    columns: list[str]
    axes: list[str]
    fingerprint: str

    def __len__(self) -> int:
        return len(self.tasks)

    def raw(self, task: Task) -> dict:
        """The config data of one task."""
        return task_raw(self.base, task)

    def parameters(self, task: Task) -> dict[str, Any]:
        """The task's parameter columns (non-scalar values as JSON text)."""
        out = {k: column_value(v) for k, v in task.values.items()}
        if task.offset is not None:
            out.update(
                {f"offset_{a}": float(x) for a, x in zip(self.axes, task.offset, strict=True)}
            )
        return out


def column_value(value: Any) -> Any:
    """A swept value as a table cell: numbers, booleans and strings as they are, others as JSON."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return json.dumps(value, sort_keys=True)


def set_path(raw: dict, path: str, value: Any) -> None:
    """Set ``raw[a][b][c] = value`` for ``path = "a.b.c"``, creating mappings on the way.

    Raises:
        ConfigError: when a key on the way holds something other than a mapping.
    """
    parts = path.split(".")
    node = raw
    for i, part in enumerate(parts[:-1]):
        if node.get(part) is None:
            node[part] = {}
        if not isinstance(node[part], dict):
            where = ".".join(parts[: i + 1])
            raise ConfigError(f"cannot set {path}: {where} is not a mapping", key=path)
        node = node[part]
    node[parts[-1]] = copy.deepcopy(value)


def task_raw(base: dict, task: Task) -> dict:
    """The base config's data with the task's overrides applied."""
    raw = copy.deepcopy(base)
    for path, value in task.values.items():
        set_path(raw, path, value)
    if task.offset is not None:
        if isinstance(raw.get("task"), dict):
            raw["task"].pop("target", None)
        set_path(raw, "task.offset", [float(x) for x in task.offset])
    return raw


def target_offsets(spec: TargetsSpec, k: int, label: str) -> np.ndarray:
    """The target offsets of ``sweep.targets`` [m], shape (n, k), in task order."""
    if spec.box is not None:
        lo, hi = (np.array(v, dtype=float) for v in spec.box)
        if len(lo) != k:
            raise ConfigError(
                f"needs {k} values per corner (one per task axis), got {len(lo)}",
                key="sweep.targets.box",
                file=label,
            )
        if spec.random is not None:
            rng = np.random.default_rng(spec.seed)
            return lo + (hi - lo) * rng.random((spec.random, k))
        assert spec.n is not None  # a grid of targets: the schema asks for n without random
        counts = spec.n if isinstance(spec.n, list) else [spec.n] * k
        axes = [
            np.linspace(a, b, c) if c > 1 else np.array([(a + b) / 2])
            for a, b, c in zip(lo, hi, counts, strict=True)
        ]
        return np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, k)
    disc = spec.disc
    assert disc is not None
    if k not in (2, 3):
        raise ConfigError(
            f"needs 2 task axes (a disc) or 3 (a ball), the robot has {k}",
            key="sweep.targets.disc",
            file=label,
        )
    if k == 3 and (disc.angles_deg is not None or spec.n is not None):
        key = "sweep.targets.disc.angles_deg" if disc.angles_deg is not None else "sweep.targets.n"
        raise ConfigError(
            "a ball (3 task axes) takes random samples only: use 'random', no 'n' or 'angles_deg'",
            key=key,
            file=label,
        )
    r0, r1 = disc.inner_radius, disc.radius
    a0, a1 = (math.radians(a) for a in (disc.angles_deg or (0.0, 360.0)))
    if spec.random is not None:
        rng = np.random.default_rng(spec.seed)
        n = spec.random
        if k == 2:
            r = np.sqrt(r0**2 + (r1**2 - r0**2) * rng.random(n))
            angle = a0 + (a1 - a0) * rng.random(n)
            return np.column_stack([r * np.cos(angle), r * np.sin(angle)])
        direction = rng.standard_normal((n, 3))
        direction /= np.linalg.norm(direction, axis=1)[:, None]
        r = np.cbrt(r0**3 + (r1**3 - r0**3) * rng.random(n))
        return r[:, None] * direction
    assert spec.n is not None  # a grid of targets: the schema asks for n without random
    n_r, n_a = spec.n if isinstance(spec.n, list) else (spec.n, spec.n)
    radii = np.linspace(r0, r1, n_r) if n_r > 1 else np.array([r1])
    full = math.isclose(a1 - a0, 2 * math.pi)
    angles = np.linspace(a0, a1, n_a, endpoint=not full) if n_a > 1 else np.array([a0])
    points = []
    for radius in radii:
        for theta in [0.0] if radius == 0.0 else angles:
            points.append((radius * math.cos(theta), radius * math.sin(theta)))
    return np.array(points, dtype=float)


def random_values(spec: RandomSpec) -> list[dict[str, float]]:
    """The ``random`` samples: key path -> value, ``n`` of them, in order."""
    rng = np.random.default_rng(spec.seed)
    keys = list(spec.ranges)
    lo = np.array([spec.ranges[k][0] for k in keys])
    hi = np.array([spec.ranges[k][1] for k in keys])
    draws = lo + (hi - lo) * rng.random((spec.n, len(keys)))
    return [dict(zip(keys, map(float, row), strict=True)) for row in draws]


def _check_paths(spec: SweepSpec, label: str) -> dict[str, str]:
    """Swept key paths -> the sweep key they are given at; refuses reserved and overlapping ones."""
    where: dict[str, str] = {}
    for section, keys in (
        ("grid", list(spec.grid or {})),
        ("random.ranges", list(spec.random.ranges) if spec.random else []),
    ):
        for path in keys:
            key = f"sweep.{section}.{path}"
            if not _PATH.fullmatch(path):
                raise ConfigError(
                    "must be a dotted key path such as task.duration", key=key, file=label
                )
            if path.split(".")[0] in RESERVED:
                raise ConfigError(
                    f"cannot sweep {path.split('.')[0]!r} (a sweep varies the run's keys)",
                    key=key,
                    file=label,
                )
            for other, other_key in where.items():
                if path == other or path.startswith(other + ".") or other.startswith(path + "."):
                    raise ConfigError(
                        f"overlaps {other_key} (each key path is swept once)", key=key, file=label
                    )
            if spec.targets is not None and (
                path in ("task", "task.offset", "task.target")
                or path.startswith(("task.offset.", "task.target."))
            ):
                raise ConfigError(
                    "conflicts with sweep.targets (which sets task.offset)", key=key, file=label
                )
            where[path] = key
    return where


def sweep_key(exc: ConfigError | Exception, where: dict[str, str]) -> str | None:
    """The sweep key an error of a task comes from (None when it is not a swept key's)."""
    key = getattr(exc, "key", None)
    if not key:
        return None
    for path, sweep_at in where.items():
        if key == path or key.startswith((path + ".", path + "[")):
            return sweep_at + key[len(path) :]
        if path.startswith(key + "."):
            return sweep_at
    if key == "task.offset" or key.startswith(("task.offset.", "task.offset[")):
        return "sweep.targets"
    return None


def expand(config: Config) -> Sweep:
    """Expand a config's ``sweep:`` block into tasks, each validated (schema, robot, fields).

    The schema of every task is checked; the robot of every distinct ``robot:`` section is loaded
    and the scenario of every distinct task apart from its target is built, so names (joints,
    frames) are checked too. Tasks that fail later (a start posture outside the support, a
    divergence) become rows with their error.

    Raises:
        ConfigError: naming the file and the sweep key (``sweep.grid.task.duraton``).
    """
    from ..config import from_dict
    from ..errors import PmpError
    from ..scenario import build_scenario, load_robot

    label = config.file_label
    spec = config.spec.sweep
    if spec is None:
        raise ConfigError(
            "missing: `pmp-pin sweep` needs a sweep: block (targets, grid or random)",
            key="sweep",
            file=label,
        )
    if config.spec.variants:
        raise ConfigError(
            "a sweep cannot run variants: sweep their keys in sweep.grid instead",
            key="variants",
            file=label,
        )
    where = _check_paths(spec, label)
    base = {k: v for k, v in config.raw.items() if k != "sweep"}
    axes: list[str] = list(config.spec.robot.task_axes)
    grid = spec.grid or {}
    grid_points = [
        dict(zip(grid, combo, strict=True)) for combo in itertools.product(*grid.values())
    ]
    samples = random_values(spec.random) if spec.random is not None else [{}]
    offsets: list[tuple[float, ...] | None] = [None]
    if spec.targets is not None:
        offsets = [tuple(map(float, o)) for o in target_offsets(spec.targets, len(axes), label)]
    total = len(grid_points) * len(samples) * len(offsets)
    if total > MAX_TASKS:
        raise ConfigError(
            f"expands to {total} tasks, more than {MAX_TASKS}", key="sweep", file=label
        )
    tasks = [
        Task(i, {**g, **s}, o)
        for i, (g, s, o) in enumerate(itertools.product(grid_points, samples, offsets))
    ]
    columns = list(where) + ([f"offset_{a}" for a in axes] if spec.targets is not None else [])
    sweep = Sweep(config, base, tasks, columns, axes, fingerprint(base, tasks))

    def located(exc: PmpError, task: Task) -> PmpError:
        key = sweep_key(exc, where)
        if key is not None:
            shown = ", ".join(f"{k}={_short(v)}" for k, v in task.overrides().items())
            exc.key = key
            exc.message = f"{exc.message} (task {task.index}: {shown})"
        return exc.at(file=label)

    robots: dict[str, Any] = {}
    built: set[str] = set()
    for task in tasks:
        try:
            raw = sweep.raw(task)
        except ConfigError as exc:
            raise located(exc, task) from None
        try:
            sub = from_dict(raw, path=config.path, base_dir=config.base_dir)
        except ConfigError as exc:
            raise located(exc, task) from None
        robot_key = sub.spec.robot.model_dump_json()
        shape = {k: v for k, v in raw.items()}
        shape["task"] = {k: v for k, v in (raw.get("task") or {}).items() if k != "offset"}
        shape_key = json.dumps(shape, sort_keys=True, default=str)
        if shape_key in built:
            continue
        try:
            if robot_key not in robots:
                robots[robot_key] = load_robot(sub)
            build_scenario(sub, robots[robot_key])
        except PmpError as exc:
            raise located(exc, task) from None
        built.add(shape_key)
    return sweep


def fingerprint(base: dict, tasks: list[Task]) -> str:
    """A digest of what a sweep computes: the base config's content and every task.

    The config's folder is not part of it: a table made in one checkout can be checked and
    resumed in another.
    """
    text = json.dumps(
        {"base": base, "tasks": [[t.values, t.offset] for t in tasks]},
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, float) else f"{value:.6g}"
    return text if len(text) <= 40 else text[:37] + "..."
