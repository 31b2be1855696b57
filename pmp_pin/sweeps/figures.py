"""Figures of a sweep, from its results table (Agg, no pyplot state, same table = same bytes).

``workspace.png`` (a sweep with ``targets``)
    The targets in the task plane, coloured by reached, Q_peak and a feasibility margin (the ZMP
    margin ``zmp_min_margin_m`` when the table has it, else the CoM margin), plus
    ``dynamically_feasible`` when present, with the robot's start posture drawn. Targets crossed
    with other parameters are aggregated per target: the share reached, the median Q_peak, the
    smallest margin. A 3D target set is shown in the sagittal plane (x forward, z up), aggregated
    over the hidden axis.
``parameters.png`` (a sweep with ``grid`` or ``random``)
    Each metric (Q_peak, before and after adaptation when it ran, the share reached, the
    reduction) against each swept parameter: the median over the other parameters with the
    25-75 % band; ``heatmap.png`` adds the median Q_peak over the first two grid parameters.
``prominent.png`` (an adapted sweep)
    How often each DoF is the prominent one (largest adapted Cvec), stacked by the first swept
    parameter when it has few values.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

MARGIN_COLUMNS = ("zmp_min_margin_m", "com_min_margin_m")
"""The margin the workspace map shows: the first of these the table holds."""
FEASIBLE_COLUMN = "dynamically_feasible"
MAX_STACK = 6
"""The prominent-DoF histogram is stacked by the first parameter up to this many values."""


def write_sweep_figures(df, meta: dict, folder: Path, robot=None) -> list[Path]:
    """Write every figure the table supports into ``folder``.

    Args:
        df: The results table (pandas).
        meta: The table's metadata (parameters, axes, name).
        folder: Output folder (created).
        robot: The sweep's robot at its start posture (for the workspace map), or None.

    Returns:
        The PNG files written, in a fixed order.
    """
    import matplotlib

    from ..plots import _STYLE, _save

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    with matplotlib.rc_context(_STYLE):
        fig = workspace_figure(df, meta, robot)
        if fig is not None:
            out.append(_save(fig, folder / "workspace.png"))
        fig = parameters_figure(df, meta)
        if fig is not None:
            out.append(_save(fig, folder / "parameters.png"))
        fig = heatmap_figure(df, meta)
        if fig is not None:
            out.append(_save(fig, folder / "heatmap.png"))
        fig = prominent_figure(df, meta)
        if fig is not None:
            out.append(_save(fig, folder / "prominent.png"))
    return out


def _ok(df):
    return df[df["status"] == "ok"] if "status" in df else df


def offset_columns(df, meta: dict) -> list[str]:
    """The table's ``offset_<axis>`` columns, in task-axis order."""
    return [f"offset_{a}" for a in meta.get("axes", []) if f"offset_{a}" in df]


def parameter_columns(df, meta: dict) -> list[str]:
    """The swept parameters that vary, without the target offsets."""
    return [
        c
        for c in meta.get("parameters", [])
        if c in df and not c.startswith("offset_") and df[c].nunique(dropna=False) > 1
    ]


def _display_axes(axes: list[str]) -> list[str]:
    """Two of the task axes to draw: the sagittal plane (x, z) of a 3D task, else both."""
    if len(axes) == 3:
        return ["x", "z"]
    return list(axes[:2])


def _start_hand(robot) -> np.ndarray:
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.q0)
    return data.oMf[robot.ee_frame_id].translation.copy()


def _segments(robot) -> list[tuple[np.ndarray, np.ndarray]]:
    """World segments of the robot's start posture [m] (its kinematic tree)."""
    from types import SimpleNamespace

    from ..skeleton import Skeleton

    return Skeleton(robot, SimpleNamespace(feet=[])).segments(robot.q0)


def _draw_robot(ax, robot, h: int, v: int) -> None:
    """The start posture as a stick figure in the plane of world axes ``h``, ``v``."""
    for i, (a, b) in enumerate(_segments(robot)):
        ax.plot(
            [a[h], b[h]],
            [a[v], b[v]],
            color="0.2",
            lw=2.0,
            solid_capstyle="round",
            zorder=3,
            label="start posture" if i == 0 else None,
        )
    hand = _start_hand(robot)
    ax.plot(hand[h], hand[v], "*", color="k", ms=11, zorder=4, label="start hand")


