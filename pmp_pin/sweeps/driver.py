"""Run a sweep: batches to an executor, rows back, flushed to the table as they complete.

* Tasks go out in task order, in batches sized to take about :data:`BATCH_SECONDS` each (one task
  per batch until the first rows say how long a task takes), at most two batches per worker in
  flight, and smaller batches towards the end so the workers finish together.
* Completed rows are flushed to ``results.parquet`` every :data:`FLUSH_ROWS` rows (or a quarter of
  the table) or :data:`FLUSH_SECONDS` seconds, always atomically; Ctrl-C (or any error) flushes
  what completed and stops the workers, so the table holds every completed row and nothing else.
* ``resume=True`` reads the table, checks it comes from the same sweep, and runs only the tasks
  without a row.
* A task that fails is a row with its error. A worker process that dies loses its batch: the
  tasks in flight are sent again one at a time, and a task that kills its worker when alone is a
  row with that error (Dask retries lost tasks on other workers itself).
"""

from __future__ import annotations

import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from . import table as tbl
from .executors import Executor, WorkerLost, make_executor
from .spec import Sweep, Task, expand
from .worker import Job

BATCH_SECONDS = 0.5
"""[s] a batch's target duration: a Dask round trip (~5 ms) costs ~1 % of it."""
MAX_BATCH = 256
FLUSH_ROWS = 500
"""Rows are flushed when this many (or a quarter of the table, if more) completed since the last
flush (a flush rewrites the whole table: flushing on a geometric schedule keeps it linear)."""
FLUSH_SECONDS = 10.0
"""[s] ... or when this long passed (at least 20 times the last write's time)."""
POLL_SECONDS = 0.25


@dataclass
class SweepRun:
    """The outcome of a sweep.

    Attributes:
        sweep: The expanded sweep.
        rows: Completed rows, sorted by task (the table's content).
        out: The output folder (None when nothing was written).
        executor: How the tasks ran.
        ran: Tasks run by this call (the others came from the table when resuming).
        seconds: Wall time of this call from the executor's start to the last row [s].
        start_seconds: The part of it the executor took to start (a Dask cluster, its warm-up) [s].
        interrupted: Whether it stopped before every task had a row.
    """

    sweep: Sweep
    rows: list[dict] = field(default_factory=list)
    out: Path | None = None
    executor: str = ""
    ran: int = 0
    seconds: float = 0.0
    start_seconds: float = 0.0
    interrupted: bool = False

    @property
    def complete(self) -> bool:
        """Every task has a row."""
        return len(self.rows) == len(self.sweep)

    def meta(self) -> dict:
        """The table's metadata."""
        config = self.sweep.config
        return {
            "name": config.name,
            "fingerprint": self.sweep.fingerprint,
            "total": len(self.sweep),
            "parameters": self.sweep.columns,
            "axes": self.sweep.axes,
            "executor": self.executor,
            "config": config.path.name if config.path else None,
        }

    def table(self):
        """The rows as a pyarrow table."""
        return tbl.to_table(self.rows, self.sweep.columns, self.meta())

    def dataframe(self):
        """The rows as a pandas DataFrame (one row per task, in task order)."""
        return self.table().to_pandas()


