"""Run the paper's figures (Morasso 2025, Figs. 3-6) fresh and write ``docs/results.md``.

Usage::

    python tools/make_results.py                    # all four: runs/paper/, docs/results.md
    python tools/make_results.py --only fig3        # quick: runs/paper/results.md (docs untouched)
    python tools/make_results.py --only fig3 --set adaptation.steps=3

Each config ``configs/paper/figN.yaml`` is loaded with :func:`pmp_pin.config.load_config`, run with
:func:`pmp_pin.runner.run` and written with :func:`pmp_pin.output.write_run` into
``runs/paper/figN/`` (suites also get their comparison figures in ``runs/paper/figN/figures/``).
The figures the page embeds are copied into ``docs/figures/figN/``, and ``docs/results.md`` sets the
paper's claims beside our numbers. Every number and verdict on that page comes from this script:
never edit the page by hand, run the script again.

Without ``--only`` (and without ``--allow-missing``) the script refuses to write the page when one of
the four configs is missing. With ``--only`` or ``--set`` the page goes to ``<runs>/results.md`` and
its figures to ``<runs>/figures/`` unless ``--docs`` is given (and has no sweep sections).

The sensitivity study and the closest-to-paper scenario (``tools/results_sweeps.py``) read the
sweep tables committed in ``docs/data/``; ``--sweeps`` runs those sweeps again first (a few
minutes). ``--check`` recomputes the page without writing anything (no figures, the tables read,
~10 s) and exits 1 when ``docs/results.md`` differs from it: a number beyond its last digit's
rounding, a verdict, a line. The digest of ``DIGEST_FILES`` on the page says which sources made it
(provenance, not compared: a change of code that moves no number leaves the page current). The test
suite runs the check, so a stale page fails CI. The page's headline numbers also go to
``docs/results.json`` (``tools/make_readme.py`` fills the README from them; ``--check`` compares
them too). What each run measured and every verdict on the paper's claims are
``tools/results_facts.py``'s; this script runs the configs and renders the page.

    python tools/make_results.py --sweeps           # everything, the sweeps included
    python tools/make_results.py --check            # is docs/results.md up to date?
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

import results_sweeps as rsw  # noqa: E402  (tools/results_sweeps.py)
from results_facts import (  # noqa: E402  (tools/results_facts.py: the facts and verdicts)
    BODY_PART,
    FACTS,
    FIGURES,
    PAPER,
    PAPER_FIG3,
    PAPER_RANGE_NM,
    SIGNIFICANT,
    SIMILAR_DECADES,
    SIMILAR_TORQUE,
    SMALL_CHANGE_DEG,
    WALL_SHARE,
    FigureRun,
    PlanFacts,
    RunFacts,
    _num,
    at_static_floor,
    direction_contrast,
    direction_deg,
    facts_json,
    halves_q_peak,
    kinetic_dominates,
    largest_change,
    order_verdict,
    regime,
    run_facts,
    same_path_and_speed,
    same_start,
    shifts_down,
    shoulder_prominent,
    significant_reductions,
    similar_adaptations,
    small_kinematic_change,
    upper_above_lower,
)


# ---------------------------------------------------------------------------------- formatting
def _pct(value) -> str:
    return "-" if value is None else f"{100 * value:.0f} %"


def _yes(flag: bool | None) -> str:
    return {True: "reproduced", False: "**NOT reproduced**", None: "not applicable"}[flag]


def scenario_line(spec) -> str:
    """Direction, distance, duration and load of a config."""
    task = spec.task
    axes = "".join(spec.robot.task_axes)
    if task.offset is not None and len(task.offset) == 2:
        dy, dz = task.offset
        angle = math.degrees(math.atan2(dz, dy))
        where = (
            f"offset ({dy:+.3f}, {dz:+.3f}) m along {axes}: {math.hypot(dy, dz):.3f} m "
            f"at {angle:+.0f} deg from the forward axis"
        )
    elif task.offset is not None:
        where = f"offset {list(task.offset)} m along {axes}"
    else:
        where = f"target {list(task.target)} m along {axes}"
    return f"{where}; T = {task.duration:g} s; load {task.load:g} kg"


def posture_line(spec) -> str:
    """The start posture of a config [deg]."""
    posture = spec.robot.posture
    if not posture:
        return "the model's reference posture"
    return ", ".join(f"{k} {v:g}" for k, v in posture.items()) + " [deg]"


def cvec_cells(f: RunFacts) -> str:
    """Adapted Cvec as ``name value`` pairs."""
    return ", ".join(f"{g} {c:.2g}" for g, c in zip(f.groups, f.cvec, strict=True))


# ---------------------------------------------------------------------------------- page
def result_table(fr: FigureRun) -> list[str]:
    """The numbers of each run of a figure."""
    lines = [
        "| run | regime (uniform Cvec) | Q_peak uniform -> adapted [N m] | reduction | "
        "peak joint (uniform / adapted) | static / dynamic part of the peak, uniform -> adapted "
        "[N m] | CoM range [mm] (uniform / adapted) | CoM margin [mm] | ZMP margin [mm] | "
        "joint-range margin [deg] | final error [mm] | path deviation [mm] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, f in fr.runs.items():
        d, a = f.default, f.adapted
        reg, evidence = regime(f)

        def both(fn, digits=1, d=d, a=a):
            x = fn(d)
            y = None if a is None else fn(a)
            return _num(x, digits) if y is None else f"{_num(x, digits)} / {_num(y, digits)}"

        def rom(p):
            if p.rom_margin_deg is None:
                return "-"
            return f"{p.rom_margin_deg:.0f} ({p.rom_joint})"

        def com(p):
            return (
                "-"
                if p.com_range_mm is None
                else f"{p.com_range_mm[0]:.0f}..{p.com_range_mm[1]:.0f}"
            )

        lines.append(
            "| "
            + " | ".join(
                [
                    name,
                    f"{reg} ({evidence})",
                    f"{d.q_peak:.1f}" + ("" if a is None else f" -> {a.q_peak:.1f}"),
                    _pct(f.reduction),
                    d.peak_joint + ("" if a is None else f" / {a.peak_joint}"),
                    f"{d.static_peak:.0f} / {d.dynamic_peak:.0f}"
                    + ("" if a is None else f" -> {a.static_peak:.0f} / {a.dynamic_peak:.0f}"),
                    com(d) + ("" if a is None else f" / {com(a)}"),
                    both(lambda p: p.com_margin_mm),
                    both(lambda p: p.zmp_margin_mm),
                    rom(d) + ("" if a is None else f" / {rom(a)}"),
                    both(lambda p: p.final_error_mm, 3),
                    both(lambda p: p.path_dev_mm, 2),
                ]
            )
            + " |"
        )
    return lines


def cvec_table(fr: FigureRun) -> list[str]:
    """Adapted Cvec per run, with the prominent DoF and the upper/lower order."""
    first = next(iter(fr.runs.values()))
    if not first.groups:
        return []
    lines = [
        "| run | " + " | ".join(first.groups) + " | prominent | upper-limb DoFs above lower-limb |",
        "|---|" + "---|" * (len(first.groups) + 2),
    ]
    for name, f in fr.runs.items():
        ok, why = order_verdict(f)
        cells = [f"{c:.2g}" for c in f.cvec]
        part = BODY_PART.get(f.prominent or "", "-")
        lines.append(
            f"| {name} | "
            + " | ".join(cells)
            + f" | {f.prominent or 'none'} ({part}) | {'yes' if ok else 'no' if ok is False else '-'} ({why}) |"
        )
    return lines


def _cause(spec) -> str:
    """What raises Q_peak above the paper's range in a run whose CoM stays inside."""
    if spec.task.load > 0:
        return f"the {spec.task.load:g} kg load"
    if spec.task.duration < 1.0:
        return f"the short duration ({spec.task.duration:g} s)"
    return "the whole-body motion this direction takes with the uniform Cvec"