def _aggregate(df, keys: list[str], column: str, how: str):
    """``column`` per distinct ``keys`` (the targets): mean, median or min over the other rows."""
    grouped = df.groupby(keys, sort=True)[column]
    return {"mean": grouped.mean, "median": grouped.median, "min": grouped.min}[how]()


def _grid_cells(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The cell edges of points on a regular grid (None when they are not on one)."""
    u = [np.unique(pts[:, k]) for k in range(2)]
    if len(u[0]) * len(u[1]) > 2 * len(pts) or min(len(u[0]), len(u[1])) < 2:
        return None
    edges = []
    for values in u:
        steps = np.diff(values)
        if not np.allclose(steps, steps[0], rtol=1e-6, atol=1e-12):
            return None
        half = steps[0] / 2
        edges.append(np.concatenate([values - half, [values[-1] + half]]))
    return edges[0], edges[1]


def _map_panel(ax, fig, pts, values, origin, cmap, vmin, vmax):
    """Values at target points: cells of a grid, else dots."""
    cells = _grid_cells(pts)
    if cells is not None:
        xe, ye = cells
        xs, ys = (xe[:-1] + xe[1:]) / 2, (ye[:-1] + ye[1:]) / 2
        image = np.full((len(ys), len(xs)), np.nan)
        ix = np.searchsorted(xs, pts[:, 0] - 1e-9)
        iy = np.searchsorted(ys, pts[:, 1] - 1e-9)
        image[iy, ix] = values
        art = ax.pcolormesh(
            origin[0] + xe, origin[1] + ye, image, cmap=cmap, vmin=vmin, vmax=vmax, zorder=1
        )
    else:
        size = float(np.clip(6000.0 / max(1, len(pts)), 4.0, 120.0))
        art = ax.scatter(
            origin[0] + pts[:, 0],
            origin[1] + pts[:, 1],
            c=values,
            s=size,
            cmap=cmap,
            vmin=vmin,
            vmax=vmax,
            linewidths=0,
            zorder=2,
        )
    fig.colorbar(art, ax=ax, shrink=0.8)


MARGIN_LABELS = {"zmp_min_margin_m": "ZMP", "com_min_margin_m": "CoM"}


def workspace_figure(df, meta: dict, robot=None):
    """The workspace map (None without target offsets)."""
    from matplotlib.figure import Figure

    offsets = offset_columns(df, meta)
    axes = list(meta.get("axes", []))
    if len(offsets) < 2:
        return None
    shown = _display_axes(axes)
    cols = [f"offset_{a}" for a in shown]
    index = {"x": 0, "y": 1, "z": 2}
    h, v = (index[a] for a in shown)
    hand = np.zeros(3) if robot is None else _start_hand(robot)
    origin = hand[[h, v]]
    panels: list[tuple[str, str, str, Any]] = []
    ok = _ok(df).copy()
    if "reached" in df:
        ok["_reached"] = ok["reached"].fillna(False).astype(float)
        panels.append(("_reached", "mean", "share of the tasks that reached", "RdYlGn"))
    if "q_peak_nm" in df:
        panels.append(("q_peak_nm", "median", "Q_peak [N m] (median)", "viridis"))
    margin = next((c for c in MARGIN_COLUMNS if c in df and df[c].notna().any()), None)
    if margin is not None:
        ok["_margin_mm"] = 1000 * ok[margin].astype(float)
        label = MARGIN_LABELS.get(margin, margin)
        panels.append(("_margin_mm", "min", f"{label} margin [mm] (smallest)", "coolwarm_r"))
    if FEASIBLE_COLUMN in df:
        ok["_feasible"] = ok[FEASIBLE_COLUMN].fillna(False).astype(float)
        panels.append(("_feasible", "mean", "share dynamically feasible", "RdYlGn"))
    if not panels:
        return None
    all_pts = df[cols].to_numpy(float) + origin
    skeleton = []
    if robot is not None:
        for a, b in _segments(robot):
            skeleton += [a[[h, v]], b[[h, v]]]
    bounds = np.vstack([all_pts, *([np.array(skeleton)] if skeleton else [])])
    lo, hi = bounds.min(axis=0), bounds.max(axis=0)
    pad = 0.06 * float(np.max(hi - lo)) + 0.02
    lo, hi = lo - pad, hi + pad
    height = float(np.clip(4.2 * (hi[1] - lo[1]) / (hi[0] - lo[0]), 3.0, 8.0))
    fig = Figure(figsize=(4.6 * len(panels) + 0.6, height + 1.0), layout="constrained")
    axs = fig.subplots(1, len(panels), sharex=True, sharey=True, squeeze=False)[0]
    failed = df[df["status"] != "ok"] if "status" in df else df.iloc[:0]
    for ax, (column, how, title, cmap) in zip(axs, panels, strict=True):
        values = _aggregate(ok, cols, column, how).dropna() if len(ok) else None
        if values is not None and len(values):
            pts = np.array(values.index.tolist(), dtype=float).reshape(-1, 2)
            vmin, vmax = (0.0, 1.0) if column in ("_reached", "_feasible") else (None, None)
            if column == "_margin_mm":
                bound = float(np.nanmax(np.abs(values.to_numpy(float)))) or 1.0
                vmin, vmax = -bound, bound
            _map_panel(ax, fig, pts, values.to_numpy(float), origin, cmap, vmin, vmax)
        if len(failed):
            ax.scatter(
                origin[0] + failed[cols[0]].to_numpy(float),
                origin[1] + failed[cols[1]].to_numpy(float),
                marker="x",
                color="0.3",
                s=12,
                zorder=2,
                label="failed",
            )
        if robot is not None:
            _draw_robot(ax, robot, h, v)
        ax.set_title(title)
        ax.set_xlabel(f"{shown[0]} [m]")
    axs[0].set_xlim(lo[0], hi[0])
    axs[0].set_ylim(lo[1], hi[1])
    for ax in axs:
        ax.set_aspect("equal", adjustable="box")
    axs[0].set_ylabel(f"{shown[1]} [m]")
    handles, labels = axs[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=3, frameon=False)
    hidden = [a for a in axes if a not in shown]
    extra = f", aggregated over {', '.join(hidden)}" if hidden else ""
    others = parameter_columns(df, meta)
    if others:
        extra += f", aggregated over {', '.join(others)}"
    fig.suptitle(f"{meta.get('name', 'sweep')}: workspace map, {len(df)} tasks{extra}")
    return fig


def _positions(series) -> tuple[np.ndarray, list[str] | None]:
    """Positions on the x axis of a parameter's values: the values when numeric, else their ranks."""
    if series.dtype.kind in "if":
        return series.to_numpy(float), None
    text = [_label(v) for v in series]
    labels = sorted(set(text))
    rank = {v: i for i, v in enumerate(labels)}
    return np.array([rank[t] for t in text], dtype=float), labels


def parameters_figure(df, meta: dict):
    """Metrics against each swept parameter (None when no parameter varies)."""
    from matplotlib.figure import Figure

    params = parameter_columns(df, meta)
    if not params:
        return None
    ok = _ok(df).copy()
    metrics: list[tuple[str, str]] = []
    if "q_peak_initial_nm" in df:
        metrics.append(("q_peak_initial_nm", "Q_peak before adaptation [N m]"))
    if "q_peak_nm" in df:
        metrics.append(("q_peak_nm", "Q_peak [N m]" if not metrics else "Q_peak, final plan [N m]"))
    if "q_peak_reduction" in df:
        ok["_reduction"] = 100 * ok["q_peak_reduction"].astype(float)
        metrics.append(("_reduction", "Q_peak reduction [%]"))
    if "reached" in df:
        ok["_reached"] = ok["reached"].fillna(False).astype(float)
        metrics.append(("_reached", "share reached"))
    if FEASIBLE_COLUMN in df:
        ok["_feasible"] = ok[FEASIBLE_COLUMN].fillna(False).astype(float)
        metrics.append(("_feasible", "share dynamically feasible"))
    if not metrics or not len(ok):
        return None
    fig = Figure(figsize=(3.6 * len(params) + 0.8, 2.3 * len(metrics) + 0.8), layout="constrained")
    axs = fig.subplots(len(metrics), len(params), sharex="col", squeeze=False)
    for j, p in enumerate(params):
        x, labels = _positions(ok[p])
        frame = ok.assign(_x=x)
        for i, (m, title) in enumerate(metrics):
            ax = axs[i, j]
            grouped = frame.groupby("_x")[m]
            xs = np.array(sorted(grouped.groups), dtype=float)
            med = grouped.median().reindex(xs).to_numpy(float)
            lo = grouped.quantile(0.25).reindex(xs).to_numpy(float)
            hi = grouped.quantile(0.75).reindex(xs).to_numpy(float)
            ax.fill_between(xs, lo, hi, color="tab:blue", alpha=0.2, lw=0)
            ax.plot(xs, med, "o-", color="tab:blue", ms=3)
            if j == 0:
                ax.set_ylabel(title)
            if labels is not None:
                ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right")
        axs[-1, j].set_xlabel(p)
    fig.suptitle(
        f"{meta.get('name', 'sweep')}: metrics against each parameter "
        "(median over the others, 25-75 % band)"
    )
    return fig


def heatmap_figure(df, meta: dict):
    """Median Q_peak over the first two numeric parameters (None with fewer than two)."""
    from matplotlib.figure import Figure

    params = [p for p in parameter_columns(df, meta) if df[p].dtype.kind in "if"]
    if len(params) < 2 or "q_peak_nm" not in df:
        return None
    a, b = params[:2]
    ok = _ok(df)
    if not len(ok) or ok[a].nunique() > 60 or ok[b].nunique() > 60:
        return None  # random samples: the parameter plots show them
    table = ok.pivot_table(index=b, columns=a, values="q_peak_nm", aggfunc="median")
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    art = ax.imshow(table.to_numpy(float), origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(table.columns)), [f"{v:g}" for v in table.columns])
    ax.set_yticks(range(len(table.index)), [f"{v:g}" for v in table.index])
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.grid(False)
    fig.colorbar(art, ax=ax, label="median Q_peak [N m]")
    fig.suptitle(f"{meta.get('name', 'sweep')}: Q_peak over {a} and {b}")
    return fig


