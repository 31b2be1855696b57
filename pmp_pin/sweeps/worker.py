"""What runs in a sweep's worker: one batch of tasks in, one row per task out.

A worker process keeps the robots it loaded (one per distinct ``robot:`` section) and nothing
else between tasks: every task builds its scenario, relaxes its start posture and plans from
scratch, so a row depends only on its task, never on which tasks ran before on that worker. The
adaptation's own process pool is not used inside a sweep (``adaptation.workers`` is set to 1; its
result does not depend on it): the sweep is parallel over tasks instead.
"""

from __future__ import annotations

import math
import signal
import time
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .spec import Task, task_raw

MAX_ROBOTS = 8
"""Robots a worker keeps loaded (a sweep over start postures loads one per posture)."""
UNIFORM = 1.01
"""A Cvec whose largest group is within this factor of its smallest has no prominent DoF."""

_ROBOTS: OrderedDict[tuple[str, str], Any] = OrderedDict()


@dataclass(frozen=True)
class Job:
    """What every task of a sweep shares: the base config's data and where it came from.

    Attributes:
        base: The base config's data without ``sweep`` (every task starts from it).
        path: The config file (for messages), or None.
        base_dir: The folder relative paths are resolved against.
        axes: The task axes.
    """

    base: dict
    path: str | None
    base_dir: str
    axes: tuple[str, ...]


def init_worker() -> None:
    """Leave Ctrl-C to the parent (it stops the sweep and keeps the completed rows).

    SIGINT is ignored; SIGTERM (the parent stopping the pool) ends the worker quietly.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def warm(job: Job, task: Task) -> float:
    """Load the robot of a task and run its plan once, untimed (numba kernels, first touches).

    Returns:
        The time it took [s].
    """
    start = time.perf_counter()
    run_task(job, task)
    return time.perf_counter() - start


def run_batch(job: Job, tasks: list[Task]) -> list[dict]:
    """Run tasks one after the other; a row per task, in the given order."""
    return [run_task(job, t) for t in tasks]


def run_task(job: Job, task: Task) -> dict:
    """Run one task: its row of the results table (``status`` is ``ok`` or the error).

    The row also holds ``_seconds``, the task's time in the worker [s] (the executor's batching
    reads it; it is not a column).
    """
    from ..config import from_dict
    from ..errors import PmpError
    from ..runner import run_scenario
    from ..scenario import build_scenario, load_robot

    start = time.perf_counter()
    row: dict[str, Any] = {"task": task.index}
    try:
        raw = task_raw(job.base, task)
        if isinstance(raw.get("adaptation"), dict):
            raw["adaptation"]["workers"] = 1
        config = from_dict(
            raw, path=Path(job.path) if job.path else None, base_dir=Path(job.base_dir)
        )
        key = (config.spec.robot.model_dump_json(), job.base_dir)
        robot = _ROBOTS.get(key)
        if robot is None:
            robot = load_robot(config)
            _ROBOTS[key] = robot
            while len(_ROBOTS) > MAX_ROBOTS:
                _ROBOTS.popitem(last=False)
        _ROBOTS.move_to_end(key)
        result = run_scenario(build_scenario(config, robot), progress=False)
    except PmpError as exc:
        row["status"] = one_line(exc)
    except Exception as exc:  # an internal error is a row too: the sweep goes on
        row["status"] = f"internal error: {type(exc).__name__}: {one_line(exc)}"
    else:
        row["status"] = "ok"
        row.update(result_columns(result))
    row["_seconds"] = time.perf_counter() - start
    return row


def one_line(exc: BaseException) -> str:
    """An error as one line."""
    return " ".join(str(exc).split()) or type(exc).__name__


def result_columns(result) -> dict[str, Any]:
    """The row of a run: every scalar metric of the run contract, plus what adaptation adds.

    Scalar metrics (numbers, booleans, strings, None) are taken as they are, whatever their names,
    so metrics added to the run contract appear as columns without a change here; non-finite
    numbers become None (as in ``metrics.json``). An adapted run adds ``cvec_adapted.<group>``
    (largest = 1), ``prominent_dof`` (the group with the largest adapted Cvec; None when it stayed
    uniform) and ``max_joint_change_deg`` (the largest joint-angle difference between the uniform
    and the adapted plan at the same instants [deg]).
    """
    out: dict[str, Any] = {}
    for key, value in result.metrics.items():
        if isinstance(value, np.generic):
            value = value.item()
        if value is None or isinstance(value, bool | int | str):
            out[key] = value
        elif isinstance(value, float):
            out[key] = value if math.isfinite(value) else None
    if result.adaptation is not None:
        groups = list(result.adaptation.groups)
        cvec = [float(c) for c in result.adaptation.adapted.cvec]
        for g, c in zip(groups, cvec, strict=True):
            out[f"cvec_adapted.{g}"] = c
        uniform = max(cvec) <= UNIFORM * min(cvec)
        out["prominent_dof"] = None if uniform else groups[int(np.argmax(cvec))]
        out["max_joint_change_deg"] = max_joint_change(result)
    return out


def max_joint_change(result) -> float | None:
    """Largest joint-angle difference between the uniform and the adapted plan [deg]."""
    import pinocchio as pin

    first, adapted = result.initial, result.plan
    if first is None or first.trajectory.q.shape != adapted.trajectory.q.shape:
        return None
    model = result.scenario.robot.model
    dq = np.array(
        [
            pin.difference(model, a, b)
            for a, b in zip(first.trajectory.q, adapted.trajectory.q, strict=True)
        ]
    )
    act = result.scenario.robot.actuated_v_idx
    return float(np.degrees(np.abs(dq[:, act]).max()))