def why_limited(f: RunFacts, tolerance_mm: float = 1.0) -> str:
    """Why the adaptation of a run lowered Q_peak only a little (from its own numbers)."""
    a, d = f.adapted, f.default
    if a is None:
        return "no adaptation"
    if f.best_step == 0:
        text = f"the adaptation kept the uniform Cvec (no accepted step beat it; stop: {f.stop})"
        if not d.reached:
            text += (
                f"; the uniform plan already ends {d.final_error_mm:.2f} mm from the target, "
                f"beyond the {tolerance_mm:g} mm reach tolerance, so the descent starts from an "
                "infeasible point"
            )
        return text
    if a.q_peak <= 1.3 * a.static_peak:
        return (
            f"the adapted Q_peak {a.q_peak:.0f} N m is only {100 * (a.q_peak / a.static_peak - 1):.0f} "
            f"% above its own static part ({a.static_peak:.0f} N m): a peak set by holding the body "
            "up cannot be lowered by changing how it moves"
        )
    return (
        f"the descent stopped after {f.steps} steps (stop: {f.stop}) with the peak at the "
        f"{a.peak_joint} still mostly dynamic ({a.dynamic_peak:.0f} of {a.q_peak:.0f} N m, static "
        f"part {a.static_peak:.0f} N m): a local minimum of the surrogate, not the static floor"
    )


def _excursions(p: PlanFacts, top: int = 3) -> str:
    """The joints that move most in a plan, with their excursions [deg]."""
    items = sorted(p.excursion_deg.items(), key=lambda kv: -kv[1])[:top]
    return ", ".join(f"{k} {v:.0f}" for k, v in items)


def gradient_reason(name: str, f: RunFacts) -> str:
    """Why a DoF other than the shoulder ends prominent, from the first gradient of the descent.

    The descent steps along ``-g / |g|_inf`` in log Cvec: a negative component makes that group
    more compliant, a positive one stiffer. The text gives the shoulder's component and the
    steepest ones, as measured, instead of a general rule.
    """
    g = f.gradient0
    if not g:
        return f"{name}: no gradient recorded"
    down = sorted((k for k in g if g[k] < 0), key=g.get)
    up = sorted((k for k in g if g[k] > 0), key=lambda k: -g[k])
    shoulder = g.get("shoulder")
    text = (
        f"{name}: at Cvec = 1 the gradient of the objective is "
        + ", ".join(f"{k} {g[k]:+.1f}" for k in f.groups)
        + " N m per unit log C"
    )
    if shoulder is not None and shoulder > 0:
        text += (
            f"; the shoulder's is positive ({shoulder:+.1f} N m): more shoulder compliance raises "
            "the peak, so the first step stiffens the shoulder"
        )
    elif shoulder is not None and f.prominent:
        cv = dict(zip(f.groups, f.cvec, strict=True))
        text += (
            f"; the shoulder's is negative ({shoulder:+.1f} N m): the first step makes the "
            f"shoulder more compliant, yet the descent ends with the {f.prominent} more compliant "
            f"still (shoulder {cv.get('shoulder', float('nan')):.2g} of the {f.prominent}'s 1)"
        )
    if down:
        text += f", while the steepest descent is along {', '.join(down[:2])}"
    if up and up[0] != "shoulder":
        text += f" (the largest positive: {up[0]} {g[up[0]]:+.1f})"
    return text


def trends(fr: FigureRun) -> list[str]:
    """The paper's trends for this figure: reproduced or not, and why."""
    runs = fr.runs
    out = _reduction_trends(runs) + _invariance_trends(runs)
    if fr.key == "fig3":
        out += _fig3_trends(runs)
    if fr.key in ("fig3", "fig4"):
        out += _shoulder_trends(runs, fr.key)
    if fr.key == "fig4":
        out += _fig4_trends(runs)
    if fr.key == "fig5":
        out += _fig5_trends(runs)
    if fr.key == "fig6":
        out += _fig6_trends(runs)
    return out + _start_trends(runs) + _regime_trends(runs)


def _reduction_trends(runs: dict[str, RunFacts]) -> list[str]:
    """A significant Q_peak reduction in every case, and the adapted plans still reach."""
    out: list[str] = []
    all_runs = list(runs.values())
    # --- significant reduction, reach kept
    ok, reductions, small = significant_reductions(runs)
    if reductions:
        text = ", ".join(f"{n} {_pct(r)}" for n, r in reductions.items())
        why = ""
        if small:
            tol = 1000 * all_runs[0].spec.task.tolerance
            why = " Why: " + "; ".join(f"{n}: {why_limited(runs[n], tol)}" for n in small) + "."
        out.append(
            f"- *Significant Q_peak reduction (at least {_pct(SIGNIFICANT)}) in every case*: "
            f"{text}: {_yes(ok)}.{why}"
        )
        lost = [n for n, f in runs.items() if f.adapted is not None and not f.adapted.reached]
        short = [n for n, f in runs.items() if not f.default.reached]
        text = "every adapted plan does" if not lost else f"**not**: {', '.join(lost)}"
        if short:
            text += "; with the uniform Cvec " + ", ".join(
                f"{n} ends {runs[n].default.final_error_mm:.2f} mm short" for n in short
            )
        out.append(
            f"- *The adapted plan still reaches* (final error within the tolerance): {text}."
        )
    return out


