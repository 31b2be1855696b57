"""Execute the shipped plans in MuJoCo and write ``docs/execution.md`` (every number on it).

Usage::

    python tools/make_execution.py                  # all: docs/execution.md, .json, figures
    python tools/make_execution.py --only fig3      # one config (the page keeps the others' rows)
    python tools/make_execution.py --check          # exit 1 if the page's numbers are stale
    python tools/make_execution.py --check --only fig3

Each config is run with :func:`pmp_pin.runner.run` and ``execution.engine=mujoco`` (the defaults
of ``execution:``): the paper's Fig. 3 (its uniform and its adapted plan, the foot free on the
ground), every plan of every shipped humanoid config (``configs/humanoids/*.yaml``, found by
:data:`CONFIGS`; the three reaches are named by their robot) and the reach across the body with
the default ``support.margin`` (what its config's margin is for). The numbers go to
``docs/execution.json``, the
page ``docs/execution.md`` is rendered from them, and the execution figures of Fig. 3 and of the
Talos variants are copied to ``docs/figures/execution/``. ``--check`` runs the configs again and
compares with ``docs/execution.json`` (MuJoCo is deterministic; tolerances absorb another CPU's
rounding): never edit the page by hand, run the script again.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

HUMANOID_DIR = ROOT / "configs" / "humanoids"
REACHES = {"talos": "talos_reach", "g1": "g1_reach", "icub": "icub_reach"}
"""The three robots' reach configs, named by their robot on the page."""
CONFIGS: dict[str, tuple[Path, tuple[str, ...]]] = {
    "fig3": (ROOT / "configs" / "paper" / "fig3.yaml", ()),
    **{name: (HUMANOID_DIR / f"{stem}.yaml", ()) for name, stem in REACHES.items()},
    **{
        path.stem: (path, ())
        for path in sorted(HUMANOID_DIR.glob("*.yaml"))
        if path.stem not in REACHES.values()
    },
    # what talos_self_collision's support.margin is for: the same plan with the default margin
    "talos_self_collision_margin_auto": (
        HUMANOID_DIR / "talos_self_collision.yaml",
        ("variants=null", "support.margin=auto", "name=talos_self_collision_margin_auto"),
    ),
}
"""Fig. 3, every shipped humanoid config (``configs/humanoids/*.yaml``) and a comparison, in page
order: name -> (config, overrides)."""
NOTES = {
    "talos_self_collision_margin_auto": (
        "This is `talos_self_collision` `on` with the default `support.margin` (auto, a fifth of "
        "the soles' width) instead of its config's 0.07 m: what that margin is for."
    ),
}
"""A sentence that says what a comparison row is."""
FIGURES = {"fig3", "talos"}
"""Configs whose execution figures the page embeds."""
DOCS = ROOT / "docs"
PAGE = DOCS / "execution.md"
DATA = DOCS / "execution.json"
FIGURE_DIR = DOCS / "figures" / "execution"
KEYS = (
    "fell",
    "fell_at_s",
    "fell_because",
    "hand_final_error_m",
    "hand_max_tracking_error_m",
    "foot_max_slip_m",
    "foot_max_tilt_deg",
    "torque_saturated_s",
    "saturated_joints",
    "min_normal_force_n",
)


def planar_cop(result, plan) -> list[float] | None:
    """The planned CoP range along the foot [m] of a fixed-base planar plan, or None.

    ``y_CoP = tau_ankle / F_z`` with ``F_z = M (g + a_com,z)`` from the plan's own accelerations
    (the foot resting on the ground; Pinocchio's foot has no mass).
    """
    robot = result.scenario.robot
    if robot.floating_base or len(robot.task_axes) != 2:
        return None
    model, data = robot.model, robot.model.createData()
    traj, tau = plan.trajectory, plan.torques.tau
    mass, g = pin.computeTotalMass(model), -model.gravity.linear[2]
    cop = []
    for q, v, a, t in zip(traj.q, traj.v, traj.a, tau[:, 0], strict=True):
        pin.centerOfMass(model, data, q, v, a)
        cop.append(t / (mass * (g + data.acom[0][2])))
    return [float(min(cop)), float(max(cop))]