class _Progress:
    """Done/total, rate and ETA: a tqdm bar on a terminal, else lines (first rows, every 15 s)."""

    def __init__(self, total: int, done: int, enabled: bool, label: str):
        self.total, self.done, self.start_done = total, done, done
        self.enabled = enabled
        self.start = self.last = time.perf_counter()
        self.bar = None
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(
                total=total, initial=done, desc=label, unit="task", file=sys.stderr, smoothing=0.1
            )
        self.label = label

    def update(self, n: int) -> None:
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
            return
        now = time.perf_counter()
        first = self.done - n == self.start_done
        if self.enabled and (first or now - self.last >= 15.0 or self.done == self.total):
            self.last = now
            print(self.line(), file=sys.stderr, flush=True)

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        rate = (self.done - self.start_done) / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        return (
            f"{self.label}: {self.done}/{self.total} tasks ({100 * self.done / self.total:.0f} %), "
            f"{rate:.1f} tasks/s, ETA {eta:.0f} s"
        )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_sweep(
    config,
    *,
    out: str | Path | None = None,
    executor: Any = "local",
    workers: int | None = None,
    resume: bool = False,
    progress: bool = False,
    flush_rows: int = FLUSH_ROWS,
    flush_seconds: float = FLUSH_SECONDS,
) -> SweepRun:
    """Run a config's sweep (see :func:`pmp_pin.sweep` for the arguments).

    Returns:
        The outcome with every row. When interrupted (Ctrl-C, SIGTERM through the CLI) the
        completed rows are flushed first, then the exception propagates with the outcome attached
        as ``exc.sweep_run``.
    """
    from ..config import Config, load_config

    if not isinstance(config, Config):
        config = load_config(config)
    sweep = expand(config)
    out_dir = None if out is None else Path(out)
    done: dict[int, dict] = {}
    if out_dir is not None:
        done = _existing(out_dir, sweep, resume)
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "config.yaml").write_text(config.dump())
    runner = _Runner(sweep, make_executor(executor, workers), done, out_dir)
    runner.flush_rows, runner.flush_seconds = flush_rows, flush_seconds
    try:
        runner.run(progress)
    except BaseException as exc:
        runner.result.interrupted = True
        exc.sweep_run = runner.result  # type: ignore[attr-defined]
        raise
    return runner.result