def _invariance_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Any Cvec gives the same hand path and bell-shaped speed (paper, section 2)."""
    out: list[str] = []
    # --- invariance of the hand path and speed (paper, section 2: same trajectory and speed)
    ok, worst_dev, worst_speed = same_path_and_speed(runs)
    out.append(
        "- *Any Cvec gives the same hand path and bell-shaped speed* (paper, section 2): the hand "
        f"stays within {worst_dev:.2f} mm of the straight path and its peak speed within "
        f"{100 * worst_speed:.1f} % of 1.875 d/T in every plan: {_yes(ok)}."
    )
    return out


def _fig3_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Fig. 3: Q_peak more than halved, by a rather small change of the kinematics."""
    out: list[str] = []
    all_runs = list(runs.values())
    f = all_runs[0]
    before, after, steps = PAPER_FIG3
    if f.adapted is not None:
        ok = halves_q_peak(f)
        text = (
            f"- *Q_peak {before:.0f} -> {after:.0f} N m (-{100 * (1 - after / before):.0f} %) "
            f"in {steps} steps*: ours {f.default.q_peak:.0f} -> {f.adapted.q_peak:.0f} N m "
            f"({_pct(-f.reduction)}) in {f.steps} steps (best at step {f.best_step}); the "
            f"relative reduction of more than 50 % is {_yes(ok)}. The absolute values differ: "
            "the start posture and the direction are ours (the paper gives neither). The "
            "static torque of the adapted final posture is "
            f"{f.adapted.static_final:.0f} N m (mostly the ankle's M g y_com), the floor of "
            "any Cvec that ends in that posture"
        )
        if at_static_floor(f.adapted) and f.default.com_range_mm and f.adapted.com_range_mm:
            text += (
                "; the adaptation gets close to it by keeping the CoM nearer the ankle (CoM "
                f"range {f.default.com_range_mm[0]:.0f}..{f.default.com_range_mm[1]:.0f} mm "
                f"-> {f.adapted.com_range_mm[0]:.0f}..{f.adapted.com_range_mm[1]:.0f} mm)"
            )
        if not ok:
            tol = 1000 * f.spec.task.tolerance
            text += f". Why not more: {why_limited(f, tol)}"
        out.append(text + ".")
        ok, change, joint = small_kinematic_change(f)
        why = ""
        if not ok:
            spread = math.log10(max(f.cvec) / min(f.cvec))
            why = (
                f" The adapted Cvec spans {spread:.1f} decades (the descent is free in log "
                f"Cvec); joint excursions with the uniform Cvec: {_excursions(f.default)}; "
                f"adapted: {_excursions(f.adapted)} [deg]. The paper's panel with its adapted "
                "Cvec is missing from the text, so its spread is unknown."
            )
        out.append(
            "- *A rather small modification of the kinematics*: the largest joint-angle "
            f"difference between the two plans is {change:.0f} deg ({joint}): {_yes(ok)} "
            f"(small = at most {SMALL_CHANGE_DEG:.0f} deg).{why}"
        )
    return out


def _shoulder_trends(runs: dict[str, RunFacts], key: str) -> list[str]:
    """Figs. 3-4: the shoulder prominent, the upper-limb DoFs above the lower-limb ones."""
    out: list[str] = []
    where = " (the paper states it for Fig. 4; checked here too)" if key == "fig3" else ""
    ok, prominent = shoulder_prominent(runs)
    if prominent:
        text = ", ".join(
            f"{n}: {p} (shoulder {dict(zip(runs[n].groups, runs[n].cvec, strict=True)).get('shoulder', float('nan')):.2g}; "
            f"moves most: {runs[n].final.moves_most})"
            for n, p in prominent.items()
        )
        why = ""
        if not ok:
            why = " Why, from the descent's own gradient: " + "; ".join(
                gradient_reason(n, runs[n]) for n, p in prominent.items() if p != "shoulder"
            )
            why += (
                ". What made the shoulder prominent in the paper (its start posture, its "
                "directions) is not in the text; the sensitivity study below counts how often "
                "it is prominent over other postures and directions."
            )
        out.append(f"- *The shoulder is the prominent DoF*{where}: {text}: {_yes(ok)}.{why}")
        ok_all, verdicts = upper_above_lower(runs)
        text = "; ".join(f"{n}: {v[1]}" for n, v in verdicts.items())
        why = ""
        failing = [n for n, v in verdicts.items() if v[0] is False]
        if failing:
            parts = []
            for n in failing:
                f = runs[n]
                cv = dict(zip(f.groups, f.cvec, strict=True))
                stiff = min((g for g in f.groups if BODY_PART.get(g) == "upper"), key=cv.get)
                a = f.adapted
                parts.append(
                    f"{n}: the {stiff} is made stiffer ({cv[stiff]:.2g}) than the legs; the "
                    f"adapted peak stays at the {a.peak_joint} and is mostly dynamic "
                    f"({a.dynamic_peak:.0f} of {a.q_peak:.0f} N m): the descent stopped in "
                    f"another basin ({_pct(f.reduction)} reduction)"
                )
            why = " Why: " + "; ".join(parts) + "."
        out.append(
            f"- *Upper-limb DoFs above lower-limb DoFs*{where} (shoulder, elbow, wrist vs "
            f"ankle, knee, hip): {text}: {_yes(ok_all)}.{why}"
        )
    return out


def _fig4_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Fig. 4: some direction deviates more from the straight path."""
    out: list[str] = []
    dev0 = {n: f.default.path_dev_mm for n, f in runs.items()}
    devs = {n: f.final.path_dev_mm for n, f in runs.items()}
    dirs = ", ".join(
        f"{n} ({_num(direction_deg(f.spec), 0)} deg): {dev0[n]:.2f} / {devs[n]:.2f} mm"
        for n, f in runs.items()
    )
    verdicts = []
    for label, dev in (("uniform", dev0), ("adapted", devs)):
        ok, worst, best, ratio = direction_contrast(dev)
        verdicts.append(
            f"with the {label} Cvec the worst ({worst}) deviates {ratio:.1f} times more than "
            f"the best ({best}): {_yes(ok)}"
        )
    out.append(
        "- *Some direction deviates more from the straight path* (uniform / adapted Cvec): "
        f"{dirs}; {'; '.join(verdicts)} (at least 2 times). Every deviation stays below "
        f"{max(max(devs.values()), max(dev0.values())):.1f} mm: the focal field keeps each "
        "direction close to straight."
    )
    return out


def _fig5_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Fig. 5: the prominent DoF moves from the upper to the lower body as the load grows."""
    out: list[str] = []
    all_runs = list(runs.values())
    loads = {n: f.spec.task.load for n, f in runs.items()}
    ordered = sorted(runs, key=loads.get)
    parts = {n: BODY_PART.get(runs[n].prominent or "", "?") for n in ordered}
    text = ", ".join(
        f"{loads[n]:g} kg: {runs[n].prominent} ({parts[n]})"
        if runs[n].prominent
        else f"{loads[n]:g} kg: none (Cvec not changed by the adaptation)"
        for n in ordered
        if runs[n].cvec
    )
    ordered_all = ordered
    ordered = [n for n in ordered if runs[n].prominent]
    ok = shifts_down([parts[n] for n in ordered])
    shares = []
    for n in ordered_all:
        f = runs[n]
        if f.cvec:
            lower = sum(f.part_cvec("lower")) + sum(f.part_cvec("trunk"))
            shares.append(f"{loads[n]:g} kg: {100 * lower / sum(f.cvec):.0f} %")
    why = ""
    loaded = [n for n in ordered if loads[n] > 0 and runs[n].adapted is not None]
    unchanged = [n for n in ordered_all if runs[n].cvec and not runs[n].prominent]
    if ok is False and loaded:
        why = (
            " Likely why: with a load the peak stays at the "
            + "/".join(sorted({runs[n].adapted.peak_joint for n in loaded}))
            + " and the adapted plans keep a large static part (the load held in front: "
            + ", ".join(
                f"{loads[n]:g} kg: {runs[n].adapted.static_peak:.0f} of "
                f"{runs[n].adapted.q_peak:.0f} N m"
                for n in loaded
            )
            + "). Lowering it further needs the legs and trunk to shift the body backwards "
            "to counterbalance the load, i.e. compliance in the lower body; but with the "
            "uniform Cvec most of the peak is dynamic ("
            + ", ".join(
                f"{loads[n]:g} kg: {runs[n].default.dynamic_peak:.0f} of "
                f"{runs[n].default.q_peak:.0f} N m"
                for n in loaded
            )
            + ", the whole body sways), so the steepest way down is to stiffen the legs, and "
            "the descent stays in that basin."
        )
    if unchanged:
        tol = 1000 * all_runs[0].spec.task.tolerance
        why += (
            " "
            + "; ".join(
                f"{loads[n]:g} kg cannot be judged: {why_limited(runs[n], tol)}" for n in unchanged
            )
            + "."
        )
    out.append(
        "- *The prominent DoF moves from the upper to the lower body as the load grows*: "
        f"{text} (share of the lower body and trunk in the adapted Cvec: "
        f"{', '.join(shares)}): {_yes(ok)}.{why}"
    )
    return out