def foot_cop_outside(result, plan) -> float | None:
    """How far outside its sole [m] the plan's contact split puts a foot's CoP (max), or None.

    Each foot's wrench ``[f; tau]`` at its contact frame (origin in the sole plane:
    ``torques.contacts.wrench_contact``) has its centre of pressure at ``(-tau_y, tau_x) / f_z`` in
    that frame, where the sole's outline (before the cone's simplification) is given. 0 when every
    loaded foot's CoP is inside its sole.
    """
    from pmp_pin.support import Support

    contacts = plan.torques.contacts
    if contacts is None:
        return None
    worst = 0.0
    for i, surface in enumerate(plan.torques.surfaces):
        sole = Support.polygon(surface.outline)
        w = contacts.wrench_contact[:, i]
        loaded = w[:, 2] > 1.0
        cop = np.column_stack([-w[loaded, 4], w[loaded, 3]]) / w[loaded, 2:3]
        if len(cop):
            worst = max(worst, float(-sole.signed_distance(cop).min()))
    return max(worst, 0.0)


def rows_of(name: str, result) -> dict[str, dict]:
    """The page's rows of one config: one per executed plan."""
    runs = result.variants or {result.name: result}
    out = {}
    for variant, r in runs.items():
        m = r.metrics
        for key, plan, label in (
            ("initial_execution", r.initial, "uniform Cvec"),
            ("execution", r.plan, "adapted Cvec" if r.initial is not None else "plan"),
        ):
            if key not in m or plan is None:
                continue
            e = m[key]
            row = {k: e[k] for k in KEYS}
            row.update(
                config=name,
                run=variant,
                plan=label,
                q_peak_nm=plan.torques.q_peak,
                plan_final_error_m=plan.metrics["final_error_m"],
                effort_max_ratio=_effort_ratio(r.scenario.robot, plan),
                dynamically_feasible=plan.metrics["dynamically_feasible"],
                zmp_min_margin_m=plan.metrics["zmp_min_margin_m"],
            )
            outside = foot_cop_outside(r, plan)
            if outside is not None:
                row["foot_cop_outside_m"] = outside
            cop = planar_cop(r, plan)
            if cop is not None:
                row["planned_cop_m"] = cop
                sup = r.scenario.config.spec.support.com_interval
                row["foot_m"] = list(sup)
            out[f"{variant}: {label}"] = row
    return out


def _effort_ratio(robot, plan) -> float:
    effort = np.asarray(robot.model.effortLimit)[robot.actuated_v_idx]
    ok = (effort > 0) & (effort < 1e10)
    return float((np.abs(plan.torques.tau[:, ok]) / effort[ok]).max())


def run_config(name: str, out: Path, figures: bool = True) -> dict[str, dict]:
    """Run one config with execution, write its run folder under ``out``, return its rows."""
    from pmp_pin.config import load_config
    from pmp_pin.output import write_run
    from pmp_pin.runner import run

    path, overrides = CONFIGS[name]
    config = load_config(path, ["execution.engine=mujoco", *overrides])
    start = time.perf_counter()
    result = run(config, progress=False)
    folder = write_run(result, out / name, html=False, plots=figures and name in FIGURES)
    print(f"make_execution: {name} in {time.perf_counter() - start:.0f} s", file=sys.stderr)
    rows = rows_of(name, result)
    for row in rows.values():
        sub = folder / row["run"] if result.variants else folder
        row["_figure"] = str(sub / "figures" / "execution.png")
    return rows


# ---------------------------------------------------------------------- page
def _mm(x) -> str:
    return f"{1e3 * x:.2f}"


