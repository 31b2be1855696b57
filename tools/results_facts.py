"""The facts of the paper's figures as our runs give them, and the verdicts on the paper's claims.

:mod:`make_results` (``tools/make_results.py``) runs the configs, asks this module what each run
measured (:func:`run_facts`) and whether each of the paper's claims holds (the verdict functions,
each a threshold named here), and renders the page from the answers. Nothing here writes text for
the page but the evidence of :func:`regime`; everything here can be tested on hand-made facts
(``tests/test_results_facts.py``).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

FIGURES = ("fig3", "fig4", "fig5", "fig6")

PAPER = {
    "fig3": {
        "title": "Fig. 3: one reach, then 15 steps of compliance adaptation",
        "setting": "duration 1 s, target distance 0.43 m, no load",
        "claim": (
            "Q_peak falls from 130 N m (uniform Cvec) to 43 N m after 15 gradient steps (-67 %), "
            '"a rather small modification of the kinematics can significantly improve the '
            'dynamics, reducing the peak torque by more than 50 %".'
        ),
    },
    "fig4": {
        "title": "Fig. 4: three target directions",
        "setting": "duration 1 s, target distance 0.43 m, no load, three target directions",
        "claim": (
            "In all cases a significant Q_peak reduction; the adapted Cvec profiles share the "
            "shoulder as the prominent DoF and keep the upper-limb DoFs above the lower-limb ones; "
            "some direction is more challenging: the hand deviates more from the straight path."
        ),
    },
    "fig5": {
        "title": "Fig. 5: loads of 0, 20 and 40 kg",
        "setting": "same direction, 0.43 m, 1 s; load 0 / 20 / 40 kg in the hand",
        "claim": (
            "In all cases a significant Q_peak reduction; as the load increases the prominent DoF "
            "of the adapted Cvec shifts from the upper to the lower part of the body."
        ),
    },
    "fig6": {
        "title": "Fig. 6: durations of 1.4, 1.0 and 0.6 s",
        "setting": "same direction, 0.43 m, no load; duration 1.4 / 1.0 / 0.6 s",
        "claim": (
            "In all cases a significant Q_peak reduction; the adapted Cvec and the torques are very "
            "similar for the slow (1.4 s) and the 1 s movement; at 0.6 s the kinetic part of the "
            "Lagrangian becomes preponderant over the potential part."
        ),
    },
}
PAPER_FIG3 = (130.0, 43.0, 15)
"""Fig. 3 of the paper: Q_peak before and after [N m], gradient steps."""

BODY_PART = {
    "ankle": "lower",
    "knee": "lower",
    "hip": "lower",
    "lumbar": "trunk",
    "shoulder": "upper",
    "elbow": "upper",
    "wrist": "upper",
}
"""Body part of each DoF of the planar body (lower limb, trunk, upper limb)."""

SIGNIFICANT = 0.25
"""A Q_peak reduction of at least this share is called significant."""
SMALL_CHANGE_DEG = 15.0
"""[deg] a joint-angle difference between the two plans up to this is a small change of kinematics."""
PAPER_RANGE_NM = (80.0, 250.0)
"""[N m] Q_peak with the uniform Cvec of the paper's regime (paper: 130 N m)."""
WALL_SHARE = 0.5
"""The wall regime: at the joint and instant of Q_peak the CoM field's torque cancels at least this
share of the focal field's."""
SIMILAR_DECADES = 0.5
"""Two Cvec profiles are very similar when no group differs by more than this many decades."""
SIMILAR_TORQUE = 0.15
"""Two Q_peaks are very similar when they differ by at most this share."""


# ---------------------------------------------------------------------------------- the facts
@dataclass
class PlanFacts:
    """Numbers of one plan."""

    q_peak: float
    peak_joint: str
    peak_time: float
    static_peak: float
    dynamic_peak: float
    static_final: float
    com_range_mm: tuple[float, float] | None
    com_margin_mm: float | None
    final_error_mm: float
    path_dev_mm: float
    reached: bool
    peak_speed: float
    peak_speed_expected: float | None
    q0: np.ndarray
    q: np.ndarray
    joint_names: tuple[str, ...]
    rom_margin_deg: float | None = None
    rom_joint: str | None = None
    zmp_margin_mm: float | None = None
    dynamically_feasible: bool | None = None
    excursion_deg: dict[str, float] = field(default_factory=dict)
    start_deg: dict[str, float] = field(default_factory=dict)

    @property
    def moves_most(self) -> str | None:
        """The joint with the largest excursion."""
        return max(self.excursion_deg, key=self.excursion_deg.get) if self.excursion_deg else None