def _fig6_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Fig. 6: the kinetic part dominates when fast; 1.4 s and 1 s alike."""
    out: list[str] = []
    durations = {n: f.spec.task.duration for n, f in runs.items()}
    ordered = sorted(runs, key=durations.get)
    fast = ordered[0]
    f = runs[fast]

    def parts(p):
        return f"{p.dynamic_peak:.0f} / {p.static_peak:.0f}"

    rows = ", ".join(
        f"{durations[n]:g} s: {parts(runs[n].default)}"
        + ("" if runs[n].adapted is None else f" (adapted {parts(runs[n].adapted)})")
        for n in ordered
    )
    ok = kinetic_dominates(f.default)
    out.append(
        "- *At the shortest duration the kinetic part dominates*: peak |Q - g(q)| / peak "
        f"|g(q)| [N m], uniform Cvec: {rows}: {_yes(ok)}."
    )
    slow = [n for n in ordered if durations[n] >= 1.0 - 1e-9]
    if len(slow) >= 2 and all(runs[n].cvec for n in slow):
        a, b = runs[slow[-1]], runs[slow[-2]]
        ok, decades, torque = similar_adaptations(a, b)
        why = ""
        if not ok:
            why = (
                f" Why: the two descents ended differently ({durations[slow[-1]]:g} s: "
                f"{a.steps} steps, {a.stop}; {durations[slow[-2]]:g} s: {b.steps} steps, "
                f"{b.stop}); the dynamic part of the peak with the uniform Cvec is "
                f"{a.default.dynamic_peak:.0f} vs {b.default.dynamic_peak:.0f} N m, so the "
                "two objectives are not alike either."
            )
        out.append(
            f"- *Cvec and torques very similar for {durations[slow[-1]]:g} s and "
            f"{durations[slow[-2]]:g} s*: the adapted Cvec differ by at most {decades:.2f} "
            f"decades, the adapted Q_peak by {100 * torque:.0f} % ({a.final.q_peak:.0f} vs "
            f"{b.final.q_peak:.0f} N m): {_yes(ok)} (similar = at most {SIMILAR_DECADES} "
            f"decade and {100 * SIMILAR_TORQUE:.0f} %).{why}"
        )
    return out


def _start_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Both plans start from the same posture (paper: "the same initial posture")."""
    out: list[str] = []
    # --- same start posture for both plans (paper: "the same initial posture")
    ok, worst, moved = same_start(runs)
    if moved:
        why = ""
        if not ok:
            why = (
                " Why: before the Go signal each plan relaxes its start posture to the fields' "
                "equilibrium (see docs/method.md), and that relaxation runs with the plan's own "
                "Cvec: joints made compliant by the adaptation drift further. The hand starts at "
                "the same point in both plans."
            )
        out.append(
            '- *Both plans start from the same posture* (paper: "the same initial posture"): '
            f"the adapted plan starts up to {moved[worst]:.1f} deg away from the uniform one "
            f"({worst}): {_yes(ok)} (same = within 1 deg).{why}"
        )
    return out


def _regime_trends(runs: dict[str, RunFacts]) -> list[str]:
    """Which runs are in the wall regime, or above the paper's torque range, and why."""
    out: list[str] = []
    # --- regimes
    regimes = {n: regime(f)[0] for n, f in runs.items()}
    walls = [n for n, r in regimes.items() if r == "wall"]
    if walls:
        out.append(
            f"- *Regime*: {', '.join(walls)} {'is' if len(walls) == 1 else 'are'} in the wall "
            "regime: at the instant and joint of Q_peak the CoM field's torque cancels the focal "
            "field's pull ("
            + ", ".join(
                f"{n}: {runs[n].peak_fields['com']:+.2f} vs {runs[n].peak_fields['focal']:+.2f} "
                f"N m at the {runs[n].peak_fields['joint']}"
                for n in walls
            )
            + "), although the CoM stays "
            + ", ".join(f"{runs[n].default.com_margin_mm:.0f}" for n in walls)
            + " mm inside the foot: the balance wall brakes the whole body and sets Q_peak."
        )
    above = [n for n, r in regimes.items() if r.startswith("CoM field idle, Q_peak above")]
    if above:
        out.append(
            f"- *Regime*: {', '.join(above)}: the CoM field stays idle (no wall), but "
            f"Q_peak with the uniform Cvec is above the paper's {PAPER_RANGE_NM[1]:.0f} N m "
            "because of: "
            + ", ".join(
                f"{n}: {_cause(runs[n].spec)} (dynamic part "
                f"{runs[n].default.dynamic_peak:.0f}, static {runs[n].default.static_peak:.0f} N m)"
                for n in above
            )
            + "."
        )
    return out


def figure_section(fr: FigureRun, docs: Path) -> list[str]:
    """The section of one figure."""
    info = PAPER[fr.key]
    lines = [f"## {info['title']}", ""]
    rel = (
        fr.config_path.relative_to(ROOT) if fr.config_path.is_relative_to(ROOT) else fr.config_path
    )
    if fr.missing:
        return [*lines, f"Not run: `{rel}` does not exist yet.", ""]
    lines += [
        f"**Paper** ({info['setting']}): {info['claim']}",
        "",
        f"**Ours** (`{rel}`):",
        "",
    ]
    spec = fr.result.config.spec
    lines.append(f"- start posture of the config: {posture_line(spec)};")
    first = next(iter(fr.runs.values()))
    if first.default.start_deg:
        relaxed = ", ".join(f"{k} {v:.1f}" for k, v in first.default.start_deg.items())
        lines.append(
            "- start posture after the relaxation (uniform Cvec"
            + ("" if len(fr.runs) == 1 else f", {next(iter(fr.runs))}")
            + f"): {relaxed} [deg];"
        )
    for name, f in fr.runs.items():
        prefix = "" if name == fr.key else f"{name}: "
        adapt = (
            f"{f.steps} adaptation steps (best at {f.best_step}, stop: {f.stop})"
            if f.adapted is not None
            else "no adaptation"
        )
        lines.append(
            f"- {prefix}{scenario_line(f.spec)}; {adapt}; the relaxation before the Go signal "
            f"moved a joint by up to {f.relax_change_deg:.1f} deg" + ";"
        )
    lines += ["", *result_table(fr), ""]
    table = cvec_table(fr)
    if table:
        lines += ["Adapted Cvec (largest = 1):", "", *table, ""]
    lines += ["**Paper's trends against ours**", "", *trends(fr), ""]
    if fr.key == "fig3":
        lines += free_foot_section(fr, load_execution())
    for path in fr.figures:
        caption = FIGURE_CAPTIONS.get(path.stem, path.stem)
        lines += [
            f"![{fr.key} {path.stem}]({path.relative_to(docs).as_posix()})",
            "",
            f"*{caption}*",
            "",
        ]
    return lines


