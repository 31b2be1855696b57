"""Export scenes: from a run result, from a saved run folder, or from arrays (one code path).

Everything ends in :func:`export` ``(robot, data, path)``: :func:`export_scene` builds the
:class:`~.data.SceneData` from a :class:`~pmp_pin.runner.RunResult`, :func:`export_run_dir` from a
run folder's ``config.yaml`` and ``trajectory.npz``.
"""

from __future__ import annotations

import html
import os
import stat
import time
import zipfile
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import MeshPathError, OutputError
from ..robot import Robot
from ..run_folder import MARKER, is_pmp_pin_page
from .data import SceneData
from .errors import RunDirError, ViewerError
from .frames import DEFAULT_FPS
from .ghost import GhostData, plan_ghost
from .page import generator_meta, render_page, write_text_atomic
from .scene import build_scene

if TYPE_CHECKING:
    from ..config import Config

PAGE_NAME = "scene.html"
ADAPTED_PLAN = "adapted Cvec plan"
"""What the robot of an adapted run's page plays (the plan before adaptation is a ghost)."""


class ExportReport(NamedTuple):
    """What an export wrote.

    Attributes:
        path: The page.
        size_bytes: Size of the page [bytes].
        seconds: Wall time of the export [s].
        frames: Animation frames.
        commands: meshcat commands in the page.
        notes: What the page shows differently from the model (a geometry meshcat could not
            load, a stick figure for a robot without visuals); the page lists them too.
    """

    path: Path
    size_bytes: int
    seconds: float
    frames: int
    commands: int
    notes: tuple[str, ...] = ()


def export(
    robot: Robot,
    data: SceneData,
    path: str | Path,
    *,
    fps: float = DEFAULT_FPS,
    loop: bool = True,
    compress: bool = True,
    ghost: GhostData | None = None,
    ghosts: tuple[GhostData, ...] = (),
) -> ExportReport:
    """Write the offline animated page of a motion.

    Args:
        robot: The robot that planned the motion.
        data: The motion's arrays.
        path: The HTML file to write (parent folders are created).
        fps: Animation frames per second of motion (at most 100).
        loop: Repeat the animation forever.
        compress: gzip the commands inside the page (about half the size).
        ghost: A motion executed in a physics engine, shown beside the plan, or None.
        ghosts: More motions shown beside it (the plan before adaptation).

    Returns:
        The page written, its size and the time taken.

    Raises:
        ViewerError: for arrays that do not fit the robot, or a page that cannot be written.
    """
    start = time.perf_counter()
    scene = build_scene(robot, data, fps=fps, loop=loop, ghost=ghost, ghosts=ghosts)
    text = render_page(scene, compress=compress)
    path = Path(path)
    write_text_atomic(path, text)
    return ExportReport(
        path=path,
        size_bytes=path.stat().st_size,
        seconds=time.perf_counter() - start,
        frames=int(scene.info["frames"]),
        commands=len(scene.commands),
        notes=tuple(scene.info.get("notes", ())),
    )


def export_scene(result, path: str | Path, *, notes: list[str] | None = None, **options) -> Path:
    """Write the page of a run (``pmp-pin run`` writes ``<run>/scene.html`` with it).

    Args:
        result: A :class:`pmp_pin.runner.RunResult`. For a suite of variants each variant's page
            goes to ``<path's folder>/<variant>/<path's name>`` and ``path`` becomes an index
            linking to them.
        path: The HTML file to write.
        notes: When given, each page's notes (:attr:`ExportReport.notes`) are appended to it as
            ``scene.html: <note>`` (``pmp-pin run`` writes them to ``NOTES.txt``).
        **options: ``fps``, ``loop``, ``compress`` of :func:`export`.

    Returns:
        ``path``.

    Raises:
        ViewerError: for a result without a planned motion.
    """
    path = Path(path)
    if result.variants:
        from ..output import check_variant_names

        check_variant_names(result)  # each names one folder next to the index
        pages = {
            name: export_scene(sub, path.parent / name / path.name, notes=notes, **options)
            for name, sub in result.variants.items()
        }
        write_text_atomic(path, index_page(result.name, pages, path.parent))
        return path
    if result.scenario is None or result.trajectory is None:
        raise ViewerError(f"run {result.name!r} has no planned motion to show", file=str(path))
    robot = result.scenario.robot
    data = SceneData.from_trajectory(
        result.trajectory,
        robot.task_axes,
        result.scenario.support,
        name=result.name,
        obstacles=result.scenario.obstacles,
    )
    executed = getattr(result, "executions", {}).get("final")
    if executed is not None:
        from ..execution.report import executed_arrays

        options.setdefault("ghost", _ghost(executed_arrays(executed)))
    if (
        result.initial is not None
    ):  # adapted: the robot plays the adapted plan, the other is a ghost
        first = result.initial
        data = replace(data, plan=ADAPTED_PLAN)
        options.setdefault(
            "ghosts",
            (plan_ghost(robot, first.trajectory.t, first.trajectory.q, first.compliance),),
        )
    try:
        report = export(robot, data, path, **options)
    except MeshPathError as exc:  # a mesh coal cannot load: the config's model is at fault
        from ..loading import robot_source_key

        raise exc.at(key=robot_source_key(result.config), file=result.config.file_label) from None
    if notes is not None:
        notes += [f"{path.name}: {note}" for note in report.notes]
    return report.path


