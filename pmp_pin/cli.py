"""The ``pmp-pin`` command line: a thin layer over :func:`pmp_pin.load_config` and :func:`pmp_pin.run`.

Exit codes: 0 on success, 2 on bad input (one line on stderr, ``pmp-pin: error: <file>: <key>:
<what>``, no traceback), 1 on an internal error, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from . import __version__
from .errors import PmpError


class Interrupted(Exception):
    """SIGINT or SIGTERM arrived."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other bad input."""

    def error(self, message: str):
        """Print ``pmp-pin: error: <message>`` and exit 2 (argparse prints the usage too)."""
        print(f"pmp-pin: error: {_one_line(message)} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``pmp-pin``."""
    parser = _Parser(
        prog="pmp-pin",
        description="Passive Motion Paradigm whole-body reaching on Pinocchio.",
    )
    parser.add_argument("--version", action="version", version=f"pmp-pin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    run = sub.add_parser("run", help="plan a task from a YAML config and write its outputs")
    run.add_argument("config", type=Path, help="YAML task file")
    run.add_argument("--out", type=Path, help="output folder (default: runs/<name>)")
    run.add_argument("--no-html", action="store_true", help="do not write scene.html")
    run.add_argument("--no-plots", action="store_true", help="do not write figures/*.png")
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a config value (YAML syntax), repeatable",
    )
    run.add_argument("--quiet", action="store_true", help="no progress bars, no summary")

    val = sub.add_parser("validate", help="check a config without running it")
    val.add_argument("config", type=Path)
    val.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")

    sw = sub.add_parser(
        "sweep", help="run a config's sweep: block (many tasks) and write a results table"
    )
    sw.add_argument("config", type=Path, help="YAML task file with a sweep: block")
    sw.add_argument("--out", type=Path, help="output folder (default: runs/<name>)")
    sw.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="processes (default: all cores; not with an address)",
    )
    sw.add_argument(
        "--scheduler",
        metavar="ADDRESS|local",
        help="run on a Dask cluster: a scheduler address (tcp://host:8786) or 'local' (LocalCluster)",
    )
    sw.add_argument("--resume", action="store_true", help="complete the table in --out")
    sw.add_argument("--no-plots", action="store_true", help="do not write figures/*.png")
    sw.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    sw.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")

    sub.add_parser("robots", help="list the example-robot-data models")

    view = sub.add_parser("view", help="re-export scene.html from a saved run folder")
    view.add_argument("run_dir", type=Path)
    view.add_argument("--out", type=Path, help="HTML file (default: RUN_DIR/scene.html)")
    return parser


def _on_signal(signum, frame):  # pragma: no cover - exercised by subprocess tests
    raise Interrupted(signal.Signals(signum).name)


def _error(message: str) -> int:
    print(f"pmp-pin: error: {_one_line(message)}", file=sys.stderr)
    return 2


def cmd_run(args) -> int:
    """``pmp-pin run``."""
    from .config import load_config
    from .errors import ConfigError
    from .output import write_run
    from .runner import run

    config = load_config(args.config, args.set)
    out = args.out or Path("runs") / config.name
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out} exists and is not a folder", key="--out", file=config.file_label)
    try:
        result = run(config, progress=not args.quiet)
    except PmpError as exc:  # planning errors (divergence, start posture) name the config
        raise exc.at(file=config.file_label) from None
    folder = write_run(result, out, html=not args.no_html, plots=not args.no_plots)
    if not args.quiet:
        print(_report(result, folder))
    return 0


def _report(result, folder: Path) -> str:
    runs = result.variants or {result.name: result}
    lines = []
    for name, r in runs.items():
        m = r.metrics
        text = (
            f"{name}: reached={m['reached']} final error {1000 * m['final_error_m']:.3f} mm, "
            f"Q_peak {m['q_peak_nm']:.1f} N m"
        )
        if "q_peak_initial_nm" in m:
            text += (
                f" (from {m['q_peak_initial_nm']:.1f}, -{100 * m['q_peak_reduction']:.0f} % "
                f"in {m['adaptation_steps']} steps)"
            )
        if m.get("limiting"):
            text += f", limited by {m['limiting']}"
        lines.append(text)
    lines.append(f"wrote {folder}")
    return "\n".join(lines)