@dataclass
class RunFacts:
    """Numbers of one run (a figure or one variant of it)."""

    name: str
    spec: object
    default: PlanFacts
    adapted: PlanFacts | None
    groups: list[str] = field(default_factory=list)
    cvec: list[float] = field(default_factory=list)
    steps: int = 0
    best_step: int = 0
    stop: str = ""
    wall_time_s: float = 0.0
    relax_change_deg: float = 0.0
    wall_length_mm: float | None = None
    com_gain: float | None = None
    peak_fields: dict[str, float] = field(default_factory=dict)
    gradient0: dict[str, float] = field(default_factory=dict)

    @property
    def final(self) -> PlanFacts:
        """The final plan (adapted when adaptation ran)."""
        return self.adapted or self.default

    @property
    def reduction(self) -> float | None:
        """Relative Q_peak reduction by the adaptation."""
        if self.adapted is None:
            return None
        return 1.0 - self.adapted.q_peak / self.default.q_peak

    @property
    def prominent(self) -> str | None:
        """The group with the largest adapted compliance (None when Cvec stayed uniform)."""
        if not self.cvec or max(self.cvec) <= 1.01 * min(self.cvec):
            return None
        return self.groups[int(np.argmax(self.cvec))]

    def part_cvec(self, part: str) -> list[float]:
        """Adapted Cvec of the groups of one body part."""
        return [c for g, c in zip(self.groups, self.cvec, strict=True) if BODY_PART.get(g) == part]


def plan_facts(plan, support, robot) -> PlanFacts:
    """The numbers of one plan."""
    tr, tq, m = plan.trajectory, plan.torques, plan.metrics
    excursion, start = {}, {}
    for j in robot.actuated_joint_ids:
        joint = robot.model.joints[j]
        if joint.nq == 1 and joint.nv == 1:
            angle = np.degrees(tr.q[:, joint.idx_q])
            excursion[robot.model.names[j]] = float(np.ptp(angle))
            start[robot.model.names[j]] = float(angle[0])
    com_range = None
    if support is not None and support.dim == 1:
        axis = support.axes[0]
        com_range = (1000 * float(tr.com[:, axis].min()), 1000 * float(tr.com[:, axis].max()))
    margin = m.get("com_min_margin_m")
    i_t = int(np.argmax(np.abs(tq.tau).max(axis=1)))
    return PlanFacts(
        q_peak=tq.q_peak,
        peak_joint=tq.peak_joint,
        peak_time=float(tq.t[i_t] - tq.t[0]),
        static_peak=float(np.abs(tq.tau_static).max()),
        dynamic_peak=float(np.abs(tq.tau - tq.tau_static).max()),
        static_final=float(np.abs(tq.tau_static[-1]).max()),
        com_range_mm=com_range,
        com_margin_mm=None if margin is None else 1000 * margin,
        final_error_mm=1000 * m["final_error_m"],
        path_dev_mm=1000 * m["path_max_deviation_m"],
        reached=bool(m["reached"]),
        peak_speed=m.get("peak_speed_m_s"),
        peak_speed_expected=m.get("peak_speed_expected_m_s"),
        q0=np.asarray(tr.q[0]),
        q=np.asarray(tr.q),
        joint_names=tuple(tq.names),
        rom_margin_deg=None
        if m.get("rom_min_margin_rad") is None
        else math.degrees(m["rom_min_margin_rad"]),
        rom_joint=m.get("rom_min_margin_joint"),
        zmp_margin_mm=None if m.get("zmp_min_margin_m") is None else 1000 * m["zmp_min_margin_m"],
        dynamically_feasible=m.get("dynamically_feasible"),
        excursion_deg=excursion,
        start_deg=start,
    )


