"""Fill the README's measured numbers from the JSON the runs write.

Usage::

    python tools/make_readme.py            # rewrite the blocks of README.md
    python tools/make_readme.py --check    # exit 1 when README.md is stale (a test runs this)

Every measured number of ``README.md`` sits between two markers, ``<!-- begin:NAME -->`` and
``<!-- end:NAME -->``, and :data:`BLOCKS` renders each block from generated data only:

* ``benchmarks/results.json``, written by ``python benchmarks/run_benchmarks.py`` (the speed table,
  the viewer's page sizes and export times, the machine they were measured on);
* ``docs/results.json``, written by ``python tools/make_results.py`` with ``docs/results.md`` (the
  paper's Fig. 3 reduction beside ours, the smallest reduction of Figs. 4-6);
* ``tests/test_viewer_browser.py``'s ``POSE_TOLERANCE`` (what the browser tests assert).

A number a source does not hold (a benchmark part not run, an older ``results.json``) is rendered
``n/a``, never guessed, so the page stays what the data says. After a benchmark run or a new
results page, run this script again; ``--check`` compares README.md with what it renders.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BENCHMARKS = ROOT / "benchmarks" / "results.json"
RESULTS = ROOT / "docs" / "results.json"
BROWSER_TEST = ROOT / "tests" / "test_viewer_browser.py"
NA = "n/a"


class Sources:
    """The generated data the blocks read; a missing file or key reads as None."""

    def __init__(self, bench: dict | None, results: dict | None, tolerance: float | None):
        self.bench = bench or {}
        self.results = results or {}
        self.tolerance = tolerance

    @classmethod
    def load(cls, root: Path = ROOT) -> Sources:
        """The sources of the repository at ``root``."""
        bench = _json(root / BENCHMARKS.relative_to(ROOT))
        results = _json(root / RESULTS.relative_to(ROOT))
        test = root / BROWSER_TEST.relative_to(ROOT)
        found = (
            re.search(r"^POSE_TOLERANCE = ([0-9.eE+-]+)", test.read_text(), re.M)
            if (test.is_file())
            else None
        )
        return cls(bench, results, float(found.group(1)) if found else None)

    def b(self, path: str) -> float | None:
        """A number of ``benchmarks/results.json`` by dotted path, or None."""
        return _get(self.bench, path)

    def r(self, path: str) -> float | None:
        """A number of ``docs/results.json`` by dotted path, or None."""
        return _get(self.results, path)


def _json(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _get(data: dict, path: str):
    value = data
    for key in path.split("."):
        if not isinstance(value, dict) or key not in value:
            return None
        value = value[key]
    if isinstance(value, int | float) and not isinstance(value, bool):
        return value if math.isfinite(value) else None
    return value


# ------------------------------------------------------------------------------- number formats
def duration(seconds: float | None) -> str:
    """A time: ``4.7 ms``, ``123 ms``, ``1.52 s``."""
    if seconds is None:
        return NA
    if seconds < 0.01:
        return f"{1000 * seconds:.1f} ms"
    if seconds < 1.0:
        return f"{1000 * seconds:.0f} ms"
    return f"{seconds:.2f} s"


def times(ratio: float | None, digits: int = 1) -> str:
    """A ratio: ``2.9×``."""
    return NA if ratio is None else f"{ratio:.{digits}f}×"


def small(value: float | None, unit: str) -> str:
    """A small magnitude to one significant digit: ``0.005 mm``."""
    return NA if value is None else f"{abs(value):.1g} {unit}"


def megabytes(value: float | None) -> str:
    """A size: ``5.5 MB``, ``0.90 MB``."""
    if value is None:
        return NA
    return f"{value:.2f} MB" if value < 1 else f"{value:.1f} MB"


def count(value: float | None) -> str:
    """A whole number."""
    return NA if value is None else f"{int(value)}"


# ------------------------------------------------------------------------------------- blocks
def speed(s: Sources) -> str:
    """The Speed table (``benchmarks/results.json``)."""
    pink = []
    for key, label in (("pink_1ms", "at 1 ms"), ("pink_5ms", "at our 5 ms step")):
        pink.append(
            f"{label} {duration(s.b(f'pink.{key}.seconds'))} "
            f"(feet drift {small(s.b(f'pink.{key}.feet_drift_mm'), 'mm')})"
        )
    rows = [
        (
            "1 s planar reach (default integrator, 5 ms steps, torques and metrics included)",
            duration(s.b("planar.fast.seconds")),
            f"{times(s.b('planar.speedup_vs_reference'), 0)} faster than the paper's explicit "
            f"Euler at 0.1 ms (itself compiled: {duration(s.b('planar.reference.seconds'))}); "
            f"hand path within {small(s.b('planar.hand_path_vs_reference_mm'), 'mm')}, Q_peak "
            f"within {small(s.b('planar.q_peak_vs_reference_pct'), '%')}; "
            f"{times(s.b('planar.fast.ratio_to_floor'))} the Pinocchio kernel floor",
        ),
        (
            f"full Fig. 3 adaptation ({count(s.b('adaptation.all_cores.steps'))} steps, "
            f"{count(s.b('adaptation.all_cores.evaluations'))} plans)",
            duration(s.b("adaptation.all_cores.seconds")),
            f"{times(s.b('adaptation.all_cores.ratio_to_floor'))} the kernel floor of its plans",
        ),
        (
            "1 s Talos reach, both soles held",
            duration(s.b("talos.fast.seconds")),
            f"Pink on the same reach, its loop alone: {pink[0]}, {pink[1]}; ours: feet drift "
            f"{small(s.b('talos.fast.feet_drift_mm'), 'mm')}; "
            f"{times(s.b('talos.fast.ratio_to_floor'))} the kernel floor",
        ),
    ]
    lines = ["| | time | against |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines)


def machine(s: Sources) -> str:
    """Where and when the benchmarks ran (``benchmarks/results.json``)."""
    load = s.b("machine.load_average")
    load_text = NA if not isinstance(load, list) or not load else f"{load[0]:.1f}"
    return (
        f"Measured in one run on {count(s.b('machine.cores'))} cores "
        f"({s.b('machine.date') or NA}, load average {load_text} at the start; "
        "`docs/performance.md`, `python benchmarks/run_benchmarks.py`):"
    )


VIEWER_ROWS = (
    ("fig3", "`configs/paper/fig3.yaml` (planar body)"),
    ("talos_forward", "`configs/humanoids/talos_reach.yaml`, forward"),
    ("talos_low", "`configs/humanoids/talos_reach.yaml`, low"),
)


def viewer(s: Sources) -> str:
    """The viewer's page sizes and export times (``benchmarks/results.json``, ``viewer``)."""
    lines = [
        "| run | motion | page, compressed / plain | export |",
        "|---|---|---|---|",
    ]
    for key, label in VIEWER_ROWS:
        v = f"viewer.{key}"
        motion, frames = s.b(f"{v}.motion_s"), s.b(f"{v}.frames")
        shown = (
            NA if motion is None or frames is None else f"{motion:.1f} s, {count(frames)} frames"
        )
        lines.append(
            f"| {label} | {shown} | {megabytes(s.b(f'{v}.page_mb'))} / "
            f"{megabytes(s.b(f'{v}.page_uncompressed_mb'))} | {duration(s.b(f'{v}.export_s'))} |"
        )
    return "\n".join(lines)