def cmd_validate(args) -> int:
    """``pmp-pin validate``: the config, its robot, fields and support, and the start posture.

    Everything ``run`` checks before it plans is checked here, so a config that validates fails
    a run only by diverging.
    """
    from .config import load_config
    from .runner import compliance_groups
    from .scenario import build_scenario, load_robot
    from .simulate import check_start

    config = load_config(args.config, args.set)
    configs = [config.variant(n) for n in config.variant_names] or [config]
    robot = None
    for sub in configs:
        try:
            robot = (
                robot
                if robot is not None and sub.spec.robot == config.spec.robot
                else load_robot(sub)
            )
            scenario = build_scenario(sub, robot)
            scenario.composer.start(scenario.robot.q0)
            check_start(scenario.composer, scenario.robot.q0)
            if sub.spec.adaptation is not None:
                compliance_groups(scenario)
        except PmpError as exc:
            raise exc.at(file=sub.file_label) from None
        print(f"{sub.name}: ok ({scenario.robot.describe()})")
    if config.spec.sweep is not None:
        from .sweeps.spec import expand

        print(f"{config.name}: sweep of {len(expand(config))} tasks ok")
    return 0


def cmd_sweep(args) -> int:
    """``pmp-pin sweep``: every task of the config's ``sweep:`` block, into ``results.parquet``."""
    from .config import load_config
    from .errors import ConfigError
    from .sweeps import EXTRA_HINT, missing_dependencies

    missing = missing_dependencies(dask=args.scheduler is not None)
    if missing:
        return _error(f"pmp-pin sweep needs {', '.join(missing)}: {EXTRA_HINT}")
    from .sweeps.driver import run_sweep, write_outputs

    config = load_config(args.config, args.set)
    label = config.file_label
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"must be >= 1, got {args.workers}", key="--workers", file=label)
    executor = "local"
    if args.scheduler is not None:
        executor = "dask" if args.scheduler == "local" else args.scheduler
        if "://" not in executor and executor != "dask":
            raise ConfigError(
                f"must be a scheduler address (tcp://host:8786) or 'local', got {args.scheduler!r}",
                key="--scheduler",
                file=label,
            )
        if args.workers is not None and executor != "dask":
            raise ConfigError(
                "sets the processes of the local pool or of --scheduler local, not of a running "
                "cluster",
                key="--workers",
                file=label,
            )
    out = args.out or Path("runs") / config.name
    try:
        run = run_sweep(
            config,
            out=out,
            executor=executor,
            workers=args.workers,
            resume=args.resume,
            progress=not args.quiet,
        )
    except PmpError as exc:  # an unreachable scheduler
        raise exc.at(file=label) from None
    except (Interrupted, KeyboardInterrupt) as exc:
        run = getattr(exc, "sweep_run", None)
        if run is None:
            raise
        write_outputs(run, figures=False)
        print(
            f"pmp-pin: interrupted ({str(exc) or 'SIGINT'}); kept {len(run.rows)} of "
            f"{len(run.sweep)} tasks in {out / 'results.parquet'}; complete it with --resume",
            file=sys.stderr,
        )
        return 130
    write_outputs(run, figures=not args.no_plots)
    if not args.quiet:
        failed = sum(1 for r in run.rows if r.get("status") != "ok")
        print(
            f"{config.name}: {len(run.rows)} tasks ({run.ran} run now, {failed} failed) in "
            f"{run.seconds:.1f} s on {run.executor}\nwrote {out}"
        )
    return 0


def cmd_robots(args) -> int:
    """``pmp-pin robots``."""
    from .robot import example_robot_data_names

    print("\n".join(example_robot_data_names()))
    return 0


def cmd_view(args) -> int:
    """``pmp-pin view``."""
    from .viewer import export_run_dir

    out = export_run_dir(args.run_dir, args.out)
    print(f"wrote {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2, --help/--version exit 0
        return int(exc.code or 0)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        signal.signal(s, _on_signal)
    try:
        commands = {
            "run": cmd_run,
            "validate": cmd_validate,
            "sweep": cmd_sweep,
            "robots": cmd_robots,
            "view": cmd_view,
        }
        return commands[args.command](args)
    except PmpError as exc:
        return _error(str(exc))
    except (Interrupted, KeyboardInterrupt) as exc:
        name = str(exc) or "SIGINT"
        print(f"pmp-pin: interrupted ({name}); no output written", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal error: say so, briefly, with a pointer to debug
        print(
            f"pmp-pin: internal error: {type(exc).__name__}: {_one_line(exc)} "
            "(set PMP_PIN_DEBUG=1 for a traceback)",
            file=sys.stderr,
        )
        import os

        if os.environ.get("PMP_PIN_DEBUG"):
            raise
        return 1
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