EXECUTION = ROOT / "docs" / "execution.json"
"""The executions of ``tools/make_execution.py`` (MuJoCo), which this page reads, never re-runs."""


def load_execution() -> dict | None:
    """The stored executions (``docs/execution.json``), or None when there are none."""
    import json

    return json.loads(EXECUTION.read_text()) if EXECUTION.is_file() else None


def free_foot_execution(rows: dict | None) -> str | None:
    """What MuJoCo did with Fig. 3's two plans on a free foot, from ``docs/execution.json``."""
    if rows is None:
        return None
    uni, ada = rows.get("fig3 fig3: uniform Cvec"), rows.get("fig3 fig3: adapted Cvec")
    if uni is None or ada is None:
        return None

    def outcome(r):
        if r["fell"]:
            return f"**tips over** at {r['fell_at_s']:.2f} s ({r['fell_because']})"
        return (
            f"stays up (the foot slips {1000 * r['foot_max_slip_m']:.2f} mm and tilts "
            f"{r['foot_max_tilt_deg']:.2f} deg; the hand ends {1000 * r['hand_final_error_m']:.1f} "
            "mm from the goal)"
        )

    lo, hi = uni["foot_m"]
    return (
        f"Executed in MuJoCo with the foot resting free on the ground (y = {lo:.2f} to {hi:.2f} m, "
        f"`docs/execution.md`): the uniform plan, whose centre of pressure must reach "
        f"{uni['planned_cop_m'][1]:.3f} m, {outcome(uni)}; the adapted plan (CoP within "
        f"{ada['planned_cop_m'][0]:.3f} to {ada['planned_cop_m'][1]:.3f} m) {outcome(ada)}."
    )


def free_foot_section(fr: FigureRun, execution: dict | None) -> list[str]:
    """Fig. 3's plans on a foot that rests on the ground: dynamic feasibility and execution."""
    f = next(iter(fr.runs.values()))
    d, a = f.default, f.adapted
    if a is None or d.zmp_margin_mm is None:
        return []

    def where(p):
        side = "inside" if p.zmp_margin_mm >= 0 else "outside"
        verdict = (
            "dynamically feasible" if p.dynamically_feasible else "**not** dynamically feasible"
        )
        return f"{p.zmp_margin_mm:+.1f} mm, {side} the foot: {verdict}"

    lines = [
        "**The foot resting on the ground** (the paper's body is fixed at the ankle): the ZMP "
        "margin, the smallest signed distance of the centre of pressure to the foot's ends "
        f"(`docs/method.md`, *Dynamic feasibility*), is {where(d)} with the uniform Cvec, and "
        f"{where(a)} with the adapted one.",
    ]
    sentence = free_foot_execution(execution)
    lines.append(
        sentence
        if sentence is not None
        else "Not executed: `docs/execution.json` has no Fig. 3 rows (run "
        "`tools/make_execution.py`)."
    )
    return [" ".join(lines), ""]


FIGURE_CAPTIONS = {
    "posture": (
        "Initial (grey) and final (black) postures, hand path (blue), moving target (dashed), CoM "
        "and its ground projection (green) over the foot (grey): uniform Cvec left, adapted right."
    ),
    "postures": "Postures of each run: uniform Cvec left, adapted right.",
    "torques": (
        "Joint torques Q_i(t) by inverse dynamics with Q_peak (star); for a single run the lower "
        "row is the dynamic part Q - g(q)."
    ),
    "joints": "Joint angles, uniform (blue) and adapted (red) Cvec.",
    "cvec": "Cvec before (blue) and after (red) adaptation, log scale, largest = 1.",
    "qpeak": (
        "Q_peak per accepted adaptation step and the final error against the reach tolerance; for "
        "a suite, Q_peak before/after and the static and dynamic parts of each plan's peak."
    ),
    "speed": (
        "Hand speed against the minimum-jerk bell (1.875 d/T at T/2) and the distance from the "
        "straight path."
    ),
}
SINGLE_FIGURES = ("posture", "torques", "joints", "cvec", "qpeak", "speed")
SUITE_FIGURES = ("postures", "torques", "cvec", "qpeak", "speed")


def _trend_cells(f: RunFacts) -> tuple[str, str, str]:
    """Prominent DoF, upper-above-lower and the largest joint change of one run, as table cells."""
    ok, _ = order_verdict(f)
    change, joint = largest_change(f)
    order = "yes" if ok else ("no" if ok is False else "-")
    return f.prominent or "none", order, f"{change:.0f} deg ({joint})"


def closest_section(
    closest: FigureRun, fig3: FigureRun | None, data: rsw.SweepData, docs: Path, fragility
) -> list[str]:
    """The scenario of the sensitivity sweep closest to the paper, beside ours, and its fragility."""
    lines = ["## The scenario closest to the paper's Fig. 3", ""]
    if data.sensitivity is None or closest.result is None:
        return [*lines, "Not available: " + "; ".join(data.problems or ["no sweep table"]), ""]
    t = data.sensitivity
    index = rsw.closest_index(t)
    row = t[t["task"] == index].iloc[0]
    f = closest.runs["closest"]
    b, a, _ = PAPER_FIG3
    lines += [
        "The row of the sensitivity table where the most of the three trends hold and Q_peak "
        f"before / after adaptation is nearest the paper's {b:.0f} -> {a:.0f} N m (smallest "
        f"|ln(Q_uniform / {b:.0f})| + |ln(Q_adapted / {a:.0f})|): task {index}, start shoulder "
        f"{row['robot.posture.shoulder']:g} deg and elbow {row['robot.posture.elbow']:g} deg, "
        f"target 0.43 m at {row['direction_deg']:+.0f} deg, step size "
        f"{row['adaptation.step_size']:g}. `configs/sweeps/closest.yaml` holds it (written by "
        "`make_results.py --sweeps`); it is run fresh here, beside our Fig. 3 config:",
        "",
        "| | paper, Fig. 3 | closest scenario (`configs/sweeps/closest.yaml`) | ours (`configs/paper/fig3.yaml`) |",
        "|---|---|---|---|",
    ]
    ours = fig3.runs.get("fig3") if fig3 is not None and not fig3.missing else None
    cols = [f] + ([ours] if ours is not None else [])

    def cells(fn) -> str:
        return " | ".join(fn(x) for x in cols) + ("" if ours is not None else " | -")

    def posture(x: RunFacts) -> str:
        pose = x.spec.robot.posture
        return f"shoulder {pose.get('shoulder', 0):g}, elbow {pose.get('elbow', 0):g} deg"

    lines += [
        "| start posture | not given | " + cells(posture) + " |",
        "| target direction | not given | "
        + cells(lambda x: f"{_num(direction_deg(x.spec), 0)} deg")
        + " |",
        "| regime (uniform Cvec) | not given | "
        + cells(lambda x: f"{regime(x)[0]} ({regime(x)[1]})")
        + " |",
        f"| Q_peak uniform -> adapted [N m] | {b:.0f} -> {a:.0f} | "
        + cells(lambda x: f"{x.default.q_peak:.0f} -> {x.final.q_peak:.0f}")
        + " |",
        f"| reduction | {100 * (1 - a / b):.0f} % | " + cells(lambda x: _pct(x.reduction)) + " |",
        "| prominent DoF | shoulder | " + cells(lambda x: _trend_cells(x)[0]) + " |",
        "| upper-limb DoFs above lower-limb | yes | " + cells(lambda x: _trend_cells(x)[1]) + " |",
        '| largest joint change between the plans | "rather small" | '
        + cells(lambda x: _trend_cells(x)[2])
        + " |",
        "| adaptation steps | 15 | "
        + cells(lambda x: f"{x.steps} (best at {x.best_step}; {x.stop})")
        + " |",
        "| final error, adapted [mm] | - | "
        + cells(lambda x: f"{x.final.final_error_mm:.3f}")
        + " |",
        "",
        "Adapted Cvec (largest = 1): closest "
        + cvec_cells(f)
        + ("" if ours is None else f"; ours {cvec_cells(ours)}")
        + ".",
        "",
    ]
    names = [n for n in ("posture", "torques", "cvec") if any(p.stem == n for p in closest.figures)]
    if names:
        lines += ["| closest scenario | ours (Fig. 3 config) |", "|---|---|"]
        for n in names:
            mine = next(p for p in closest.figures if p.stem == n)
            other = next((p for p in (fig3.figures if fig3 else []) if p.stem == n), None)
            right = "" if other is None else f"![fig3 {n}]({other.relative_to(docs).as_posix()})"
            lines.append(f"| ![closest {n}]({mine.relative_to(docs).as_posix()}) | {right} |")
        lines += [
            "",
            "*" + " ".join(f"{n}: {FIGURE_CAPTIONS[n]}" for n in names) + "*",
            "",
        ]
    lines += fragility_lines(data, docs, fragility)
    return lines