def run_facts(name: str, result) -> RunFacts:
    """The numbers of a single run."""
    scenario = result.scenario
    support = scenario.support
    first = result.initial or result.plan
    facts = RunFacts(
        name=name,
        spec=result.config.spec,
        default=plan_facts(first, support, scenario.robot),
        adapted=None
        if result.initial is None
        else plan_facts(result.plan, support, scenario.robot),
        wall_time_s=float(result.metrics.get("wall_time_s", 0.0)),
    )
    relax = first.metrics.get("relaxation") or {}
    facts.relax_change_deg = float(relax.get("max_joint_change_deg", 0.0))
    facts.peak_fields = peak_fields(first, scenario)
    if result.adaptation is not None:
        ad = result.adaptation
        facts.groups = list(ad.groups)
        facts.cvec = [float(c) for c in ad.adapted.cvec]
        facts.steps = len(ad.history) - 1
        facts.best_step = ad.adapted.step
        facts.stop = ad.stop_reason
        if ad.gradients:
            facts.gradient0 = dict(zip(ad.groups, ad.gradients[0], strict=True))
    spec = result.config.spec
    if spec.support is not None and spec.support.com_interval is not None:
        lo, hi = spec.support.com_interval
        facts.wall_length_mm = 1000 * (hi - lo) / spec.fields.com.sharpness
        facts.com_gain = spec.fields.com.gain
    return facts


def peak_fields(plan, scenario) -> dict[str, float]:
    """The CoM and focal fields' torques at the joint and instant of Q_peak [N m] (empty without)."""
    from pmp_pin.fields import ComField, FocalField

    fields = plan.trajectory.field_torques or {}
    com = next((f.name for f in scenario.composer.fields if isinstance(f, ComField)), None)
    focal = next((f.name for f in scenario.composer.fields if isinstance(f, FocalField)), None)
    if com not in fields or focal not in fields:
        return {}
    tau = plan.torques.tau
    i = int(np.argmax(np.abs(tau).max(axis=1)))
    j = int(np.argmax(np.abs(tau[i])))
    iv = int(scenario.robot.actuated_v_idx[j])
    return {
        "t": float(plan.torques.t[i] - plan.torques.t[0]),
        "joint": plan.torques.names[j],
        "com": float(fields[com][i, iv]),
        "focal": float(fields[focal][i, iv]),
    }


# ---------------------------------------------------------------------------------- verdicts
def regime(f: RunFacts) -> tuple[str, str]:
    """Which regime the reach with the uniform Cvec is in: a short name and the evidence.

    The fields' torques at the peak decide: when, at the joint and instant of Q_peak, the CoM
    field's torque cancels at least :data:`WALL_SHARE` of the focal field's pull, the balance wall
    is braking the body and sets the peak (the wall regime). Otherwise the paper regime when Q_peak
    is in :data:`PAPER_RANGE_NM`, else the CoM field is idle but the torque is outside the paper's
    range (a load, a fast movement). The CoM margin is evidence, not the criterion: a margin of
    several wall lengths still leaves the wall's exponential force strong enough to cancel a small
    pull.
    """
    d = f.default
    pf = f.peak_fields
    share = None
    if pf and abs(pf["focal"]) > 0:
        share = -pf["com"] / pf["focal"]
    force = ""
    if d.com_margin_mm is not None and f.wall_length_mm and f.com_gain:
        wall = f.com_gain * math.exp(-d.com_margin_mm / f.wall_length_mm)
        force = f", CoM-wall force at most {wall:.2g} N"
    at_peak = ""
    if pf:
        at_peak = (
            f"CoM field {pf['com']:+.3f} vs focal {pf['focal']:+.3f} N m at the {pf['joint']} "
            f"at the peak, t = {pf['t']:.2f} s; "
        )
    evidence = (
        f"{at_peak}CoM margin {_num(d.com_margin_mm, 1)} mm{force}, Q_peak {d.q_peak:.0f} N m"
    )
    if share is not None and share >= WALL_SHARE:
        return "wall", evidence
    if PAPER_RANGE_NM[0] <= d.q_peak <= PAPER_RANGE_NM[1]:
        return "paper", evidence
    if d.q_peak > PAPER_RANGE_NM[1]:
        return "CoM field idle, Q_peak above the paper's range", evidence
    return "CoM field idle, Q_peak below the paper's range", evidence


def order_verdict(f: RunFacts) -> tuple[bool | None, str]:
    """Whether every upper-limb DoF is more compliant than every lower-limb DoF."""
    upper, lower = f.part_cvec("upper"), f.part_cvec("lower")
    if not upper or not lower:
        return None, "no upper/lower-limb groups"
    ok = min(upper) > max(lower)
    return ok, f"smallest upper-limb {min(upper):.2g} vs largest lower-limb {max(lower):.2g}"