def fig3(s: Sources) -> str:
    """Fig. 3's Q_peak reduction beside the paper's (``docs/results.json``)."""
    ours = s.r("figures.fig3.fig3.reduction_pct")
    paper = s.r("paper.fig3_reduction_pct")
    return (
        f"the adaptation lowers Q_peak by {NA if ours is None else f'{ours:.0f} %'} "
        f"(paper {NA if paper is None else f'−{paper:.0f} %'})"
    )


def variants(s: Sources) -> str:
    """The smallest Q_peak reduction over the variants of Figs. 4-6 (``docs/results.json``)."""
    drops = [
        run.get("reduction_pct")
        for key in ("fig4", "fig5", "fig6")
        for run in (s.r(f"figures.{key}") or {}).values()
    ]
    if not drops or any(d is None for d in drops):
        return f"drops by {NA}"
    return f"drops by {math.floor(min(drops)):.0f} % or more"


def tolerance(s: Sources) -> str:
    """What the browser tests assert of the animated poses (``tests/test_viewer_browser.py``)."""
    return NA if s.tolerance is None else f"{s.tolerance:g}"


def cold(s: Sources) -> str:
    """The cold run against the plain script (``benchmarks/results.json``, ``cold``)."""
    run, plain = s.b("cold.pmp_pin_run.wall_s"), s.b("cold.plain_script.wall_s")
    ratio = s.b("cold.run_vs_plain_wall")
    return f"{duration(run)} against {duration(plain)}, {times(ratio, 2)} its wall time"


BLOCKS: dict[str, Callable[[Sources], str]] = {
    "fig3": fig3,
    "variants": variants,
    "viewer": viewer,
    "browser-tolerance": tolerance,
    "speed-machine": machine,
    "speed": speed,
    "cold": cold,
}
"""Every block of README.md by name, and what renders it."""


def render(text: str, sources: Sources) -> tuple[str, list[str]]:
    """README text with every block rendered, and the blocks it lacks.

    A block written on one line stays on one line; a block whose markers stand on their own lines
    gets its content on the lines between them.
    """
    missing = []
    for name, block in BLOCKS.items():
        pattern = re.compile(
            rf"(<!-- begin:{re.escape(name)} -->)(.*?)(<!-- end:{re.escape(name)} -->)", re.S
        )
        found = pattern.search(text)
        if found is None:
            missing.append(name)
            continue
        content = block(sources)
        if found[2].startswith("\n"):  # markers on their own lines
            content = f"\n{content}\n"
        text = text[: found.start(2)] + content + text[found.end(2) :]
    return text, missing


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (1: ``--check`` found README.md stale)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if README.md is stale")
    parser.add_argument("--readme", type=Path, default=README, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    current = args.readme.read_text()
    fresh, missing = render(current, Sources.load())
    if missing:
        print(f"make_readme: {args.readme}: no block {', '.join(missing)}", file=sys.stderr)
        return 1
    if fresh == current:
        print(f"make_readme: {args.readme} is up to date", file=sys.stderr)
        return 0
    if args.check:
        changed = [
            f"  line {i}: {a!r}"
            for i, (a, b) in enumerate(
                zip(current.splitlines(), fresh.splitlines(), strict=False), 1
            )
            if a != b
        ]
        print(f"make_readme: {args.readme} is stale:", *changed[:10], sep="\n", file=sys.stderr)
        print("  run python tools/make_readme.py", file=sys.stderr)
        return 1
    args.readme.write_text(fresh)
    print(f"make_readme: wrote {args.readme}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
