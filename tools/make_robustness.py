"""Regenerate the generated blocks of ``docs/robustness.md``: what is refused, and why, measured.

Usage::

    python tools/make_robustness.py            # rewrite the blocks in docs/robustness.md
    python tools/make_robustness.py --check    # exit 1 when the page is stale (a test runs this)

The page is prose with blocks between ``<!-- BEGIN generated: NAME -->`` and
``<!-- END generated: NAME -->`` that only this script writes:

``limits``
    The limits on untrusted input, imported from the code (:mod:`pmp_pin.budget`,
    :mod:`pmp_pin.config`, ...), never copied.
``refused``
    Every case of the bad-config corpus (``tests/bad_configs/NN_*.yaml``, whatever its number, so
    cases added later appear by themselves): the file, the key and the message that ``pmp-pin``
    really prints for it, obtained by running it.
``urdfs``
    How many of the URDFs shipped with example-robot-data pass the URDF checks, and why the others
    are refused.
``infeasible``
    The unreachable tasks of ``tests/test_robustness.py``, planned fresh: final error, CoM margin
    and what stopped them.

Paths in messages are written relative to the repository (``<venv>`` for the Python
environment), so the page does not depend on the checkout.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import os
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from generated_page import write_or_check  # noqa: E402  (tools/generated_page.py)

PAGE = ROOT / "docs" / "robustness.md"
CORPUS = ROOT / "tests" / "bad_configs"
BLOCK = re.compile(
    r"(<!-- BEGIN generated: (?P<name>[a-z]+) -->\n)(?P<body>.*?)(<!-- END generated: (?P=name) -->)",
    re.S,
)
QUIET = ["--no-html", "--no-plots", "--quiet"]

INFEASIBLE = [  # (label, config, overrides): the cases of tests/test_robustness.py
    ("planar, 1.5 m forward", "configs/paper/fig3.yaml", ["task.offset=[1.5, 0.0]"]),
    ("planar, 1.0 m up", "configs/paper/fig3.yaml", ["task.offset=[0.0, 1.0]"]),
    ("planar, 1.9 m down (the floor)", "configs/paper/fig3.yaml", ["task.offset=[0.0, -1.9]"]),
    (
        "Talos, 1.5 m forward",
        "configs/humanoids/talos_reach.yaml",
        ["variants=null", "task.offset=[1.5, 0.0, 0.0]"],
    ),
    (
        "Talos, 1.0 m down",
        "configs/humanoids/talos_reach.yaml",
        ["variants=null", "task.offset=[0.3, 0.0, -1.0]"],
    ),
]


def _clean(text: str, *extra: Path) -> str:
    """``text`` with machine-specific paths replaced (the repository's, the environment's)."""
    for path, label in [(p, "<tmp>") for p in extra] + [
        (Path(sys.prefix), "<venv>"),
        (ROOT, ""),
    ]:
        for form in {str(path), str(path.resolve())}:
            text = text.replace(form + os.sep, f"{label}/" if label else "")
            text = text.replace(form, label or ".")
    return text


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


# ---------------------------------------------------------------------- blocks
def limits_block() -> str:
    """The limits on untrusted input, as the code defines them."""
    from pmp_pin import budget, config, integrator

    simulate = importlib.import_module("pmp_pin.simulate")  # pmp_pin.simulate is the function

    rows = [
        (
            "integration steps of a run",
            f"{budget.MAX_STEPS:,}",
            "`pmp_pin.budget.MAX_STEPS`",
            "every plan (its relaxation included) and every plan of an adaptation, estimated from "
            "the config before anything runs; `--max-steps N` (`max_steps=`) raises it",
        ),
        (
            "samples of a plan",
            f"{budget.MAX_SAMPLES:,}",
            "`pmp_pin.budget.MAX_SAMPLES`",
            "one every `integrator.record_dt` (each holds q, v, a, the frames, every field's torque)",
        ),
        (
            "size of a config file",
            f"{config.MAX_CONFIG_BYTES // 1024} KiB",
            "`pmp_pin.config.MAX_CONFIG_BYTES`",
            "also the longest `--set` value",
        ),
        (
            "values in a config",
            f"{config.MAX_YAML_NODES:,}",
            "`pmp_pin.config.MAX_YAML_NODES`",
            "scalars, lists and mappings once aliases are expanded (an alias bomb stops here)",
        ),
        (
            "nesting of lists and mappings",
            f"{config.MAX_YAML_DEPTH}",
            "`pmp_pin.config.MAX_YAML_DEPTH`",
            "aliases expanded; a recursive alias is refused",
        ),
        (
            "length of an integer literal",
            f"{config.MAX_INT_CHARS} characters",
            "`pmp_pin.config.MAX_INT_CHARS`",
            "and every number must be finite and within the float range",
        ),
        (
            "largest step of one coordinate",
            f"{integrator.MAX_STEP_RAD:g} rad or m",
            "`pmp_pin.integrator.MAX_STEP_RAD`",
            "a larger step (or a non-finite one, at any Runge-Kutta stage) is a divergence",
        ),
        (
            "start posture beyond a joint limit",
            f"{simulate.MAX_BEYOND_WALLS:g} wall lengths",
            "`pmp_pin.simulate.MAX_BEYOND_WALLS`",
            "deeper is refused (`robot.posture`)",
        ),
    ]
    lines = ["| limit | value | defined by | counts |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {_cell(d)} |" for a, b, c, d in rows]
    return "\n".join(lines) + "\n"


def _case_header(path: Path) -> tuple[str, str]:
    """The case's expected key and its command (see ``tests/bad_configs/README.md``)."""
    key, command = "", "validate"
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if line.startswith("# expect: "):
            key = line[len("# expect: ") :].partition(": ")[0]
        elif line.startswith("# command: "):
            command = line[len("# command: ") :].strip()
    return key, command


