"""The results table of a sweep: ``results.parquet`` (pyarrow) and ``summary.md``.

One row per task, sorted by task: ``task``, a column per swept key path (its full path, e.g.
``task.duration``), ``offset_<axis>`` for the targets, ``status`` (``ok`` or the one-line error),
then every scalar metric of the run contract in the order the runs give them. The file is always
replaced atomically (written next to it, then renamed), so it is a valid table at any moment, even
when a sweep is interrupted or killed; its metadata holds the sweep's fingerprint, its size and
its columns, which ``--resume`` checks.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

META_KEY = b"pmp_pin.sweep"
"""Key of the sweep's description in the parquet file's schema metadata."""
RESULTS = "results.parquet"
SUMMARY = "summary.md"
WALL_TIME_SUFFIX = "wall_time_s"
"""Columns whose names end with this are timings (they differ between two runs of a sweep)."""


def column_order(parameters: list[str], rows: Iterable[dict]) -> list[str]:
    """``task``, the parameters, ``status``, then every other key in the order rows first give it."""
    order = ["task", *parameters, "status"]
    seen = set(order)
    for row in rows:
        for key in row:
            if key not in seen and not key.startswith("_"):
                seen.add(key)
                order.append(key)
    return order


def to_table(rows: list[dict], parameters: list[str], meta: dict):
    """A pyarrow table of rows (sorted by task), with the sweep's description as metadata."""
    import pyarrow as pa

    rows = sorted(rows, key=lambda r: r["task"])
    columns = column_order(parameters, rows)
    data = {c: [r.get(c) for r in rows] for c in columns}
    arrays = {}
    for c, values in data.items():
        try:
            arrays[c] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed kinds (a bool and a number): as text
            arrays[c] = pa.array([None if v is None else json.dumps(v) for v in values])
    table = pa.table(arrays) if arrays else pa.table({"task": pa.array([], pa.int64())})
    return table.replace_schema_metadata({META_KEY: json.dumps(meta).encode()})


def write_table(path: Path, table) -> None:
    """Write a table to ``path`` atomically (a temporary file in the same folder, renamed)."""
    import pyarrow.parquet as pq

    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_table(path: Path) -> tuple[list[dict], dict]:
    """The rows and the sweep description of a ``results.parquet``."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    meta = json.loads((table.schema.metadata or {}).get(META_KEY, b"{}"))
    return table.to_pylist(), meta


def read_results(path: str | Path):
    """A ``results.parquet`` (or the folder holding it) as a pandas DataFrame."""
    import pandas as pd

    path = Path(path)
    if path.is_dir():
        path = path / RESULTS
    return pd.read_parquet(path)


def timing_columns(columns: Iterable[str]) -> list[str]:
    """The columns that hold timings (excluded when two runs' tables are compared)."""
    return [c for c in columns if c.endswith(WALL_TIME_SUFFIX)]


# ---------------------------------------------------------------------------------- summary.md
def _fmt(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def summary_markdown(df, meta: dict, *, figures: Iterable[str] = ()) -> str:
    """``summary.md``: what was swept, how many tasks succeeded, the metrics' ranges, the errors."""
    total = int(meta.get("total", len(df)))
    ok = df["status"] == "ok" if "status" in df else None
    lines = [f"# Sweep {meta.get('name', '')}".rstrip(), ""]
    lines.append(
        f"{len(df)} of {total} tasks done"
        + ("" if len(df) == total else " (interrupted: resume with `pmp-pin sweep --resume`)")
        + f"; executor: {meta.get('executor', '-')}; fingerprint `{meta.get('fingerprint', '-')}`."
    )
    lines.append("")
    if ok is not None:
        failed = int((~ok).sum())
        parts = [f"**{int(ok.sum())} ok**", f"**{failed} failed**"]
        if "reached" in df:
            reached = df.loc[ok, "reached"].fillna(False).astype(bool)
            parts.append(f"{int(reached.sum())} reached the target")
        for col in ("dynamically_feasible",):
            if col in df:
                feas = df.loc[ok, col].fillna(False).astype(bool)
                parts.append(f"{int(feas.sum())} {col.replace('_', ' ')}")
        lines += [", ".join(parts) + ".", ""]
    params = [c for c in meta.get("parameters", []) if c in df]
    if params:
        lines += ["## Swept", "", "| column | values | min | max |", "|---|---|---|---|"]
        for c in params:
            col = df[c]
            numeric = col.dtype.kind in "if"
            lo = _fmt(float(col.min())) if numeric else "-"
            hi = _fmt(float(col.max())) if numeric else "-"
            lines.append(f"| `{c}` | {col.nunique()} | {lo} | {hi} |")
        lines.append("")
    metrics = [
        c
        for c in df.columns
        if c not in params and c not in ("task", "status") and df[c].dtype.kind in "if"
    ]
    if metrics and ok is not None and ok.any():
        lines += [
            "## Metrics of the tasks that ran",
            "",
            "| metric | min | median | max |",
            "|---|---|---|---|",
        ]
        for c in metrics:
            col = df.loc[ok, c].dropna()
            if len(col):
                lines.append(
                    f"| `{c}` | {_fmt(float(col.min()))} | {_fmt(float(col.median()))} | "
                    f"{_fmt(float(col.max()))} |"
                )
        lines.append("")
    if "prominent_dof" in df and "adaptation_steps" in df and ok is not None:
        adapted = ok & df["adaptation_steps"].notna()
        counts = df.loc[adapted, "prominent_dof"].fillna("none (uniform)").value_counts()
        lines += ["## Prominent DoF of the adapted Cvec", "", "| DoF | tasks |", "|---|---|"]
        lines += [f"| {k} | {int(v)} |" for k, v in counts.items()]
        lines.append("")
    if ok is not None and (~ok).any():
        errors = df.loc[~ok, "status"].value_counts()
        lines += ["## Errors", "", "| tasks | error |", "|---|---|"]
        lines += [f"| {int(v)} | {k} |" for k, v in errors.head(20).items()]
        lines.append("")
    figures = list(figures)
    if figures:
        lines += ["## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figures] + [""]
    return "\n".join(lines)