def largest_change(f: RunFacts) -> tuple[float, str]:
    """Largest joint-angle difference between the default and the adapted plan [deg]."""
    if f.adapted is None or f.default.q.shape != f.adapted.q.shape:
        return 0.0, "-"
    diff = np.degrees(np.abs(f.adapted.q - f.default.q)).max(axis=0)
    j = int(np.argmax(diff))
    names = f.default.joint_names
    return float(diff[j]), names[j] if j < len(names) else str(j)


def start_difference(f: RunFacts) -> float:
    """Largest start-posture difference between the default and adapted plans [deg]."""
    if f.adapted is None:
        return 0.0
    return float(np.degrees(np.abs(f.adapted.q0 - f.default.q0)).max())


def _num(value, digits=1) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f}"


def direction_deg(spec) -> float | None:
    """Direction of a planar reach [deg] from the forward axis (up positive)."""
    off = spec.task.offset
    if off is None or len(off) != 2:
        return None
    return math.degrees(math.atan2(off[1], off[0]))


@dataclass
class FigureRun:
    """One figure's run."""

    key: str
    config_path: Path
    result: object = None
    folder: Path | None = None
    wall_time_s: float = 0.0
    runs: dict[str, RunFacts] = field(default_factory=dict)
    figures: list[Path] = field(default_factory=list)
    missing: bool = False


SAME_PATH_MM = 5.0
"""[mm] any Cvec gives the same hand path when no plan leaves the straight path by more than this."""
SAME_SPEED_SHARE = 0.03
"""... and the same bell when every peak speed is within this share of ``1.875 d / T``."""
HALVED = 0.5
"""The paper's Fig. 3 claim: the adaptation lowers Q_peak by more than this share."""
STATIC_FLOOR = 1.2
"""An adapted Q_peak up to this many times its final posture's static torque is at that floor."""
DIRECTION_RATIO = 2.0
"""Some direction deviates more: its largest path deviation is this many times the smallest one."""
SAME_START_DEG = 1.0
"""[deg] both plans start from the same posture when no joint differs by more than this."""
BODY_RANK = {"upper": 2, "trunk": 1, "lower": 0}
"""Body parts from the top down (the prominent DoF's shift with the load)."""


def significant_reductions(runs: dict[str, RunFacts]) -> tuple[bool, dict[str, float], list[str]]:
    """Whether every adapted run lowered Q_peak by at least :data:`SIGNIFICANT`.

    Returns:
        The verdict, the reduction of each adapted run, and the runs below the threshold.
    """
    reductions = {n: f.reduction for n, f in runs.items() if f.reduction is not None}
    small = [n for n, r in reductions.items() if r < SIGNIFICANT]
    return not small, reductions, small


def same_path_and_speed(runs: dict[str, RunFacts]) -> tuple[bool, float, float]:
    """Whether every plan keeps the straight path and the minimum-jerk peak speed.

    Returns:
        The verdict, the largest path deviation [mm] and the largest relative peak-speed error.
    """
    worst_dev = max(max(f.default.path_dev_mm, f.final.path_dev_mm) for f in runs.values())
    speeds = []
    for f in runs.values():
        for p in (f.default, f.adapted):
            if p is not None and p.peak_speed and p.peak_speed_expected:
                speeds.append(abs(p.peak_speed / p.peak_speed_expected - 1.0))
    worst_speed = max(speeds, default=0.0)
    return worst_dev <= SAME_PATH_MM and worst_speed <= SAME_SPEED_SHARE, worst_dev, worst_speed


def halves_q_peak(f: RunFacts) -> bool:
    """Fig. 3's claim: the adaptation lowers Q_peak by more than :data:`HALVED`."""
    return f.reduction is not None and f.reduction >= HALVED


def at_static_floor(p: PlanFacts) -> bool:
    """Whether a plan's Q_peak is within :data:`STATIC_FLOOR` of its final posture's static torque."""
    return p.q_peak <= STATIC_FLOOR * p.static_final


def small_kinematic_change(f: RunFacts) -> tuple[bool, float, str]:
    """Whether no joint angle differs by more than :data:`SMALL_CHANGE_DEG` between the plans.

    Returns:
        The verdict, the largest difference [deg] and its joint.
    """
    change, joint = largest_change(f)
    return change <= SMALL_CHANGE_DEG, change, joint


def shoulder_prominent(runs: dict[str, RunFacts]) -> tuple[bool | None, dict[str, str]]:
    """Whether the shoulder is the prominent DoF of every run whose Cvec the adaptation changed.

    Returns:
        The verdict (None when no run has a prominent DoF) and each run's prominent DoF.
    """
    prominent = {n: f.prominent for n, f in runs.items() if f.prominent}
    if not prominent:
        return None, {}
    return all(p == "shoulder" for p in prominent.values()), prominent


