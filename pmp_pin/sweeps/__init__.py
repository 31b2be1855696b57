"""Sweeps: thousands of candidate actions (prospection), locally or on a Dask cluster.

- :mod:`pmp_pin.sweeps.spec` -- the ``sweep:`` block and its expansion into validated tasks;
- :mod:`pmp_pin.sweeps.worker` -- one task in, one row out (what runs in a worker);
- :mod:`pmp_pin.sweeps.executors` -- this process, a local process pool, Dask;
- :mod:`pmp_pin.sweeps.driver` -- batches out, rows back, flushes, resume, interrupts;
- :mod:`pmp_pin.sweeps.table` -- ``results.parquet`` and ``summary.md``;
- :mod:`pmp_pin.sweeps.figures` -- workspace map, parameter plots, prominent-DoF histogram.

``pandas`` and ``pyarrow`` (and ``distributed`` for Dask) are the ``sweep`` extra:
``pip install "pmp-pin[sweep]"``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

# The schema first: pmp_pin.config builds RunSpec.sweep from spec.py's models at its end, and spec.py
# builds on config's; imported the other way round (spec first) the two would meet half-built.
from .. import config as _config  # noqa: F401

EXTRA_HINT = 'pip install "pmp-pin[sweep]"'


def missing_dependencies(dask: bool = False) -> list[str]:
    """The packages of the ``sweep`` extra that are not installed."""
    import importlib.util

    names = ["pandas", "pyarrow", *(["distributed"] if dask else [])]
    return [n for n in names if importlib.util.find_spec(n) is None]


def sweep(
    config,
    executor: Any = "local",
    *,
    workers: int | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    progress: bool = False,
    table: str = "pandas",
):
    """Run a config's ``sweep:`` block and return its results table.

    Args:
        config: A :class:`~pmp_pin.config.Config` or the path of a YAML file with a ``sweep:``.
        executor: ``"local"`` (a process pool on all cores, the default), ``"serial"`` (this
            process), ``"dask"`` (a new Dask ``LocalCluster``), a scheduler address
            (``"tcp://host:8786"``), a ``distributed.Client``, or an
            :class:`~pmp_pin.sweeps.executors.Executor`.
        workers: Processes of the local pool or the ``LocalCluster`` (default: all cores).
        out: A folder for ``results.parquet`` (flushed while running) and ``config.yaml``; None
            keeps the rows in memory only.
        resume: Complete the table in ``out`` (only the tasks without a row run).
        progress: Show a progress bar (done/total, rate, ETA) on stderr.
        table: ``"pandas"`` for a DataFrame, ``"arrow"`` for a ``pyarrow.Table``.

    Returns:
        One row per task, in task order (columns: see :mod:`pmp_pin.sweeps.table`).

    Raises:
        ConfigError: for a bad sweep, before any task runs (the key is named).
    """
    from .driver import run_sweep

    run = run_sweep(
        config, out=out, executor=executor, workers=workers, resume=resume, progress=progress
    )
    return run.table() if table == "arrow" else run.dataframe()