def _fell(row) -> str:
    if not row["fell"]:
        return "stayed up"
    return f"**fell** at {row['fell_at_s']:.2f} s ({row['fell_because']})"


def render(rows: dict[str, dict], environment: str) -> str:
    """``docs/execution.md`` from the rows."""
    by_config: dict[str, list] = {}
    for key, row in rows.items():
        by_config.setdefault(row["config"], []).append((key, row))
    lines = [
        "<!-- generated by tools/make_execution.py: do not edit, run the script again -->",
        "# The plans executed in MuJoCo",
        "",
        "Generated by `python tools/make_execution.py`: each shipped config is run with",
        "`execution.engine=mujoco` (the defaults of `execution:`, `docs/config.md`) and its plans",
        "executed in MuJoCo, the robot standing on free feet with nothing holding it, tracking the",
        "plan with its own inverse-dynamics torques plus joint PD at 1 ms (`docs/method.md`,",
        "*Execution in a physics engine*). The numbers below are this script's output.",
        "",
        environment,
        "",
    ]
    if "fig3" in by_config:
        lines += _fig3_text(dict(by_config["fig3"]))
    lines += [
        "## Every executed plan",
        "",
        "| config | plan | Q_peak [N m] | max effort ratio | ZMP margin [mm] | dynamically "
        "feasible | MuJoCo | hand final error [mm] | hand tracking max [mm] | foot slip [mm] | "
        "foot tilt [deg] | saturated [s] | saturated joints |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for config, items in by_config.items():
        for _, row in items:
            label = row["plan"] if row["run"] == config else f"{row['run']}: {row['plan']}"
            lines.append(
                f"| {config} | {label} | {row['q_peak_nm']:.1f} | {row['effort_max_ratio']:.2f} | "
                f"{1000 * row['zmp_min_margin_m']:.1f} | "
                f"{'yes' if row['dynamically_feasible'] else '**no**'} | "
                f"{_fell(row)} | {_mm(row['hand_final_error_m'])} | "
                f"{_mm(row['hand_max_tracking_error_m'])} | {_mm(row['foot_max_slip_m'])} | "
                f"{row['foot_max_tilt_deg']:.2f} | {row['torque_saturated_s']:.3f} | "
                f"{', '.join(row['saturated_joints']) or '-'} |"
            )
    lines += [
        "",
        "*ZMP margin*, *dynamically feasible*: the plan's `zmp_min_margin_m` and",
        "`dynamically_feasible` (`docs/method.md`, *Dynamic feasibility*).",
        "*Max effort ratio*: the plan's largest `|tau_i| / tau_max,i` (URDF effort limits); above 1",
        "the actuators cannot apply the plan's torques and MuJoCo clamps them. *Fell*: a foot tilted",
        "more than 10 deg (`tilt`) or the CoM dropped below half its height (`com`); the execution",
        "stops there. Only the soles touch anything in MuJoCo: the links have no contact geometry",
        "and the config's `obstacles:` are not in its scene, so a plan through the body or an",
        "obstacle (the demonstration `talos_self_collision` `off`) goes through it there too; what",
        "the distance fields do shows in the plan only.",
        "",
    ]
    lines += _humanoid_text(by_config)
    for config, items in by_config.items():
        if config not in FIGURES:
            continue
        lines += [f"## Figures: {config}", ""]
        for key, row in items:
            if row["plan"] == "uniform Cvec":
                continue  # one figure per run holds both of its plans
            name = _figure_name(row)
            lines += [f"![{key}](figures/execution/{name})", ""]
    return "\n".join(lines).rstrip() + "\n"


def _figure_name(row) -> str:
    return f"{row['config']}_{row['run']}.png".replace("fig3_fig3", "fig3")


def _fig3_text(rows: dict) -> list[str]:
    uni = next((r for r in rows.values() if r["plan"] == "uniform Cvec"), None)
    ada = next((r for r in rows.values() if r["plan"] == "adapted Cvec"), None)
    if uni is None or ada is None:
        return []
    lo, hi = uni["foot_m"]
    u_lo, u_hi = uni["planned_cop_m"]
    a_lo, a_hi = ada["planned_cop_m"]
    text = (
        f"The planar body is fixed at the ankle in the paper (and in Pinocchio). In MuJoCo its foot "
        f"rests on the ground, free. The foot spans y = {lo:.2f} to {hi:.2f} m about the ankle. The "
        f"**uniform** plan needs its centre of pressure from {u_lo:.3f} to {u_hi:.3f} m: behind the "
        f"heel early on, past the toe later. Executed, the robot {_fell(uni)}, "
        f"the foot tilted by {uni['foot_max_tilt_deg']:.1f} deg, the hand "
        f"{_mm(uni['hand_final_error_m'])} mm from the goal. The **adapted** plan "
        f"(Q_peak {uni['q_peak_nm']:.0f} -> {ada['q_peak_nm']:.0f} N m) keeps its CoP within "
        f"{a_lo:.3f} to {a_hi:.3f} m, inside the foot: the robot {_fell(ada)}, its foot slipping "
        f"{_mm(ada['foot_max_slip_m'])} mm and tilting {ada['foot_max_tilt_deg']:.2f} deg, the hand "
        f"{_mm(ada['hand_final_error_m'])} mm from the goal after the hold (tracking within "
        f"{_mm(ada['hand_max_tracking_error_m'])} mm of the plan)."
    )
    return ["## The paper's Fig. 3 with a free foot", "", text, ""]


HUMANOIDS = tuple(name for name in CONFIGS if name != "fig3")
"""The humanoid configs the page sums up."""
ROLL_MM = 1.0
"""[mm] a foot's planned CoP further than this outside its sole makes the foot roll."""


def _label(row) -> str:
    """A plan's name in the page's sentences: its variant, or its compliance for a single task."""
    if row["run"] == row["config"]:
        return row["plan"]
    return row["run"] if row["plan"] == "plan" else f"{row['run']} ({row['plan']})"


def _humanoid_text(by_config: dict) -> list[str]:
    """What happened to each humanoid config's plans, and what the plans asked of the feet."""
    lines = ["## Humanoids", ""]
    for config in HUMANOIDS:
        if config not in by_config:
            continue
        items = [row for _, row in by_config[config]]
        worst = max(items, key=lambda r: r["hand_max_tracking_error_m"])
        if len(items) == 1 and _label(items[0]) == "plan":  # a single task
            r = items[0]
            parts = [
                f"**{config}**: the plan is "
                + (
                    "dynamically feasible"
                    if r["dynamically_feasible"]
                    else "**not** dynamically feasible"
                )
                + "; executed, it "
                + (f"falls at {r['fell_at_s']:.2f} s." if r["fell"] else "stays up."),
                f"The hand strays at most {_mm(r['hand_max_tracking_error_m'])} mm from the "
                f"plan, a foot tilts at most {r['foot_max_tilt_deg']:.2f} deg.",
            ]
        else:
            fell = [f"{_label(r)} (at {r['fell_at_s']:.2f} s)" for r in items if r["fell"]]
            up = [_label(r) for r in items if not r["fell"]]
            feasible = [_label(r) for r in items if r.get("dynamically_feasible")]
            parts = [
                f"**{config}**: dynamically feasible plans: {', '.join(feasible) or 'none'}; "
                f"executed, it stays up in {', '.join(up) or 'no plan'}"
                + (f" and falls in {', '.join(fell)}." if fell else " and falls in none."),
                f"The hand strays at most {_mm(worst['hand_max_tracking_error_m'])} mm from the "
                f"plan ({_label(worst)}), a foot tilts at most "
                f"{max(r['foot_max_tilt_deg'] for r in items):.2f} deg.",
            ]
        if config in NOTES:
            parts.insert(1, NOTES[config])
        rolls = [
            f"{_label(r)} {_mm(r['foot_cop_outside_m'])} mm"
            for r in items
            if r.get("foot_cop_outside_m", 0.0) > ROLL_MM / 1000
        ]
        if rolls:
            parts.append(
                "The plan's contact split gives a foot a wrench whose centre of pressure lies "
                f"outside that foot's sole by up to: {', '.join(rolls)}: such a foot must roll, "
                "whatever the total ZMP does."
            )
        over = [
            f"{_label(r)} {r['effort_max_ratio']:.2f}" for r in items if r["effort_max_ratio"] > 1
        ]
        if over:
            parts.append(
                "Some plans need more torque than the URDF effort limits (max effort ratio: "
                f"{', '.join(over)}), which MuJoCo clamps."
            )
        lines += [" ".join(parts), ""]
    return lines


def environment() -> str:
    import platform

    import mujoco

    return (
        f"Run with MuJoCo {mujoco.__version__}, Pinocchio {pin.__version__}, numpy "
        f"{np.__version__}, Python {platform.python_version()}."
    )


# ---------------------------------------------------------------------- check
def _close(a, b, key: str) -> bool:
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str | type(None) | list):
        return a == b
    if key == "fell_at_s":
        return abs(a - b) <= 0.02
    scale = {"foot_max_tilt_deg": 0.05, "torque_saturated_s": 0.005, "min_normal_force_n": 5.0}
    return abs(a - b) <= max(scale.get(key, 2e-4), 0.05 * abs(b))


