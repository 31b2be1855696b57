"""Regenerate the generated block of ``docs/collision.md``: the example reaches, measured.

Usage::

    python tools/make_collision.py            # rewrite the block in docs/collision.md
    python tools/make_collision.py --check    # exit 1 when the page is stale (a test runs this)

The block between ``<!-- BEGIN generated: examples -->`` and ``<!-- END generated: examples -->``
holds, for each example config with a distance field, the plan with the field and the same plan
without it (``enabled: false`` for self-collision, which still measures; a gain of 1e-6 N for the
obstacles): whether it reached, the smallest distance and its pair, what limited it, Q_peak and the
peak joint acceleration. The ``remedies`` block holds the Talos collision configs as they were
written and as shipped (:data:`REMEDIES`): their dynamic feasibility, what it took.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PAGE = ROOT / "docs" / "collision.md"
BLOCK = re.compile(
    r"(<!-- BEGIN generated: (?P<name>[a-z]+) -->\n)(?P<body>.*?)(<!-- END generated: (?P=name) -->)",
    re.S,
)
EXAMPLES = [  # (label, config, variant, overrides with the field, overrides without it)
    (
        "planar body past a box",
        "configs/paper/planar_obstacle.yaml",
        "past",
        [],
        ["fields.obstacles.gain=1e-6"],
    ),
    (
        "planar body, a wall across the path",
        "configs/paper/planar_obstacle.yaml",
        "blocked",
        [],
        ["fields.obstacles.gain=1e-6"],
    ),
    (
        "Talos over a table edge",
        "configs/humanoids/talos_table.yaml",
        None,
        [],
        ["fields.obstacles.gain=1e-6"],
    ),
    (
        "Talos, right hand across the body to the left hip",
        "configs/humanoids/talos_self_collision.yaml",
        "on",
        [],
        ["fields.self_collision.enabled=false"],
    ),
]


REMEDIES = [  # (config, variant, label, overrides): how the collision configs became feasible
    ("configs/humanoids/talos_table.yaml", None, "2 s, uniform Cvec (before)",
     ["task.duration=2.0", "adaptation=null"]),
    ("configs/humanoids/talos_table.yaml", None, "3 s, uniform Cvec", ["adaptation=null"]),
    ("configs/humanoids/talos_table.yaml", None, "2 s, adapted", ["task.duration=2.0"]),
    ("configs/humanoids/talos_table.yaml", None, "3 s, adapted (shipped)", []),
    ("configs/humanoids/talos_self_collision.yaml", "on", "1.5 s, margin auto (before)",
     ["task.duration=1.5", "support.margin=auto"]),
    ("configs/humanoids/talos_self_collision.yaml", "on", "2.5 s, margin auto",
     ["support.margin=auto"]),
    ("configs/humanoids/talos_self_collision.yaml", "on", "2.5 s, margin 0.07 m (shipped)", []),
]  # fmt: skip


def _plan(path: str, variant: str | None, overrides: list[str]):
    from pmp_pin.config import load_config
    from pmp_pin.runner import run

    config = load_config(ROOT / path, overrides)
    config = config.variant(variant) if variant else config
    return run(config, progress=False)


def _acc(result) -> tuple[float, str]:
    robot = result.scenario.robot
    a = np.abs(result.trajectory.a[:, robot.actuated_v_idx]).max(axis=0)
    return float(a.max()), robot.actuated_dof_names[int(np.argmax(a))]


def _row(label: str, field: str, result) -> str:
    m = result.metrics
    key = "self_collision_min_distance" if "self_collision_min_distance_m" in m else None
    key = key or "obstacle_min_distance"
    acc, joint = _acc(result)
    limiting = m["limiting"] or "-"
    return (
        f"| {label} | {field} | {'yes' if m['reached'] else 'no'} | "
        f"{1000 * m['final_error_m']:.2f} | {1000 * m[key + '_m']:.1f} | `{m[key + '_pair']}` | "
        f"{limiting} | {m['q_peak_nm']:.0f} ({m['q_peak_joint']}) | {acc:.1f} ({joint}) |"
    )


def examples() -> str:
    """The table of the example reaches, with and without their field."""
    lines = [
        "| reach | field | reached | final error [mm] | min distance [mm] | closest pair | limiting "
        "| Q_peak [N m] | peak joint acceleration [rad/s^2] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for label, path, variant, with_field, without in EXAMPLES:
        where = f"`{path}`" + (f" `{variant}`" if variant else "")
        lines.append(_row(f"{label} ({where})", "on", _plan(path, variant, with_field)))
        lines.append(_row("", "off", _plan(path, variant, without)))
    return "\n".join(lines) + "\n"


def remedies() -> str:
    """The collision configs as they were and as shipped: what made them dynamically feasible."""
    lines = [
        "| config | plan | ZMP margin [mm] | friction | effort (joint) | Q_peak [N m] "
        "| peak joint acceleration [rad/s^2] | min distance [mm] | dynamically feasible |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    last = None
    for path, variant, label, overrides in REMEDIES:
        result = _plan(path, variant, overrides)
        m = result.metrics
        key = "self_collision_min_distance_m" if variant else "obstacle_min_distance_m"
        acc, joint = _acc(result)
        where = f"`{path}`" + (f" `{variant}`" if variant else "")
        lines.append(
            f"| {where if where != last else ''} | {label} | "
            f"{1000 * m['zmp_min_margin_m']:.1f} | {m['friction_max_ratio']:.2f} | "
            f"{m['effort_max_ratio']:.2f} ({m['effort_limiting_joint']}) | {m['q_peak_nm']:.0f} | "
            f"{acc:.1f} ({joint}) | {1000 * m[key]:.1f} | "
            f"{'yes' if m['dynamically_feasible'] else '**no**'} |"
        )
        last = where
    return "\n".join(lines) + "\n"


def render(text: str) -> str:
    """``text`` with every generated block rewritten."""
    makers = {"examples": examples, "remedies": remedies}

    def replace(match: re.Match) -> str:
        return match.group(1) + makers[match.group("name")]() + match.group(4)

    return BLOCK.sub(replace, text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if the page is stale")
    args = parser.parse_args(argv)
    text = PAGE.read_text()
    new = render(text)
    if args.check:
        if new == text:
            print("up to date")
            return 0
        diff = difflib.unified_diff(text.splitlines(), new.splitlines(), lineterm="", n=0)
        print(f"{PAGE} is stale:\n" + "\n".join(diff))
        return 1
    PAGE.write_text(new)
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