def adapted_rows(df):
    """The rows of the tasks that ran and adapted their compliance."""
    ok = _ok(df)
    if "adaptation_steps" not in ok:
        return ok.iloc[:0]
    return ok[ok["adaptation_steps"].notna()]


def dof_order(df) -> list[str]:
    """The adapted groups in the table's order (``cvec_adapted.<group>`` columns)."""
    return [c.split(".", 1)[1] for c in df.columns if c.startswith("cvec_adapted.")]


def prominent_figure(df, meta: dict):
    """Histogram of the prominent DoF (None without adaptation)."""
    from matplotlib.figure import Figure

    if "prominent_dof" not in df:
        return None
    ok = adapted_rows(df)
    if not len(ok):
        return None
    dofs = dof_order(df)
    names = [*dofs, "none"]
    prominent = ok["prominent_dof"].fillna("none")
    params = parameter_columns(df, meta)
    stack = next((p for p in params if ok[p].nunique() <= MAX_STACK), None)
    fig = Figure(figsize=(max(5.0, 0.8 * len(names) + 2.5), 3.8), layout="constrained")
    ax = fig.subplots()
    x = np.arange(len(names))
    if stack is None:
        counts = prominent.value_counts().reindex(names, fill_value=0).to_numpy()
        ax.bar(x, counts, color="tab:blue")
    else:
        bottom = np.zeros(len(names))
        labels = ok[stack].map(_label)
        for value in sorted(set(labels), key=_sort_key):
            part = prominent[labels == value].value_counts()
            counts = part.reindex(names, fill_value=0).to_numpy(float)
            ax.bar(x, counts, bottom=bottom, label=f"{stack} = {value}")
            bottom += counts
        ax.legend(frameon=False)
    ax.set_xticks(x, names)
    ax.set_ylabel("tasks")
    ax.set_title(f"{meta.get('name', 'sweep')}: prominent DoF of the adapted Cvec, {len(ok)} tasks")
    return fig


def _sort_key(text: str) -> tuple:
    """Numbers in numeric order, then the other values in text order."""
    try:
        return (0, float(text), "")
    except ValueError:
        return (1, 0.0, text)


def _label(value) -> str:
    """A parameter value as text (``null`` for a missing one)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "null"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)