def export_run_dir(
    run_dir: str | Path, out: str | Path | None = None, *, force: bool = False, **options
) -> Path:
    """Re-export the page of a saved run folder (``pmp-pin view RUN_DIR [--out FILE]``).

    The robot is rebuilt from the folder's ``config.yaml`` (the resolved config, with absolute
    paths) and its load; the motion is read from ``trajectory.npz``. A suite folder (one
    sub-folder per variant) gets each variant's page and an index.

    Args:
        run_dir: The folder ``pmp-pin run`` wrote.
        out: The HTML file (default ``RUN_DIR/scene.html``). An existing file is replaced only
            when it is a page pmp-pin wrote, or with ``force``.
        force: Replace an existing file that is not a page pmp-pin wrote (never a folder, nor
            a file the run folder is made of: ``config.yaml``, ``trajectory.npz``, ...).
        **options: ``fps``, ``loop``, ``compress`` of :func:`export`.

    Returns:
        The page written.

    Raises:
        RunDirError: for a missing folder, a missing or unreadable ``trajectory.npz`` or
            ``config.yaml``.
        OutputError: key ``--out``, for a page (a suite's: any of its pages) that may not replace
            what is there; checked before anything is written.
        PmpError: for a config or robot that no longer loads (naming the file and key).
    """
    run_dir = Path(run_dir)
    for page, folder in _page_targets(run_dir, out):
        check_page_target(page, folder, force=force)
    return _export_run_dir(run_dir, out, options, {})


RUN_FILES = ("config.yaml", "trajectory.npz", "metrics.json", "summary.json", "summary.md", MARKER)
"""Files of a run folder that ``pmp-pin view`` never overwrites, even with ``force``."""


def _page_targets(run_dir: Path, out) -> list[tuple[Path, Path]]:
    """The pages :func:`export_run_dir` would write, each with the run folder it shows."""
    out = Path(out) if out is not None else run_dir / PAGE_NAME
    if not run_dir.is_dir():
        return []  # _export_run_dir says why
    if (run_dir / "trajectory.npz").exists():
        return [(out, run_dir)]
    pages = [(out, run_dir)]
    if (run_dir / "summary.json").exists():
        for v in sorted(p.parent for p in run_dir.glob("*/trajectory.npz")):
            pages += _page_targets(v, out.parent / v.name / out.name)
    return pages


def check_page_target(path: Path, run_dir: Path, *, force: bool = False) -> None:
    """Whether the page ``path`` may be written (see :func:`export_run_dir`).

    Raises:
        OutputError: key ``--out``.
    """
    try:
        st = os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):
        return  # a new page (writing it says when its folder cannot be made)
    except OSError as exc:
        raise OutputError(f"{path}: cannot read: {exc.strerror}", key="--out") from None
    if stat.S_ISDIR(st.st_mode):
        raise OutputError(f"{path} is a folder (pass the HTML file to write)", key="--out")
    real = os.path.realpath(path)
    if any(real == os.path.realpath(run_dir / name) for name in RUN_FILES):
        raise OutputError(
            f"{path} is a file of the run folder {run_dir}; pmp-pin view never replaces it, "
            "even with --force (use another --out)",
            key="--out",
        )
    if not force and not is_pmp_pin_page(path):
        raise OutputError(
            f"{path} is not a page pmp-pin wrote (use another --out, or --force to replace it)",
            key="--out",
        )