def fragility_lines(data: rsw.SweepData, docs: Path, figure: Path | None) -> list[str]:
    """How fragile the closest scenario is, from the sweep of its neighbourhood."""
    c = data.closest
    if c is None:
        return []
    centre = c[rsw._centre(c)].iloc[0]
    keys = {
        "direction_deg": "direction",
        "robot.posture.shoulder": "start shoulder",
        "robot.posture.elbow": "start elbow",
    }
    lines = [
        "**How fragile it is.** `configs/sweeps/closest.yaml` also sweeps the neighbourhood: the "
        "start shoulder, the start elbow and the direction each "
        f"{rsw.NEIGHBOURHOOD_DEG[0]:+g} ... {rsw.NEIGHBOURHOOD_DEG[-1]:+g} deg around it "
        f"({len(c)} adapted reaches, `docs/data/closest.parquet`). One key changed at a time:",
        "",
        "| changed | by [deg] | Q_peak uniform -> adapted [N m] | reduction | largest joint change "
        "[deg] | prominent DoF | trends holding (shoulder / order / reduction) |",
        "|---|---|---|---|---|---|---|",
    ]
    single = []
    for key, label in keys.items():
        others = [k for k in keys if k != key]
        line = c[np.all([np.isclose(c[k], centre[k]) for k in others], axis=0)]
        for _, r in line.sort_values(key).iterrows():
            delta = float(r[key] - centre[key])
            if abs(delta) < 1e-6 and key != "direction_deg":
                continue  # the centre is listed once, with the direction
            if abs(delta) > 1e-6:
                single.append((abs(delta), bool(r["all"])))
            marks = " / ".join("yes" if r[k] else "no" for k in ("shoulder", "order", "reduction"))
            q = (
                f"{r['q_peak_initial_nm']:.0f} -> {r['q_peak_adapted_nm']:.0f}"
                if r["status"] == "ok"
                else r["status"][:60]
            )
            lines.append(
                f"| {label if abs(delta) > 1e-6 else 'none (the scenario)'} | {delta:+.0f} | {q} | "
                f"{_pct(r['q_peak_reduction'])} | {r['max_joint_change_deg']:.0f} | "
                f"{r['prominent_dof'] if isinstance(r['prominent_dof'], str) else 'none'} | {marks} |"
            )
    near = [held for d, held in single if d <= 5.0 + 1e-9]
    within = c[
        np.all(
            [np.abs(c[k] - centre[k]) <= 5.0 + 1e-6 for k in keys],
            axis=0,
        )
    ]
    lines += [
        "",
        f"All three trends hold in {int(c['all'].sum())} of the {len(c)} neighbours, in "
        f"{int(within['all'].sum())} of the {len(within)} within 5 deg on every key, and in "
        f"{sum(near)} of the {len(near)} scenarios one 5-deg change away. "
        + (
            "The closest scenario is fragile: a 5-deg change of one key loses a trend in most "
            "directions of change."
            if sum(near) < len(near) / 2
            else "The trends survive most 5-deg changes of one key."
        ),
        "",
    ]
    if figure is not None:
        lines += [
            f"![fragility]({figure.relative_to(docs).as_posix()})",
            "",
            "*How many of the three trends hold around the closest scenario (centre of each panel): "
            "start shoulder x start elbow, one panel per direction.*",
            "",
        ]
    return lines


def summary_table(done: list[FigureRun]) -> list[str]:
    """One line per run of every figure."""
    lines = [
        "| figure | run | regime | Q_peak [N m] | reduction | prominent DoF | final error [mm] |",
        "|---|---|---|---|---|---|---|",
    ]
    for fr in done:
        if fr.missing:
            lines.append(f"| {fr.key} | not run (config missing) | | | | | |")
            continue
        for name, f in fr.runs.items():
            q = f"{f.default.q_peak:.0f}" + (
                "" if f.adapted is None else f" -> {f.adapted.q_peak:.0f}"
            )
            lines.append(
                f"| {fr.key} | {name} | {regime(f)[0]} | {q} | {_pct(f.reduction)} | "
                f"{f.prominent or '-'} | {f.final.final_error_mm:.3f} |"
            )
    if any(fr.key == "fig3" and not fr.missing for fr in done):
        b, a, _s = PAPER_FIG3
        lines.append(f"| paper Fig. 3 | | paper | {b:.0f} -> {a:.0f} | 67 % | - | - |")
    return lines


def _leaves(value, prefix: str = ""):
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, f"{prefix}.{k}" if prefix else k)
    else:
        yield prefix, value


def compare_facts(committed: dict, fresh: dict) -> list[str]:
    """The differences between two :func:`facts_json` (numbers with the page's tolerance)."""
    a, b = dict(_leaves(committed)), dict(_leaves(fresh))
    out = [f"{FACTS.name}: {k} is missing or new" for k in sorted(set(a) ^ set(b))]
    for k in sorted(set(a) & set(b)):
        x, y = a[k], b[k]
        numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (x, y))
        if (numbers and not _close(repr(float(x)), repr(float(y)))) or (not numbers and x != y):
            out.append(f"{FACTS.name}: {k} = {x!r}, now {y!r}")
    return out[:10]