def check(fresh: dict[str, dict], stored: dict[str, dict]) -> list[str]:
    """Differences between fresh rows and the stored ones (empty when the page is current)."""
    problems = []
    for key, row in fresh.items():
        old = stored.get(key)
        if old is None:
            problems.append(f"{key}: not on the page")
            continue
        for k in (*KEYS, "q_peak_nm", "foot_cop_outside_m", "dynamically_feasible"):
            if k not in row and k not in old:
                continue
            if not _close(row.get(k), old.get(k), k):
                problems.append(f"{key}: {k} is {row[k]!r}, the page has {old[k]!r}")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=sorted(CONFIGS), help="configs to run")
    parser.add_argument("--check", action="store_true", help="compare with docs/execution.json")
    args = parser.parse_args(argv)
    names = args.only or list(CONFIGS)
    stored = json.loads(DATA.read_text()) if DATA.exists() else {}
    fresh: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            rows = run_config(name, Path(tmp), figures=not args.check)
            fresh.update({f"{name} {k}": v for k, v in rows.items()})
        if args.check:
            problems = check(fresh, stored)
            for p in problems:
                print(f"make_execution: stale: {p}", file=sys.stderr)
            return 1 if problems else 0
        rows = {k: v for k, v in stored.items() if v["config"] not in names}
        rows.update(fresh)
        rows = dict(sorted(rows.items(), key=lambda kv: list(CONFIGS).index(kv[1]["config"])))
        FIGURE_DIR.mkdir(parents=True, exist_ok=True)
        for row in fresh.values():
            figure = Path(row.pop("_figure"))
            if row["config"] in FIGURES and figure.exists() and row["plan"] != "uniform Cvec":
                shutil.copyfile(figure, FIGURE_DIR / _figure_name(row))
        for row in rows.values():
            row.pop("_figure", None)
        clean = json.loads(json.dumps(rows, default=float))
        assert all(_finite(v) for v in clean.values())
        DATA.write_text(json.dumps(clean, indent=1) + "\n")
        PAGE.write_text(render(clean, environment()))
    print(f"make_execution: wrote {PAGE}", file=sys.stderr)
    return 0


def _finite(row: dict) -> bool:
    return all(not isinstance(v, float) or math.isfinite(v) for v in row.values())


if __name__ == "__main__":
    sys.exit(main())