def _export_run_dir(run_dir: Path, out, options: dict, robots: dict) -> Path:
    out = Path(out) if out is not None else run_dir / PAGE_NAME
    if not run_dir.exists():
        raise RunDirError("run folder not found", file=str(run_dir))
    if not run_dir.is_dir():
        raise RunDirError("not a folder (pass the run folder pmp-pin run wrote)", file=str(run_dir))
    if not (run_dir / "trajectory.npz").exists():
        variants = sorted(p.parent for p in run_dir.glob("*/trajectory.npz"))
        if variants and (run_dir / "summary.json").exists():
            pages = {
                v.name: _export_run_dir(v, out.parent / v.name / out.name, options, robots)
                for v in variants
            }
            write_text_atomic(out, index_page(_suite_name(run_dir), pages, out.parent))
            return out
        raise RunDirError(
            "no trajectory.npz: not a run folder written by pmp-pin run", file=str(run_dir)
        )
    robot, config = _run_robot(run_dir, robots)
    from ..obstacles import obstacles_of

    arrays = _read_npz(run_dir / "trajectory.npz")
    data = _run_data(run_dir / "trajectory.npz", config.name, obstacles_of(config), arrays)
    if (run_dir / "executed.npz").exists():
        options = {**options, "ghost": _ghost(_read_npz(run_dir / "executed.npz"))}
    if all(f"initial_{k}" in arrays for k in ("t", "q", "compliance")):
        data = replace(data, plan=ADAPTED_PLAN)
        ghost = plan_ghost(
            robot, arrays["initial_t"], arrays["initial_q"], arrays["initial_compliance"]
        )
        options = {**options, "ghosts": (ghost,)}
    try:
        return export(robot, data, out, **options).path
    except MeshPathError as exc:
        from ..loading import robot_source_key

        raise exc.at(key=robot_source_key(config), file=config.file_label) from None


def _suite_name(run_dir: Path) -> str:
    """The ``name`` of a suite folder's ``config.yaml`` (the folder's name when it has none)."""
    import yaml

    try:
        name = yaml.safe_load((run_dir / "config.yaml").read_text()).get("name")
    except (OSError, yaml.YAMLError, AttributeError):
        name = None
    return name if isinstance(name, str) and name else run_dir.name


def _run_robot(run_dir: Path, robots: dict) -> tuple[Robot, Config]:
    """The robot of a run folder's config, and the config.

    A robot already loaded for the same ``robot:`` section is reused.
    """
    from ..config import load_config
    from ..scenario import load_robot

    config_path = run_dir / "config.yaml"
    if not config_path.is_file():
        raise RunDirError("no config.yaml: cannot rebuild the robot of this run", file=str(run_dir))
    config = load_config(config_path)
    if config.variant_names:
        raise RunDirError(
            "config.yaml has variants but the folder has a trajectory.npz: pass a variant's folder",
            file=str(config_path),
        )
    key = config.spec.robot.model_dump_json()
    if key not in robots:
        robots[key] = load_robot(config)
    return robots[key].with_load(config.spec.task.load), config


def _read_npz(npz_path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(npz_path, allow_pickle=False) as npz:
            return {key: npz[key] for key in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise RunDirError(f"cannot read: {exc}", file=str(npz_path)) from exc


def _ghost(arrays: dict[str, np.ndarray]) -> GhostData:
    """The ghost of an execution's arrays, its legend saying whether the robot fell."""
    fell = bool(arrays.get("fell", False))
    label = "MuJoCo execution (ghost)" + (" - fell" if fell else "")
    return GhostData.from_arrays(arrays, label=label)


def _run_data(npz_path: Path, name: str, obstacles=(), arrays=None) -> SceneData:
    if arrays is None:
        arrays = _read_npz(npz_path)
    try:
        return SceneData.from_arrays(arrays, name=name, source=str(npz_path), obstacles=obstacles)
    except ViewerError as exc:
        raise RunDirError(exc.message, file=str(npz_path)) from exc


def index_page(title: str, pages: dict[str, Path], folder: Path) -> str:
    """A small offline page linking to each variant's page (relative links)."""
    items = "".join(
        f'<li><a href="{html.escape(Path(p).relative_to(folder).as_posix())}">'
        f"{html.escape(name)}</a></li>"
        for name, p in pages.items()
    )
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head><meta charset="utf-8">'
        f"{generator_meta()}"
        f"<title>{html.escape(title)} — pmp_pin</title></head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n<p>One animated scene per variant:</p>\n"
        f"<ul>{items}</ul>\n</body>\n</html>\n"
    )