DIGEST_FILES = (
    "pmp_pin/**/*.py",
    "urdf/planar7.urdf",
    "configs/paper/*.yaml",
    "configs/sweeps/*.yaml",
    "docs/data/*.parquet",
    "tools/make_results.py",
    "tools/results_facts.py",
    "tools/results_sweeps.py",
)
"""What the page is computed from: its digest is on the page, and ``--check`` recomputes it."""


def sources_digest() -> str:
    """SHA-256 (first 16 hex digits) of every file of :data:`DIGEST_FILES`, by path."""
    import hashlib

    h = hashlib.sha256()
    for pattern in DIGEST_FILES:
        for path in sorted(ROOT.glob(pattern)):
            if "__pycache__" in path.parts:
                continue
            h.update(path.relative_to(ROOT).as_posix().encode() + b"\0")
            h.update(path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


ENVIRONMENT = "## Run environment"
"""The page's last section: what varies between two runs of the same sources (never checked)."""
DIGEST_LINE = "- sources: digest `{}`"


def environment(total_s: float, overrides: list[str], figures: list[FigureRun]) -> list[str]:
    """Machine, versions, sources and time of the run."""
    import pinocchio as pin

    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from pmp_pin.adaptation import default_workers

    times = ", ".join(f"{fr.key} {fr.wall_time_s:.1f} s" for fr in figures if not fr.missing)
    lines = [
        ENVIRONMENT,
        "",
        DIGEST_LINE.format(sources_digest())
        + " (SHA-256 of "
        + ", ".join(f"`{p}`" for p in DIGEST_FILES)
        + "): `python tools/make_results.py --check` recomputes every number above, and "
        "fails when one differs",
        f"- date: {dt.datetime.now(dt.UTC).strftime('%Y-%m-%d %H:%M UTC')}",
        f"- machine: {platform.system()} {platform.release()} ({platform.machine()}), {cpu}, "
        f"{os.cpu_count()} logical CPUs, {default_workers()} adaptation workers",
        f"- software: Python {platform.python_version()}, Pinocchio {pin.__version__}, "
        f"NumPy {np.__version__}",
        f"- run times: {times}; total {total_s:.0f} s (the sweeps' tables are read, not run)",
        f"- command: `python tools/make_results.py{_args_text()}`",
    ]
    if overrides:
        lines.append(
            f"- **config overrides**: {', '.join(f'`{o}`' for o in overrides)} (not the paper configs)"
        )
    return [*lines, ""]


def _args_text() -> str:
    args = sys.argv[1:]
    return "" if not args else " " + " ".join(args)


def _git(*args: str) -> str:
    try:
        out = subprocess.run(
            ["git", *args], cwd=ROOT, capture_output=True, text=True, check=True, timeout=30
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return out.stdout.strip()


def page(
    done: list[FigureRun],
    docs: Path,
    total_s: float,
    overrides: list[str],
    extra: list[str] = (),
) -> str:
    """The whole of ``results.md`` (``extra``: the sections of the sweeps)."""
    lines = [
        "# Results: Morasso (2025), Figs. 3-6, against our runs",
        "",
        "<!-- generated by tools/make_results.py: do not edit, run the script again -->",
        "",
        "Generated by `tools/make_results.py`, which runs `configs/paper/fig3.yaml` ... `fig6.yaml` "
        "fresh, reads the sweeps' tables in `docs/data/` and writes every number and verdict "
        "below; do not edit this page by hand. The run folders (metrics, trajectories, every "
        "figure of every variant) are written to `runs/paper/` (not kept in git).",
        "",
        "**Regimes.** The fields' torques at the peak decide. With the uniform Cvec a reach is in "
        "the *wall regime* when, at the joint and instant of Q_peak, the CoM field's torque "
        f"cancels at least {100 * WALL_SHARE:.0f} % of the focal field's pull: the balance wall "
        "(the foot's 0.30 m / k = 6 mm long exponential wall) is braking the whole body, whatever "
        "the CoM margin in wall lengths. Otherwise the CoM field is idle, and the reach is in the "
        f"*paper regime* when Q_peak is of the paper's order ({PAPER_RANGE_NM[0]:.0f}-"
        f"{PAPER_RANGE_NM[1]:.0f} N m; paper: 130 N m); an idle-CoM reach whose Q_peak exceeds "
        f"{PAPER_RANGE_NM[1]:.0f} N m (a load, a fast or wide movement) is named as such. The "
        "CoM-wall force is the CoM field's force at the smallest margin, K_com exp(-margin / wall "
        "length). **Static / dynamic parts**: g(q) is the gravity torque of the posture "
        "(RNEA at zero velocity and acceleration), Q - g(q) what the motion adds (the kinetic "
        "part of the Lagrangian). *Significant* reduction: at least "
        f"{_pct(SIGNIFICANT)}. Cvec values are normalised to a largest element of 1.",
        "",
        "## Summary",
        "",
        *summary_table(done),
        "",
    ]
    for fr in done:
        lines += figure_section(fr, docs)
    lines += list(extra)
    lines += environment(total_s, overrides, done)
    return "\n".join(lines).rstrip() + "\n"


# ---------------------------------------------------------------------------------- running
def run_figure(
    fr: FigureRun, runs_dir: Path, overrides: list[str], progress: bool, plots: bool = True
) -> None:
    """Run one figure's config and write its run folder (and suite figures)."""
    from pmp_pin.config import load_config
    from pmp_pin.output import write_run
    from pmp_pin.runner import run

    config = load_config(fr.config_path, overrides)
    start = time.perf_counter()
    result = run(config, progress=progress)
    fr.wall_time_s = time.perf_counter() - start
    fr.folder = write_run(
        result, runs_dir / fr.key, html=False, plots=plots
    )  # a suite's figures included
    if result.variants:
        fr.runs = {name: run_facts(name, r) for name, r in result.variants.items()}
    else:
        fr.runs = {fr.key: run_facts(fr.key, result)}
    fr.result = result


CLOSEST_FIGURES = ("posture", "torques", "cvec")
"""The figures of the closest-to-paper scenario shown beside Fig. 3's."""


def _embedded(fr: FigureRun) -> tuple[str, ...]:
    if fr.key == "closest":
        return CLOSEST_FIGURES
    return SUITE_FIGURES if fr.result.variants else SINGLE_FIGURES


def committed_figures(fr: FigureRun, figures_dir: Path) -> None:
    """The figures the page embeds, as they are in ``figures_dir/<fig>/`` (``--check``)."""
    names = _embedded(fr)
    fr.figures = [p for n in names if (p := figures_dir / fr.key / f"{n}.png").exists()]


def copy_figures(fr: FigureRun, figures_dir: Path) -> None:
    """Copy the figures the page embeds into ``figures_dir/<fig>/``."""
    target = figures_dir / fr.key
    target.mkdir(parents=True, exist_ok=True)
    for stale in target.glob("*.png"):  # figures of an earlier page; nothing else is removed
        stale.unlink()
    names = _embedded(fr)
    for name in names:
        src = fr.folder / "figures" / f"{name}.png"
        if src.exists():
            dst = target / src.name
            shutil.copyfile(src, dst)
            fr.figures.append(dst)


def build_parser() -> argparse.ArgumentParser:
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", choices=FIGURES, help="run only these figures")
    parser.add_argument(
        "--configs", type=Path, default=ROOT / "configs" / "paper", help="folder of figN.yaml"
    )
    parser.add_argument(
        "--runs", type=Path, default=ROOT / "runs" / "paper", help="folder of the run folders"
    )
    parser.add_argument(
        "--docs",
        type=Path,
        default=None,
        help="folder of results.md and figures/ (default: docs/, or --runs with --only / --set)",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a value of every config (the page says so), repeatable",
    )
    parser.add_argument(
        "--allow-missing",
        action="store_true",
        help="write the page even when some figN.yaml does not exist",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument(
        "--sweeps",
        action="store_true",
        help="run the sensitivity and closest-scenario sweeps again (docs/data/, a few minutes)",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="recompute the page (no figures, the sweeps' tables read) and fail when docs/results.md "
        "differs (its numbers and verdicts; the digest and run times are provenance)",
    )
    return parser


def _numbers(line: str) -> tuple[str, list[str]]:
    """A line with its numbers taken out, and the numbers as written."""
    import re

    pattern = r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
    return re.sub(pattern, "#", line), re.findall(pattern, line)


def _close(a: str, b: str) -> bool:
    """Two printed numbers equal within 2 units of their last digit or 1 % (another CPU's floats)."""
    x, y = float(a), float(b)
    digits = len(a.split(".")[1].split("e")[0]) if "." in a else 0
    unit = 10.0 ** (-digits) * (10.0 ** int(a.split("e")[1]) if "e" in a else 1.0)
    return abs(x - y) <= max(2 * unit, 0.01 * abs(x))


def compare_pages(committed: str, fresh: str) -> list[str]:
    """The differences between two pages before their run environment (numbers with a tolerance).

    Returns:
        One message per differing line (at most 10), empty when they agree.
    """
    a = committed.split(ENVIRONMENT)[0].splitlines()
    b = fresh.split(ENVIRONMENT)[0].splitlines()
    out = []
    if len(a) != len(b):
        out.append(f"{len(a)} lines before the run environment, {len(b)} when recomputed")
    for i, (x, y) in enumerate(zip(a, b, strict=False), start=1):
        (tx, nx), (ty, ny) = _numbers(x), _numbers(y)
        if tx != ty or len(nx) != len(ny) or not all(map(_close, nx, ny)):
            k = next((j for j, (u, v) in enumerate(zip(x, y, strict=False)) if u != v), 0)
            lo = max(0, k - 50)
            out.append(f"line {i}: ...{x[lo : k + 70]!r}... is now ...{y[lo : k + 70]!r}...")
        if len(out) >= 10:
            break
    return out


def check(args) -> int:
    """``--check``: recompute the page and compare it with the committed one."""
    import tempfile

    docs = args.docs or ROOT / "docs"
    committed = (docs / "results.md").read_text()
    problems = []
    runs = Path(tempfile.mkdtemp(prefix="pmp_results_check."))
    try:
        figs = [FigureRun(k, args.configs / f"{k}.yaml") for k in FIGURES]
        for fr in figs:
            run_figure(fr, runs, [], False, plots=False)
            committed_figures(fr, docs / "figures")
        data = rsw.load()
        problems += data.problems
        extra, closest = sweep_sections(figs, data, docs, runs, write=False)
        if closest is not None and closest.result is not None:
            problems += rsw.stale(data, closest.result)
    finally:
        shutil.rmtree(runs, ignore_errors=True)
    problems += compare_pages(committed, page(figs, docs, 0.0, [], extra))
    facts = docs / FACTS.name
    if not facts.is_file():
        problems.append(f"{facts} does not exist")
    else:
        problems += compare_facts(json.loads(facts.read_text()), facts_json(figs))
    if problems:
        print(f"make_results: {docs / 'results.md'} is stale:", file=sys.stderr)
        for line in problems:
            print(f"  {line}", file=sys.stderr)
        print(
            "  run python tools/make_results.py (with --sweeps if a table is stale)",
            file=sys.stderr,
        )
        return 1
    print(f"make_results: {docs / 'results.md'} is up to date", file=sys.stderr)
    return 0


def sweep_sections(
    figs: list[FigureRun], data: rsw.SweepData, docs: Path, runs: Path, *, write: bool
) -> tuple[list[str], FigureRun | None]:
    """The sensitivity and closest-scenario sections (``write``: their figures too)."""
    lines: list[str] = []
    if data.sensitivity is None:
        return [
            "## How often the paper's trends hold: a sensitivity study",
            "",
            "Not available: " + "; ".join(data.problems) + " (run `make_results.py --sweeps`).",
            "",
        ], None
    trends_png = docs / "figures" / "sensitivity" / "trends.png"
    if write:
        rsw.sensitivity_figure(data.sensitivity, trends_png)
    lines += rsw.sensitivity_lines(data, trends_png, docs)
    closest = FigureRun("closest", rsw.CLOSEST)
    fragility_png = docs / "figures" / "closest" / "fragility.png"
    if data.closest is not None:
        run_figure(closest, runs, [], False, plots=write)
        if write:
            copy_figures(closest, docs / "figures")
            rsw.fragility_figure(data.closest, fragility_png)
        else:
            committed_figures(closest, docs / "figures")
    fig3 = next((fr for fr in figs if fr.key == "fig3"), None)
    lines += closest_section(closest, fig3, data, docs, fragility_png)
    return lines, closest


def main(argv: list[str] | None = None) -> int:
    """Run the figures and write the page; 0 on success, 1 when configs are missing."""
    args = build_parser().parse_args(argv)
    if args.check:
        return check(args)
    if args.sweeps:
        print("make_results: running the sweeps (docs/data/)", file=sys.stderr)
        rsw.run_sweeps(progress=not args.quiet)
    keys = list(args.only or FIGURES)
    partial = bool(args.only) or bool(args.set)
    docs = args.docs or (args.runs if partial else ROOT / "docs")
    figs = [FigureRun(k, args.configs / f"{k}.yaml") for k in keys]
    missing = [fr for fr in figs if not fr.config_path.is_file()]
    for fr in missing:
        fr.missing = True
        print(f"make_results: {fr.config_path} does not exist", file=sys.stderr)
    if missing and not partial and not args.allow_missing:
        print("make_results: not writing the page (use --allow-missing or --only)", file=sys.stderr)
        return 1
    progress = not args.quiet and sys.stderr.isatty()
    start = time.perf_counter()
    for fr in figs:
        if fr.missing:
            continue
        print(f"make_results: running {fr.config_path}", file=sys.stderr)
        run_figure(fr, args.runs, args.set, progress)
        copy_figures(fr, docs / "figures")
    extra: list[str] = []
    if not partial:
        extra, _ = sweep_sections(figs, rsw.load(), docs, args.runs, write=True)
    total = time.perf_counter() - start
    docs.mkdir(parents=True, exist_ok=True)
    out = docs / "results.md"
    out.write_text(page(figs, docs, total, args.set, extra))
    if not partial:
        (docs / FACTS.name).write_text(json.dumps(facts_json(figs), indent=2) + "\n")
    print(f"make_results: wrote {out} ({total:.0f} s)", file=sys.stderr)
    return 1 if missing and not args.allow_missing and not partial else 0


if __name__ == "__main__":
    raise SystemExit(main())
