"""Writing a run folder: ``metrics.json``, ``trajectory.npz``, ``config.yaml``, figures, scene.

A run folder is assembled in a hidden sibling folder and swapped into place at the end
(:class:`pmp_pin.run_folder.Staging`), so a run that fails (or is interrupted) leaves no folder
behind, and an older run of the same name is replaced only by a complete new one; a folder that no
run wrote is never replaced without ``force``. Suites of variants get one folder per variant and
``summary.md`` / ``summary.json``; every run folder holds the marker ``.pmp-pin-run``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .config import variant_name_problem
from .errors import ConfigError, OutputError
from .run_folder import Staging
from .runner import RunResult

SUMMARY_KEYS = (
    "reached",
    "final_error_m",
    "path_max_deviation_m",
    "com_min_margin_m",
    "rom_min_margin_rad",
    "foot_max_drift_m",
    "q_peak_initial_nm",
    "q_peak_adapted_nm",
    "q_peak_nm",
    "q_peak_reduction",
    "q_peak_joint",
    "cvec_adapted",
    "limiting",
    "dynamically_feasible",
    "zmp_min_margin_m",
    "friction_max_ratio",
    "effort_max_ratio",
    "wall_time_s",
)


def to_jsonable(value):
    """Numbers, arrays and containers as plain JSON values.

    A non-finite float (a margin without a constraint is infinite) becomes ``null``: JSON has no
    NaN or infinity, and ``metrics.json`` must parse everywhere.
    """
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


def write_json(path: Path, data) -> None:
    """Write ``data`` as indented, strict JSON (no NaN or infinity, see :func:`to_jsonable`)."""
    path.write_text(json.dumps(to_jsonable(data), indent=2, allow_nan=False) + "\n")


def trajectory_arrays(result: RunResult) -> dict[str, np.ndarray]:
    """The arrays of ``trajectory.npz``: the final plan, and the initial one as ``initial_*``."""
    out: dict[str, np.ndarray] = {}
    scenario, final = result.scenario, result.plan
    assert scenario is not None and final is not None  # a single run (not a suite)
    robot = scenario.robot
    for prefix, p in (("", final), ("initial_", result.initial)):
        if p is None:
            continue
        tr, tq = p.trajectory, p.torques
        assert tq.tau_static is not None  # a plan's torques have their static part
        out.update(
            {
                f"{prefix}t": tr.t,
                f"{prefix}q": tr.q,
                f"{prefix}v": tr.v,
                f"{prefix}a": tr.a,
                f"{prefix}tau": tq.tau,
                f"{prefix}tau_static": tq.tau_static,
                f"{prefix}p_ee": tr.p_ee,
                f"{prefix}p_target": tr.p_target,
                f"{prefix}com": tr.com,
                f"{prefix}compliance": p.compliance,
            }
        )
        for name, tau in (tr.field_torques or {}).items():
            out[f"{prefix}field_{name}"] = tau
        if tr.com_margin is not None:
            out[f"{prefix}com_margin"] = tr.com_margin
        if tr.foot_drift is not None:
            out[f"{prefix}foot_drift"] = tr.foot_drift
        if tq.contact_wrenches is not None:
            out[f"{prefix}contact_wrenches"] = tq.contact_wrenches
        if tq.ground_wrench is not None:
            out[f"{prefix}ground_wrench"] = tq.ground_wrench
        if tq.contacts is not None:
            out[f"{prefix}contact_feasible"] = tq.contacts.feasible
        dyn = p.dynamics
        if dyn is not None and dyn.zmp is not None and dyn.zmp_margin is not None:
            out[f"{prefix}zmp"] = dyn.zmp
            out[f"{prefix}zmp_margin"] = dyn.zmp_margin
        if scenario.per_effector:
            out.update(effector_arrays(tr, prefix))
    out["joint_names"] = np.array(robot.actuated_dof_names)
    out["goal"] = final.trajectory.goal
    out["start"] = final.trajectory.start
    out["task_axes"] = np.array(robot.task_axes)
    support = scenario.support
    if support is not None:
        out["support_vertices"] = support.vertices
        out["support_axes"] = np.array(support.axes)
    return out


def effector_arrays(traj, prefix: str = "") -> dict[str, np.ndarray]:
    """Per-effector arrays of ``trajectory.npz`` (with ``task.effectors`` or a sequence).

    ``effector_frames`` (E,); ``effector_p`` / ``effector_p_target`` (E, N, k) [m] each effector
    and its moving target along the task axes; ``effector_goal`` / ``effector_start`` (E, k) [m];
    the segments of every effector stacked: ``effector_segment_goals`` (S, k) [m],
    ``effector_segment_index`` (S,) (the effector of each) and ``effector_segment_end_s`` (S,) [s]
    (end of each segment's hold, from the Go signal). The initial plan's paths are
    ``initial_effector_p`` / ``initial_effector_p_target``.
    """
    paths = traj.effectors
    out = {
        f"{prefix}effector_p": np.array([p.p for p in paths]),
        f"{prefix}effector_p_target": np.array([p.p_target for p in paths]),
    }
    if prefix:
        return out
    t0 = float(traj.t[0])
    goals, index, ends = [], [], []
    for i, p in enumerate(paths):
        for piece, end in zip(p.target.pieces, p.target.ends, strict=True):
            goals.append(piece.goal)
            index.append(i)
            ends.append(end - t0)
    out.update(
        {
            "effector_frames": np.array([p.frame for p in paths]),
            "effector_goal": np.array([p.goal for p in paths]),
            "effector_start": np.array([p.start for p in paths]),
            "effector_segment_goals": np.array(goals),
            "effector_segment_index": np.array(index),
            "effector_segment_end_s": np.array(ends),
        }
    )
    return out


class _Progress:
    """Counts the slow outputs written (figures, pages) and reports each to a callback."""

    def __init__(self, callback: Callable[[int, str], None] | None):
        self.callback = callback
        self.done = 0

    def __call__(self, label: str) -> None:
        self.done += 1
        if self.callback is not None:
            self.callback(self.done, label)


def progress_steps(result: RunResult, *, html: bool = True, plots: bool = True) -> int:
    """How many times :func:`write_run` calls its ``progress`` for ``result``.

    Once per run for its figures and once for its page; a suite adds its comparison figures and
    its index page.
    """
    per_run = int(html) + int(plots)
    if not result.variants:
        return per_run
    return len(result.variants) * per_run + per_run


def _write_single(
    result: RunResult,
    folder: Path,
    *,
    html: bool,
    plots: bool,
    progress: _Progress | None = None,
    label: str = "",
) -> list[str]:
    progress = progress or _Progress(None)
    prefix = f"{label}: " if label else ""
    notes: list[str] = []
    folder.mkdir(parents=True, exist_ok=True)
    write_json(folder / "metrics.json", result.metrics)
    np.savez_compressed(folder / "trajectory.npz", **trajectory_arrays(result))  # type: ignore[arg-type]
    if result.executions:
        from .execution.report import executed_arrays

        arrays: dict[str, np.ndarray] = {}
        for name, execution in result.executions.items():
            arrays.update(executed_arrays(execution, "" if name == "final" else "initial_"))
        np.savez_compressed(folder / "executed.npz", **arrays)  # type: ignore[arg-type]
    (folder / "config.yaml").write_text(result.config.dump())
    if plots:
        try:
            from .plots import write_figures
        except ImportError:  # pragma: no cover - matplotlib is in the plots extra
            notes.append(
                "figures skipped: matplotlib is not installed (pip install pmp-pin[plots])"
            )
        else:
            write_figures(result, folder / "figures")
        progress(f"{prefix}figures")
    if html:
        try:
            from .viewer import export_scene
        except ImportError:  # pragma: no cover - meshcat is in the viz extra
            notes.append("scene.html skipped: meshcat is not installed (pip install pmp-pin[viz])")
        else:
            export_scene(result, folder / "scene.html", notes=notes)
        progress(f"{prefix}scene.html")
    return notes


def summary(result: RunResult) -> dict:
    """Key metrics of each variant of a suite."""
    return {
        name: {k: r.metrics.get(k) for k in SUMMARY_KEYS if k in r.metrics}
        for name, r in result.variants.items()
    }


def summary_markdown(result: RunResult) -> str:
    """A Markdown table comparing the variants."""
    rows = summary(result)
    cols: list[tuple[str, str]] = [
        ("variant", ""),
        ("reached", "reached"),
        ("final error [mm]", "final_error_m"),
        ("path dev. [mm]", "path_max_deviation_m"),
        ("CoM margin [mm]", "com_min_margin_m"),
        ("RoM margin [deg]", "rom_min_margin_rad"),
        ("Q_peak before [N m]", "q_peak_initial_nm"),
        ("Q_peak [N m]", "q_peak_nm"),
        ("reduction", "q_peak_reduction"),
        ("peak joint", "q_peak_joint"),
    ]
    lines = [f"# {result.name}: {len(rows)} variants", ""]
    lines.append("| " + " | ".join(c for c, _ in cols) + " |")
    lines.append("|" + "---|" * len(cols))
    for name, m in rows.items():
        cells = [name]
        for _, key in cols[1:]:
            cells.append(_cell(key, m.get(key)))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _cell(key: str, value) -> str:
    if value is None:
        return "-"
    if key.endswith("_m") and isinstance(value, float):
        return f"{1000 * value:.2f}"
    if key.endswith("_rad") and isinstance(value, float):
        return f"{math.degrees(value):.1f}"
    if key == "q_peak_reduction":
        return f"{100 * value:.0f} %"
    if isinstance(value, float):
        return f"{value:.1f}"
    return str(value)


def write_run(
    result: RunResult,
    out_dir: Path,
    *,
    html: bool = True,
    plots: bool = True,
    force: bool = False,
    on_commit: Callable[[Path], None] | None = None,
    progress: Callable[[int, str], None] | None = None,
) -> Path:
    """Write a run (or a suite) into ``out_dir`` atomically.

    ``out_dir`` may be new or a run folder a previous run wrote (:mod:`pmp_pin.run_folder`); the
    old run is replaced only by a complete new one, and stays as it was when writing fails.

    Args:
        result: The run.
        out_dir: The run folder.
        html: Write ``scene.html``.
        plots: Write ``figures/``.
        force: Replace an existing folder that is not a run folder (never the current folder, a
            folder holding it, the home folder or the folder holding the config).
        on_commit: Called with the folder once it is in place (signals are held back until it
            returns; see :meth:`pmp_pin.run_folder.Staging.commit`).
        progress: Called with the number of outputs written and what was just written (a
            run's figures, its page, ...), :func:`progress_steps` times in all.

    Returns:
        The folder written.

    Raises:
        OutputError: ``out_dir`` may not be replaced or cannot be written (key ``--out``).
    """
    from . import __version__

    check_variant_names(result)
    protect = [result.config.path] if result.config.path is not None else []
    with Staging(out_dir, force=force, protect=protect) as staging:
        try:
            _write_staging(result, staging, html=html, plots=plots, progress=_Progress(progress))
        except OSError as exc:  # a full disk, a quota: say where, in one line
            where = f" {exc.filename}" if exc.filename else ""
            raise OutputError(
                f"{out_dir}: cannot write{where}: {exc.strerror or exc}", key="--out"
            ) from None
        info = {
            "pmp_pin": __version__,
            "name": result.name,
            "config": None if result.config.path is None else str(result.config.path.resolve()),
        }
        staging.commit(info, on_commit=on_commit)
    return Path(out_dir)


def check_variant_names(result: RunResult) -> None:
    """Refuse variant names that are not one safe folder name (a suite built in code).

    Raises:
        ConfigError: key ``variants[i].name``.
    """
    for index, name in enumerate(result.variants):
        problem = variant_name_problem(name)
        if problem:
            raise ConfigError(problem, key=f"variants[{index}].name")


def _write_staging(
    result: RunResult, staging: Staging, *, html: bool, plots: bool, progress: _Progress
) -> None:
    """Write the run's files into the staging folder (a suite: one folder per variant)."""
    tmp = staging.path
    assert tmp is not None, "write into an entered Staging"
    if result.variants:
        notes = []
        for name, sub in result.variants.items():
            notes += _write_single(
                sub, tmp / name, html=html, plots=plots, progress=progress, label=name
            )
        write_json(tmp / "summary.json", summary(result))
        (tmp / "summary.md").write_text(summary_markdown(result))
        (tmp / "config.yaml").write_text(result.config.dump())
        if plots:
            try:
                from .plots import write_figures
            except ImportError:  # pragma: no cover - matplotlib is in the plots extra
                pass
            else:
                write_figures(result, tmp / "figures")  # the variants side by side
            progress("comparison figures")
        if html and (tmp / next(iter(result.variants)) / "scene.html").exists():
            from .viewer.export import PAGE_NAME, index_page
            from .viewer.page import write_text_atomic

            pages = {name: tmp / name / PAGE_NAME for name in result.variants}
            write_text_atomic(tmp / PAGE_NAME, index_page(result.name, pages, tmp))
            progress(PAGE_NAME)
        elif html:
            progress("scene.html skipped")
    else:
        notes = _write_single(result, tmp, html=html, plots=plots, progress=progress)
    if notes:
        (tmp / "NOTES.txt").write_text("\n".join(dict.fromkeys(notes)) + "\n")