def run_case(path: Path, work: Path) -> str:
    """The line ``pmp-pin`` prints on stderr for a corpus case (run in ``work``)."""
    from pmp_pin.cli import main

    _, command = _case_header(path)
    args = [command, str(path)]
    if command == "run":
        args += ["--out", str(work / "out"), *QUIET]
    err = io.StringIO()
    here = Path.cwd()
    os.chdir(work)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(args)
    finally:
        os.chdir(here)
    line = err.getvalue().strip()
    return f"exit {code}: {line}"


def refused_block() -> str:
    """Every corpus case with the key and message it really produces."""
    cases = sorted(CORPUS.glob("[0-9]*_*.yaml"), key=lambda p: int(p.name.split("_")[0]))
    lines = [
        f"{len(cases)} cases, each run by `tests/test_cli.py` (exit 2, one line, nothing written):",
        "",
        "| case | key | message |",
        "|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for path in cases:
            key, command = _case_header(path)
            out = run_case(path, work)
            prefix = f"exit 2: pmp-pin: error: {path}: "
            if out.startswith(prefix) and out[len(prefix) :].startswith(f"{key}: "):
                message = out[len(prefix) + len(key) + 2 :]
            else:  # not what the case expects: show all of it (the corpus test fails too)
                key, message = "?", out
            name = path.name + (" (run)" if command == "run" else "")
            lines.append(f"| `{name}` | `{key}` | {_cell(_clean(message, work))} |")
    return "\n".join(lines) + "\n"


def urdfs_block() -> str:
    """How the URDFs of example-robot-data fare with the URDF checks."""
    from importlib.metadata import version

    from example_robot_data.utils import getModelPath

    from pmp_pin.errors import ModelError
    from pmp_pin.urdf_checks import check_urdf

    models = Path(getModelPath(""))
    files = sorted(models.rglob("*.urdf"))
    refused = []
    for path in files:
        try:
            check_urdf(path)
        except ModelError as exc:
            reason = str(exc).replace(f"{path}: ", "")
            refused.append(f"- `{path.relative_to(models)}`: {_clean(reason)}")
    lines = [
        f"{len(files) - len(refused)} of the {len(files)} URDFs shipped with example-robot-data "
        f"{version('example-robot-data')} pass; the others are refused for:",
        "",
        *refused,
    ]
    return "\n".join(lines) + "\n"


def infeasible_block() -> str:
    """The unreachable tasks, planned fresh (no adaptation)."""
    from pmp_pin.config import load_config
    from pmp_pin.runner import run

    lines = ["| task | final error | CoM margin | limiting |", "|---|---|---|---|"]
    for label, config, overrides in INFEASIBLE:
        m = run(load_config(ROOT / config, ["adaptation=null", *overrides]), progress=False).metrics
        lines.append(
            f"| {label} | {1000 * m['final_error_m']:.0f} mm | "
            f"{1000 * m['com_min_margin_m']:.1f} mm | `{m['limiting']}` |"
        )
    return "\n".join(lines) + "\n"


BLOCKS = {
    "limits": limits_block,
    "refused": refused_block,
    "urdfs": urdfs_block,
    "infeasible": infeasible_block,
}


def render(text: str) -> str:
    """The page with every generated block rewritten.

    Raises:
        SystemExit: when a block of :data:`BLOCKS` is missing from the page.
    """
    found = {m["name"] for m in BLOCK.finditer(text)}
    missing = sorted(set(BLOCKS) - found)
    if missing:
        raise SystemExit(f"{PAGE}: no generated block for {', '.join(missing)}")
    bodies = {name: make() for name, make in BLOCKS.items() if name in found}
    return BLOCK.sub(lambda m: m.group(1) + bodies[m["name"]] + m.group(4), text)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (1: ``--check`` found the page stale)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    args = parser.parse_args(argv)
    new = render(PAGE.read_text())
    return write_or_check(
        PAGE, new, label="docs/robustness.md", script="tools/make_robustness.py", check=args.check
    )


if __name__ == "__main__":
    sys.exit(main())