class _Runner:
    """The state of one sweep run: tasks to send, batches in flight, rows done."""

    def __init__(self, sweep: Sweep, ex: Executor, done: dict[int, dict], out: Path | None):
        self.sweep = sweep
        self.ex = ex
        self.done = done
        self.out = out
        self.result = SweepRun(sweep, out=out, executor=ex.name)
        self.todo = deque(t for t in sweep.tasks if t.index not in done)
        self.inflight: dict[Any, list[Task]] = {}
        self.suspects: set[int] = set()
        self.seconds: list[float] = []
        self.flush_rows, self.flush_seconds = FLUSH_ROWS, FLUSH_SECONDS
        self.unflushed = 0
        self.last_flush = time.perf_counter()
        self.write_seconds = 0.0
        config = sweep.config
        self.job = Job(
            base=sweep.base,
            path=str(config.path) if config.path else None,
            base_dir=str(config.base_dir),
            axes=tuple(sweep.axes),
        )

    def run(self, progress: bool) -> None:
        start = time.perf_counter()
        aborted = True
        bar = None
        try:
            if self.todo:
                self.ex.start(self.job, self.todo[0])
                self.result.start_seconds = time.perf_counter() - start
                self.result.executor = self.ex.name
                self._fill()  # the pool's workers start (fork) before the bar starts a thread
                bar = _Progress(len(self.sweep), len(self.done), progress, self.sweep.config.name)
                while self.todo or self.inflight:
                    for handle in self.ex.wait(list(self.inflight), POLL_SECONDS):
                        if handle in self.inflight:  # not dropped by a lost worker meanwhile
                            bar.update(self._collect(handle))
                    if self._flush_due():
                        self.flush()
                    self._fill()
            aborted = False
        finally:
            if bar is not None:
                bar.close()
            self.ex.close(abort=aborted)
            self.result.seconds = time.perf_counter() - start
            self.flush()

    def _flush_due(self) -> bool:
        if not self.unflushed:
            return False
        rows = max(self.flush_rows, len(self.done) // 4)
        wait = max(self.flush_seconds, 20 * self.write_seconds)
        return self.unflushed >= rows or time.perf_counter() - self.last_flush >= wait

    def batch_size(self) -> int:
        """Tasks in the next batch: about BATCH_SECONDS of work, fewer towards the end."""
        if not self.seconds:
            return 1
        recent = sorted(self.seconds[-64:])
        typical = max(recent[len(recent) // 2], 1e-4)
        size = max(1, min(MAX_BATCH, round(BATCH_SECONDS / typical)))
        tail = -(-len(self.todo) // (2 * self.ex.workers))  # ceil: every worker gets two more
        return max(1, min(size, tail))

    def _fill(self) -> None:
        """Keep two batches per worker in flight; a suspect task (its worker died) goes alone."""
        while self.todo and len(self.inflight) < 2 * self.ex.workers:
            if self.todo[0].index in self.suspects:
                if not self.inflight:
                    batch = [self.todo.popleft()]
                    self.inflight[self.ex.submit(self.job, batch)] = batch
                return
            n = self.batch_size()
            batch = []
            while self.todo and len(batch) < n and self.todo[0].index not in self.suspects:
                batch.append(self.todo.popleft())
            self.inflight[self.ex.submit(self.job, batch)] = batch

    def _collect(self, handle) -> int:
        batch = self.inflight.pop(handle)
        try:
            rows = self.ex.result(handle)
        except WorkerLost as exc:
            return self._lost(batch, str(exc))
        for task, row in zip(batch, rows, strict=True):
            self._record(task, row)
        return len(rows)

    def _record(self, task: Task, row: dict) -> None:
        self.seconds.append(float(row.pop("_seconds", 0.0)))
        full = {"task": task.index, **self.sweep.parameters(task), **row}
        self.done[task.index] = full
        self.suspects.discard(task.index)
        self.unflushed += 1
        self.result.ran += 1

    def _lost(self, batch: list[Task], why: str) -> int:
        """A worker died: every batch in flight is lost and sent again, one task at a time.

        A task that was alone in flight when its worker died killed it: its row holds the error.
        """
        lost = sorted([*batch, *(t for b in self.inflight.values() for t in b)], key=_index)
        self.inflight.clear()
        self.ex.restart()
        if len(lost) == 1 and lost[0].index in self.suspects:
            self.suspects.discard(lost[0].index)
            self._record(lost[0], {"status": f"the worker process died running this task ({why})"})
            return 1
        self.suspects.update(t.index for t in lost)
        self.todo.extendleft(reversed(lost))
        return 0

    def flush(self) -> None:
        """Write every completed row (sorted by task) to the table, atomically."""
        start = time.perf_counter()
        self.result.rows = [self.done[i] for i in sorted(self.done)]
        path = None if self.out is None else self.out / tbl.RESULTS
        if path is not None and (self.result.rows or path.exists()):  # no empty table
            tbl.write_table(path, self.result.table())
        self.write_seconds = time.perf_counter() - start
        self.unflushed = 0
        self.last_flush = time.perf_counter()


def _index(task: Task) -> int:
    return task.index


def _existing(out_dir: Path, sweep: Sweep, resume: bool) -> dict[int, dict]:
    """Rows already in ``out_dir`` (resume), after checking they come from this sweep."""
    path = out_dir / tbl.RESULTS
    label = sweep.config.file_label
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"{out_dir} exists and is not a folder", key="--out", file=label)
    if not path.exists():
        return {}
    rows, meta = tbl.read_table(path)
    if not resume:
        raise ConfigError(
            f"{path} already holds a sweep ({len(rows)} of {meta.get('total', '?')} tasks): "
            "pass --resume to complete it, or choose another --out",
            key="--out",
            file=label,
        )
    if meta.get("fingerprint") != sweep.fingerprint or meta.get("total") != len(sweep):
        raise ConfigError(
            f"{path} was written by another sweep (fingerprint {meta.get('fingerprint')}, "
            f"{meta.get('total')} tasks; this config: {sweep.fingerprint}, {len(sweep)} tasks): "
            "cannot resume it; choose another --out",
            key="--resume",
            file=label,
        )
    out: dict[int, dict] = {}
    for row in rows:
        index = int(row["task"])
        if 0 <= index < len(sweep) and index not in out:
            out[index] = row
    return out


def write_outputs(run: SweepRun, *, figures: bool = True) -> list[Path]:
    """Write ``summary.md`` and (with matplotlib, when asked) ``figures/*.png`` into ``run.out``.

    Returns:
        The figures written.
    """
    if run.out is None:
        return []
    df = run.dataframe()
    meta = run.meta()
    written: list[Path] = []
    if figures and len(df):
        try:
            from .figures import write_sweep_figures
        except ImportError:  # pragma: no cover - matplotlib is in the plots extra
            pass
        else:
            from ..scenario import load_robot

            robot = load_robot(run.sweep.config)
            written = write_sweep_figures(df, meta, run.out / "figures", robot)
    rel = [p.relative_to(run.out).as_posix() for p in written]
    (run.out / tbl.SUMMARY).write_text(tbl.summary_markdown(df, meta, figures=rel))
    return written
