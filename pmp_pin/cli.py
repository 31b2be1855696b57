"""The ``pmp-pin`` command line: a thin layer over :func:`pmp_pin.load_config` and :func:`pmp_pin.run`.

Exit codes: 0 on success, 2 on bad input (one line on stderr, ``pmp-pin: error: <file>: <key>:
<what>``, no traceback), 1 on an internal error, 130 when interrupted.

Interrupts: the first SIGINT or SIGTERM stops the command (``Interrupted``); every later one is
only counted, so the clean-up that follows (the staging folder, the adaptation's workers) runs to
its end and the command prints one line and exits 130 however many signals arrive. A signal that
arrives once the run folder is in place is too late to cancel it: the command completes (exit 0).
"""

from __future__ import annotations

import argparse
import gc
import os
import signal
import sys
from pathlib import Path

from . import __version__
from .errors import PmpError


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived (a ``KeyboardInterrupt``: ``except Exception`` does not catch it)."""


class _Signals:
    """What the signal handler saw during one command.

    Attributes:
        received: Names of the signals that arrived, in order.
        raised: An ``Interrupted`` is on its way up (later signals are only counted).
        done: The run folder is in place (signals no longer cancel anything).
    """

    def __init__(self):
        self.pid = os.getpid()
        self.received: list[str] = []
        self.raised = False
        self.done = False
        self._unraisable = sys.unraisablehook

    def handler(self, signum, frame):  # pragma: no cover - exercised by subprocess tests
        """The SIGINT/SIGTERM handler: raise once, then only count."""
        if os.getpid() != self.pid:  # a forked worker before it set its own handlers
            return
        self.received.append(signal.Signals(signum).name)
        if not (self.raised or self.done):
            self.raised = True
            raise Interrupted(self.received[0])

    def unraisable(self, info) -> None:
        """``sys.unraisablehook``: drop an interrupt that Python could not propagate, silently.

        Such an interrupt (raised in a ctypes callback of the JIT compiler, in a finalizer) is
        lost: the next signal raises again, and the command stops before writing anything.
        """
        if isinstance(info.exc_value, KeyboardInterrupt):
            self.raised = False
            return
        self._unraisable(info)  # pragma: no cover - another library's problem

    @property
    def pending(self) -> bool:
        """A signal arrived and the run folder is not in place."""
        return bool(self.received) and not self.done

    def check(self) -> None:
        """Stop here when a signal arrived whose interrupt was lost."""
        if self.pending:
            self.raised = True
            raise Interrupted(self.received[0])

    def finish(self, folder: Path) -> None:
        """The run folder is in place (``write_run``'s ``on_commit``)."""
        self.done = True


_signals = _Signals()


class _StartupGC:
    """The cyclic garbage collector paused while a command starts (imports, config, model).

    Importing numba, pydantic and pmp_pin and validating a config allocate ~10^5 long-lived
    objects and no garbage cycles worth collecting, yet they trigger ~200 collections, ~0.07 s of
    a planar reach's cold start (measured with ``gc.callbacks``). The collector is paused from the
    command's start to :meth:`started` (called once the command is set up, before its work) and
    restored as it was; the command line (``exiting``) also freezes what the start-up allocated,
    so that later collections skip it (``gc.freeze``). A command in-process (``main``, tests)
    only pauses and restores.
    """

    def __init__(self):
        self.was_enabled = False
        self.exiting = False
        self.paused = False

    def pause(self, exiting: bool) -> None:
        self.was_enabled, self.exiting, self.paused = gc.isenabled(), exiting, True
        gc.disable()

    def started(self) -> None:
        """The command is set up: the collector runs again (as it did before the command)."""
        if not self.paused:
            return
        self.paused = False
        if self.exiting:
            gc.freeze()
        if self.was_enabled:
            gc.enable()


_startup_gc = _StartupGC()


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other bad input."""

    def error(self, message: str):
        """Print ``pmp-pin: error: <message>`` and exit 2 (argparse prints the usage too)."""
        print(f"pmp-pin: error: {_one_line(message)} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def _one_line(text: object) -> str:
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
    run.add_argument(
        "--force",
        action="store_true",
        help="replace an --out folder that is not a run folder (never the current folder, "
        "a folder holding it or the config, the home folder)",
    )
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
    _max_steps_option(run)
    run.add_argument(
        "--execute",
        action="store_true",
        help="also execute the plan in MuJoCo (execution: in the config; needs pmp-pin[sim])",
    )

    val = sub.add_parser("validate", help="check a config without running it")
    val.add_argument("config", type=Path)
    val.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    _max_steps_option(val)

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

    sub.add_parser(
        "robots", help="list the example-robot-data models (humanoids and the tested ones marked)"
    )

    ins = sub.add_parser(
        "inspect", help="show a robot's frames, joints, limits and suggested feet and hands"
    )
    ins.add_argument(
        "target",
        metavar="ROBOT|URDF|CONFIG",
        help="an example-robot-data name (see pmp-pin robots), a URDF file or a YAML config",
    )
    ins.add_argument("--json", action="store_true", help="print one JSON object")
    ins.add_argument(
        "--floating-base", action="store_true", help="URDF only: add a free-flyer root joint"
    )

    view = sub.add_parser("view", help="re-export scene.html from a saved run folder")
    view.add_argument(
        "run_dir",
        type=Path,
        metavar="RUN_DIR",
        help="a folder written by pmp-pin run (for a suite, its top folder: one page per variant)",
    )
    view.add_argument("--out", type=Path, help="HTML file (default: RUN_DIR/scene.html)")
    view.add_argument(
        "--force", action="store_true", help="replace an --out file that is not a pmp-pin page"
    )
    return parser


def _max_steps_option(parser: argparse.ArgumentParser) -> None:
    """``--max-steps N``: the integration steps a run may take in all (default: MAX_STEPS)."""
    from .budget import MAX_STEPS

    def steps(text: str) -> int:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
        if not (value >= 1 and value.is_integer()):  # also refuses nan and inf
            raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
        return int(value)

    parser.add_argument(
        "--max-steps",
        type=steps,
        default=MAX_STEPS,
        metavar="N",
        help=f"integration steps the run may take in all (default {MAX_STEPS:.0e}; 1e7 works)",
    )


def _error(message: str) -> int:
    print(f"pmp-pin: error: {_one_line(message)}", file=sys.stderr)
    return 2


def cmd_run(args) -> int:
    """``pmp-pin run``."""
    from .config import load_config
    from .output import write_run
    from .run_folder import check_out
    from .runner import run

    overrides = list(args.set)
    if args.execute:  # the config's own execution: section, or the defaults
        overrides.append("execution.engine=mujoco")
    config = load_config(args.config, overrides, max_steps=args.max_steps)
    out = args.out or Path("runs") / config.name
    protect = [config.path] if config.path is not None else []
    check_out(out, force=args.force, protect=protect)  # before minutes of planning
    _startup_gc.started()
    report = None if args.quiet else _RunReport()
    if report is not None:
        from .numba_cache import set_compile_notice

        set_compile_notice(lambda text: print(f"pmp-pin: {text}", file=sys.stderr, flush=True))
    try:
        result = run(config, progress=not args.quiet, on_result=report)
    except PmpError as exc:  # planning errors (divergence, start posture) name the config
        raise exc.at(file=config.file_label) from None
    finally:
        if report is not None:
            set_compile_notice(None)
    _signals.check()
    from .progress import progress_bar

    total = _outputs(result, html=not args.no_html, plots=not args.no_plots)
    with progress_bar(total, "writing", enabled=report is not None and total > 1) as bar:
        folder = write_run(
            result,
            out,
            html=not args.no_html,
            plots=not args.no_plots,
            force=args.force,
            on_commit=_signals.finish,
            progress=lambda done, label: bar(done),
        )
    if report is not None:
        print(f"wrote {folder}")
    return 0


def _outputs(result, *, html: bool, plots: bool) -> int:
    """How many steps :func:`~pmp_pin.output.write_run` reports (``progress``) for a run."""
    from .output import progress_steps

    return progress_steps(result, html=html, plots=plots)


class _RunReport:
    """Prints each run's line as it finishes (a suite: one per variant), its notes once."""

    def __init__(self):
        self.seen: set[str] = set()

    def __call__(self, name: str, result) -> None:
        print(run_line(name, result.metrics), flush=True)
        for note in result.metrics.get("notes", []):
            if note not in self.seen:  # the variants of a suite often share one
                self.seen.add(note)
                print(f"  note: {note}", flush=True)


def run_line(name: str, m: dict) -> str:
    """The one-line summary of a run's metrics that ``pmp-pin run`` prints."""
    text = (
        f"{name}: reached={m['reached']} final error {1000 * m['final_error_m']:.3f} mm, "
        f"Q_peak {m['q_peak_nm']:.1f} N m"
    )
    if "q_peak_initial_nm" in m:
        text += (
            f" (from {m['q_peak_initial_nm']:.1f}, -{100 * m['q_peak_reduction']:.0f} % "
            f"in {m['adaptation_steps']} steps)"
        )
    if m.get("limiting") == "time" and m.get("settle_needed_s") is not None:
        text += (
            f", limited by time (the hand was still converging: task.settle: "
            f"{m['settle_needed_s']:g} lets it arrive)"
        )
    elif m.get("limiting"):
        text += f", limited by {m['limiting']}"
    adapted = "initial_execution" in m
    for key, label in (("initial_execution", "initial"), ("execution", "adapted")):
        if key in m:
            label = label if adapted else "plan"
            e = m[key]
            state = f"fell at {e['fell_at_s']:.2f} s" if e["fell"] else "stayed up"
            text += f"; {e['engine']} ({label}): {state}"
    return text


def cmd_validate(args) -> int:
    """``pmp-pin validate``: the config, its robot, fields and support, and the start posture.

    Everything ``run`` checks before it plans is checked here, so a config that validates fails
    a run only by diverging.
    """
    from .config import load_config
    from .runner import compliance_groups
    from .scenario import build_scenario, load_robot
    from .simulate import check_start

    config = load_config(args.config, args.set, max_steps=args.max_steps)
    configs = [config.variant(n) for n in config.variant_names] or [config]
    robot = None
    for index, sub in enumerate(configs):
        try:
            robot = (
                robot
                if robot is not None and sub.spec.robot == config.spec.robot
                else load_robot(sub)
            )
            scenario = build_scenario(sub, robot)
            if sub.spec.execution is not None:
                from .execution.run import check_execution

                check_execution(scenario)
            scenario.composer.start(scenario.robot.q0)
            check_start(scenario.composer, scenario.robot.q0)
            if sub.spec.adaptation is not None:
                compliance_groups(scenario)
        except PmpError as exc:
            if config.variant_names:  # as run says it
                exc.under(f"variants[{index}]")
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
    _startup_gc.started()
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
        partial = getattr(exc, "sweep_run", None)
        if partial is None:
            raise
        write_outputs(partial, figures=False)
        print(
            f"pmp-pin: interrupted ({str(exc) or 'SIGINT'}); kept {len(partial.rows)} of "
            f"{len(partial.sweep)} tasks in {out / 'results.parquet'}; complete it with --resume",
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
    """``pmp-pin robots``: one model a line, humanoids and the models tested here marked."""
    from .inspect import catalogue

    print(catalogue())
    return 0


def cmd_inspect(args) -> int:
    """``pmp-pin inspect``: what a model offers a config (no kernels are loaded)."""
    import json

    from .inspect import inspect_target

    report = inspect_target(args.target, floating_base=args.floating_base)
    print(json.dumps(report.to_dict(), indent=2, allow_nan=False) if args.json else report.text())
    return 0


def cmd_view(args) -> int:
    """``pmp-pin view``."""
    from .viewer import export_run_dir

    out = export_run_dir(args.run_dir, args.out, force=args.force)
    print(f"wrote {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (the signal handlers are restored on return)."""
    return _main(argv, exiting=False)


def console() -> None:
    """The ``pmp-pin`` script: :func:`main`, then exit.

    Signals are ignored from the end of the command on: the process is ending, and a late Ctrl-C
    must not print a traceback.
    """
    sys.exit(_main(None, exiting=True))


def _main(argv: list[str] | None, exiting: bool) -> int:
    global _signals
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2, --help/--version exit 0
        return int(exc.code or 0)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    _signals = state = _Signals()
    _startup_gc.pause(exiting)
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        signal.signal(s, state.handler)
    sys.unraisablehook = state.unraisable
    try:
        commands = {
            "run": cmd_run,
            "validate": cmd_validate,
            "sweep": cmd_sweep,
            "robots": cmd_robots,
            "view": cmd_view,
            "inspect": cmd_inspect,
        }
        return commands[args.command](args)
    except KeyboardInterrupt as exc:  # Interrupted, or an interrupt before our handlers
        state.raised = True
        return _interrupted(state.received[0] if state.received else str(exc) or "SIGINT")
    except PmpError as exc:
        if state.pending:  # an error that an interrupt caused
            return _interrupted(state.received[0])
        return _error(str(exc))
    except Exception as exc:  # an internal error: say so, briefly, with a pointer to debug
        if state.pending:
            return _interrupted(state.received[0])
        print(
            f"pmp-pin: internal error: {type(exc).__name__}: {_one_line(exc)} "
            "(set PMP_PIN_DEBUG=1 for a traceback)",
            file=sys.stderr,
        )
        if os.environ.get("PMP_PIN_DEBUG"):
            raise
        return 1
    finally:
        _startup_gc.started()  # a command that ended (or failed) before it was set up
        state.raised = True  # from here on signals are only counted
        quiet = exiting or bool(state.received)  # a signal arrived: the process is ending
        for s, handler in previous.items():
            signal.signal(s, signal.SIG_IGN if quiet else handler)
        if not quiet:
            sys.unraisablehook = state._unraisable
        if exiting:  # the command line: the process exits next
            _before_exit()


def _interrupted(name: str) -> int:
    print(f"pmp-pin: interrupted ({name}); no output written", file=sys.stderr)
    return 130


def _before_exit() -> None:
    """Let the interpreter exit without a cyclic garbage collection of everything still alive.

    At exit Python collects every module's objects (numba's and pydantic's registries): ~0.2 s of
    a planar run's cold start. The process ends right after, so nothing is lost: atexit handlers
    and finalizers still run, memory goes back with the process.
    """
    gc.freeze()


if __name__ == "__main__":  # pragma: no cover
    console()