def upper_above_lower(
    runs: dict[str, RunFacts],
) -> tuple[bool, dict[str, tuple[bool | None, str]]]:
    """Whether every run keeps its upper-limb DoFs more compliant than its lower-limb ones.

    Returns:
        The verdict over the runs it applies to, and each run's :func:`order_verdict`.
    """
    verdicts = {n: order_verdict(f) for n, f in runs.items()}
    return all(v[0] for v in verdicts.values() if v[0] is not None), verdicts


def direction_contrast(dev_mm: dict[str, float]) -> tuple[bool, str, str, float]:
    """Whether some direction deviates :data:`DIRECTION_RATIO` times more than another.

    Args:
        dev_mm: The largest path deviation of each run [mm].

    Returns:
        The verdict, the worst and the best run, and their ratio.
    """
    worst, best = max(dev_mm, key=dev_mm.get), min(dev_mm, key=dev_mm.get)
    ratio = dev_mm[worst] / max(dev_mm[best], 1e-9)
    return ratio >= DIRECTION_RATIO, worst, best, ratio


def shifts_down(parts: list[str]) -> bool | None:
    """Whether the prominent DoF moves from the upper body down as the load grows.

    Args:
        parts: The body part of each run's prominent DoF, by growing load.

    Returns:
        The verdict, or None with fewer than two runs or a DoF of no known part.
    """
    seq = [BODY_RANK.get(p, -1) for p in parts]
    if len(seq) < 2 or any(x < 0 for x in seq):
        return None
    return seq[0] == 2 and seq[-1] < 2 and all(b <= a for a, b in itertools.pairwise(seq))


def kinetic_dominates(p: PlanFacts) -> bool:
    """Whether the motion's part of a plan's peak torque exceeds its static (gravity) part."""
    return p.dynamic_peak > p.static_peak


def similar_adaptations(a: RunFacts, b: RunFacts) -> tuple[bool, float, float]:
    """Whether two runs end with very similar Cvec and Q_peak (:data:`SIMILAR_DECADES`, :data:`SIMILAR_TORQUE`).

    Returns:
        The verdict, the largest Cvec difference [decades] and the relative Q_peak difference.
    """
    decades = float(np.max(np.abs(np.log10(a.cvec) - np.log10(b.cvec))))
    torque = abs(a.final.q_peak / b.final.q_peak - 1.0)
    return decades <= SIMILAR_DECADES and torque <= SIMILAR_TORQUE, decades, torque


def same_start(runs: dict[str, RunFacts]) -> tuple[bool | None, str | None, dict[str, float]]:
    """Whether each adapted plan starts within :data:`SAME_START_DEG` of the uniform one.

    Returns:
        The verdict (None without adaptation), the run that moves most, and each run's
        :func:`start_difference` [deg].
    """
    moved = {n: start_difference(f) for n, f in runs.items() if f.adapted is not None}
    if not moved:
        return None, None, {}
    worst = max(moved, key=moved.get)
    return moved[worst] <= SAME_START_DEG, worst, moved


FACTS = ROOT / "docs" / "results.json"
"""The page's headline numbers as data (``tools/make_readme.py`` fills the README from them)."""


def facts_json(done: list[FigureRun]) -> dict:
    """The headline numbers of every run, rounded as the page prints them or finer."""
    figures: dict[str, dict] = {}
    for fr in done:
        if fr.missing:
            continue
        figures[fr.key] = {
            name: {
                "q_peak_initial_nm": round(f.default.q_peak, 1),
                "q_peak_adapted_nm": None if f.adapted is None else round(f.adapted.q_peak, 1),
                "reduction_pct": None if f.reduction is None else round(100 * f.reduction, 1),
                "adaptation_steps": f.steps,
                "final_error_mm": round(f.final.final_error_mm, 4),
                "reached": f.final.reached,
            }
            for name, f in fr.runs.items()
        }
    before, after, steps = PAPER_FIG3
    return {
        "generated_by": "tools/make_results.py",
        "paper": {
            "fig3_q_peak_initial_nm": before,
            "fig3_q_peak_adapted_nm": after,
            "fig3_reduction_pct": round(100 * (1 - after / before), 1),
            "fig3_adaptation_steps": steps,
        },
        "figures": figures,
    }
