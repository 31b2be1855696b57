"""Figures of a run, after the panels of Morasso (2025), Figs. 3-6.

:func:`write_figures` writes PNG files (Agg, no pyplot state, no timestamps: the same run gives the
same bytes) into a run's ``figures/`` folder:

``posture.png``
    Stick figures of the initial (grey) and final (black) postures, the hand path (blue), the moving
    target (dashed), the CoM and its ground projection (green) over the support. One panel per plan
    (default and adapted Cvec when the compliance was adapted). A planar body is drawn in its task
    plane; a 3D robot as its kinematic tree projected on the sagittal (x-z) and frontal (y-z) planes,
    plus a top view (x-y) with the support polygon and the CoM path.
``torques.png``
    Joint torques ``Q_i(t)`` [N m] by inverse dynamics, per plan, with ``Q_peak`` marked; the lower row
    is the dynamic part ``Q - g(q)`` (what the motion adds to holding the posture).
``joints.png``
    Joint angles [deg] against time, default Cvec in blue and adapted in red, one panel per joint.
``speed.png``
    Hand speed [m/s] with the minimum-jerk bell (peak ``1.875 d / T`` at ``T / 2``), and the hand's
    distance from the straight start-target segment [mm].
``dynamics.png``
    Whether a robot could perform each plan (:mod:`pmp_pin.feasibility`): the ZMP's margin to the
    support boundary [mm], the friction ratio ``|F_t| / F_n`` of the total reaction and of each
    foot against ``mu``, the normal force [N] against 0 and the weight, and the largest
    ``|tau_i| / tau_max,i`` against 1, over time; samples where the feet's cones cannot balance
    the base are shaded.
``cvec.png`` (adaptation only)
    ``Cvec`` per adapted group before (blue) and after (red) adaptation, log scale, largest = 1.
``qpeak.png`` (adaptation only)
    ``Q_peak`` per accepted adaptation step, and the final error of each step against the tolerance.
``execution.png`` (``--execute`` only)
    The plans executed in MuJoCo beside the plans (:mod:`pmp_pin.execution.figure`).

A suite (a result with ``variants``) gets comparison figures instead (:func:`write_suite_figures`):
postures and torques of every variant side by side, the adapted Cvec of each variant, Q_peak
before / after with its static and dynamic parts, and the hand speed and path deviation of each.

Robots with many joints (Talos: ~30 actuated) keep readable legends: the :data:`MAX_LINES` joints
with the largest peak torque are drawn in colour, the others in thin grey.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

DEFAULT_COLOR = "tab:blue"
"""Colour of the plan with the config's (default) Cvec."""
ADAPTED_COLOR = "tab:red"
"""Colour of the plan with the adapted Cvec."""
HAND_COLOR = "tab:blue"
OTHER_HAND_COLOR = "tab:purple"
"""Paths of the effectors after the first (``task.effectors``)."""
COM_COLOR = "tab:green"
TARGET_COLOR = "0.25"
SUPPORT_COLOR = "0.55"
INITIAL_POSTURE_COLOR = "0.65"
FINAL_POSTURE_COLOR = "0.05"
CONFIGURED_POSTURE_COLOR = "tab:orange"
"""The configured start posture (``robot.posture``), drawn when the relaxation moved it."""
MIN_DRAWN_RELAX_DEG = 0.1
"""[deg] the configured posture is drawn when the relaxation moved a joint at least this much."""
TARGET_MARK_DT = 0.1
"""[s] spacing of the moving target's dots in ``posture.png``."""
OBSTACLE_COLOR = "tab:brown"
MAX_LINES = 10
"""Most joints drawn in colour in one panel; the others are thin grey lines."""
MAX_JOINT_PANELS = 16
"""Most joints given a panel of their own in ``joints.png`` (those that move most)."""
MIN_PANEL_SPAN = {"deg": 0.5, "m": 1.0e-3}
"""A joint whose angle [deg] (or position [m]) spans less than this gets no panel in
``joints.png`` (the title says how many are left out): a panel costs as much to draw as a plan."""
MIN_ANGLE_SPAN_DEG = 5.0
"""[deg] smallest y range of a joint-angle panel."""
MIN_POSITION_SPAN_M = 0.02
"""[m] smallest y range of a prismatic-joint panel."""
PEAK_SPEED_FACTOR = 1.875
"""Peak of the minimum-jerk speed profile in units of ``d / T``."""
DPI = 110
AXIS_NAMES = ("x", "y", "z")

_STYLE = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "svg.hashsalt": "pmp_pin",
    "axes.titley": 1.0,  # no automatic title placement: it measures every tick label (~half a draw)
}


@dataclass(frozen=True)
class _Curve:
    """One plan to draw: its label, colour and data."""

    label: str
    color: str
    plan: object


# ---------------------------------------------------------------------------------- entry points
def write_figures(result, folder: Path) -> list[Path]:
    """Write the figures of a run (or, for a suite, the comparison figures) into ``folder``.

    Args:
        result: A :class:`pmp_pin.runner.RunResult`.
        folder: Output folder (created).

    Returns:
        The PNG files written, in a fixed order.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if result.variants:
        return write_suite_figures(result, folder)
    import matplotlib

    with matplotlib.rc_context(_STYLE):
        written = [
            _save(posture_figure(result), folder / "posture.png"),
            _save(torques_figure(result), folder / "torques.png"),
            _save(joints_figure(result), folder / "joints.png"),
            _save(speed_figure(result), folder / "speed.png"),
        ]
        if any(c.plan.dynamics is not None for c in _curves(result)):
            written.append(_save(dynamics_figure(result), folder / "dynamics.png"))
        if result.adaptation is not None:
            written.append(_save(cvec_figure(result), folder / "cvec.png"))
            written.append(_save(qpeak_figure(result), folder / "qpeak.png"))
        if getattr(result, "executions", None):
            from .execution.figure import execution_figure

            written.append(_save(execution_figure(result), folder / "execution.png"))
    return written


def write_suite_figures(result, folder: Path) -> list[Path]:
    """Write the figures comparing the variants of a suite into ``folder``.

    ``postures.png`` and ``torques.png`` hold one row per variant (default and adapted Cvec side by
    side); ``cvec.png`` the adapted Cvec of every variant; ``qpeak.png`` Q_peak before and after, and
    the static and dynamic parts of each plan's peak; ``speed.png`` the hand speed and the distance
    from the straight path of every variant.

    Args:
        result: A :class:`pmp_pin.runner.RunResult` with ``variants``.
        folder: Output folder (created).

    Returns:
        The PNG files written.
    """
    import matplotlib

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    variants = {name: r for name, r in result.variants.items() if r.plan is not None}
    if not variants:
        return []
    with matplotlib.rc_context(_STYLE):
        written = [_save(suite_posture_figure(variants), folder / "postures.png")]
        written.append(_save(suite_torques_figure(variants), folder / "torques.png"))
        if any(r.adaptation is not None for r in variants.values()):
            written.append(_save(suite_cvec_figure(variants), folder / "cvec.png"))
        written.append(_save(suite_qpeak_figure(variants), folder / "qpeak.png"))
        written.append(_save(suite_speed_figure(variants), folder / "speed.png"))
    return written


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=DPI, metadata={"Software": None})
    return path


# ---------------------------------------------------------------------------------- helpers
def _curves(result) -> list[_Curve]:
    """The plans of a run: the config's Cvec, then the adapted one when adaptation ran."""
    if result.initial is None:
        return [_Curve(_cvec_label(result, result.plan), DEFAULT_COLOR, result.plan)]
    return [
        _Curve(_cvec_label(result, result.initial), DEFAULT_COLOR, result.initial),
        _Curve("adapted Cvec", ADAPTED_COLOR, result.plan),
    ]


def _cvec_label(result, plan) -> str:
    act = result.scenario.robot.actuated_v_idx
    c = np.asarray(plan.compliance)[act]
    return "default Cvec (uniform)" if np.allclose(c, c[0]) else "Cvec of the config"


def _is_planar(robot) -> bool:
    """Drawn in one plane: a fixed-base robot with a two-axis task."""
    return not robot.floating_base and len(robot.task_axes) == 2


def _axis_label(axis: int, robot=None) -> str:
    name = AXIS_NAMES[axis]
    if robot is not None and _is_planar(robot):
        hint = {2: "up"}.get(axis)
        if hint is None and axis == robot.task_axes[0] and robot.task_axes[1] == 2:
            hint = "forward"
        if hint:
            return f"{name} ({hint}) [m]"
    return f"{name} [m]"


def _time(plan) -> np.ndarray:
    t = np.asarray(plan.trajectory.t, dtype=float)
    return t - t[0]


def _duration(result) -> float:
    return float(result.scenario.duration)


def _ground_height(robot, scenario, q0: np.ndarray) -> float:
    """Height of the ground [m]: the lowest held foot at the start, else the world origin."""
    if robot.floating_base and scenario.feet:
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q0)
        return float(min(data.oMf[robot.frame_id(f)].translation[2] for f in scenario.feet))
    return 0.0


class _Skeleton:
    """Joint positions of a configuration: segments from each joint to its parent, and the tips."""

    def __init__(self, robot, scenario):
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        others = [f.frame_id for f in getattr(scenario, "focals", [])]  # task.effectors' frames
        self.tips = list(dict.fromkeys([robot.ee_frame_id, *others]))
        self.tips += [robot.frame_id(f) for f in (scenario.feet or [])]

    def segments(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """World segments ``(a, b)`` [m] of the kinematic tree at ``q``."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        segs = []
        for j in range(1, model.njoints):
            parent = model.parents[j]
            if parent == 0 and self.robot.floating_base:
                continue
            segs.append((data.oMi[parent].translation.copy(), data.oMi[j].translation.copy()))
        for f in self.tips:
            frame = model.frames[f]
            segs.append(
                (data.oMi[frame.parentJoint].translation.copy(), data.oMf[f].translation.copy())
            )
        return segs

    def joints(self, q: np.ndarray) -> np.ndarray:
        """World positions of the joints [m], shape (njoints - 1, 3) (call after ``segments``)."""
        return np.array([self.data.oMi[j].translation for j in range(1, self.model.njoints)])

    def frame_path(self, qs: np.ndarray, frame: int) -> np.ndarray:
        """World positions of a frame along a trajectory [m], shape (N, 3)."""
        out = np.empty((len(qs), 3))
        for i, q in enumerate(qs):
            pin.framesForwardKinematics(self.model, self.data, q)
            out[i] = self.data.oMf[frame].translation
        return out


def _postures(plan) -> list[tuple[np.ndarray, str, str, str]]:
    """The postures a panel draws: ``(q, colour, linestyle, label)``.

    The start and final postures; when the relaxation before the Go signal moved the start posture,
    also the configured one (``robot.posture``), dashed.
    """
    traj = plan.trajectory
    relax = traj.relaxation
    qs = traj.q
    moved = relax.q_start is not None and relax.max_joint_change_deg >= MIN_DRAWN_RELAX_DEG
    start = "start posture (relaxed)" if moved else "start posture"
    out = []
    if moved:
        out.append(
            (
                relax.q_start,
                CONFIGURED_POSTURE_COLOR,
                "--",
                "configured posture (robot.posture)",
            )
        )
    out.append((qs[0], INITIAL_POSTURE_COLOR, "-", start))
    out.append((qs[-1], FINAL_POSTURE_COLOR, "-", "final posture"))
    return out


def _draw_skeleton(ax, segments, h: int, v: int, color, style: str, label: str, lw: float):
    """A posture's segments as one line collection (one artist: fast to draw)."""
    from matplotlib.collections import LineCollection

    lines = LineCollection(
        [[(a[h], a[v]), (b[h], b[v])] for a, b in segments],
        colors=[color],
        linestyles=style,
        linewidths=lw,
        capstyle="round",
        label=label,
        zorder=3 if style == "-" else 2,
    )
    ax.add_collection(lines, autolim=True)
    return lines


def _target_marks(plan) -> slice:
    """Samples of the moving target drawn as dots: every :data:`TARGET_MARK_DT`."""
    t = plan.trajectory.t
    spacing = float(t[1] - t[0]) if len(t) > 1 else TARGET_MARK_DT
    return slice(None, None, max(1, round(TARGET_MARK_DT / spacing)))


def _draw_target(ax, target: np.ndarray, marks: slice, h: int, v: int) -> None:
    """The moving target as dots over the hand path (they coincide when the hand tracks it)."""
    ax.plot(
        target[marks, h],
        target[marks, v],
        "o",
        ls="none",
        ms=3.2,
        mfc="white",
        mec=TARGET_COLOR,
        mew=1.0,
        label=f"moving target (every {TARGET_MARK_DT:g} s)",
        zorder=8,
    )


def _target_path(robot, plan, hand: np.ndarray) -> np.ndarray:
    """World positions of the moving target [m], shape (N, 3); non-task axes follow the hand."""
    out = hand.copy()
    out[:, list(robot.task_axes)] = plan.trajectory.p_target
    return out


def _goal_world(robot, plan, hand: np.ndarray) -> np.ndarray:
    goal = hand[-1].copy()
    goal[list(robot.task_axes)] = plan.trajectory.goal
    return goal


def _mm(value) -> str:
    return "-" if value is None else f"{1000 * value:.3g} mm"


def _plan_summary(plan) -> str:
    m = plan.metrics
    tq = plan.torques
    lines = [
        f"Q_peak {tq.q_peak:.0f} N m ({tq.peak_joint})",
        f"final error {_mm(m.get('final_error_m'))}",
        f"path deviation {_mm(m.get('path_max_deviation_m'))}",
    ]
    if m.get("com_min_margin_m") is not None:
        lines.append(f"CoM margin {_mm(m['com_min_margin_m'])}")
    relax = plan.trajectory.relaxation
    if not relax.skipped and relax.max_joint_change_deg >= MIN_DRAWN_RELAX_DEG:
        lines.append(
            f"relaxation moved {relax.max_change_joint} {relax.max_joint_change_deg:.1f} deg"
        )
    elif relax.skipped:
        lines.append("start not relaxed (task.relax: false)")
    return "\n".join(lines)


def _info_box(ax, text: str, loc: str = "upper left") -> None:
    x, ha = (0.02, "left") if "left" in loc else (0.98, "right")
    y, va = (0.98, "top") if "upper" in loc else (0.02, "bottom")
    ax.text(
        x,
        y,
        text,
        transform=ax.transAxes,
        ha=ha,
        va=va,
        fontsize=8,
        bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"},
    )


# ---------------------------------------------------------------------------------- posture
def posture_figure(result) -> Figure:
    """Initial and final postures, hand path, moving target and CoM (``posture.png``)."""
    robot = result.scenario.robot
    curves = _curves(result)
    if _is_planar(robot):
        (x0, x1), (y0, y1) = _planar_bounds([(result, c) for c in curves])
        width = float(np.clip(5.6 * (x1 - x0) / (y1 - y0), 3.0, 8.0))
        fig = Figure(figsize=(width * len(curves) + 1.0, 7.0), layout="constrained")
        axes = fig.subplots(1, len(curves), sharex=True, sharey=True, squeeze=False)[0]
        for ax, curve in zip(axes, curves, strict=True):
            _planar_panel(ax, result, curve)
        axes[0].set_xlim(x0, x1)
        axes[0].set_ylim(y0, y1)
        _shared_legend(fig, axes, ncol=3)
        fig.suptitle(f"{result.name}: postures, hand path and CoM")
        return fig
    fig = Figure(figsize=(14, 4.9 * len(curves) + 0.7), layout="constrained")
    axes = fig.subplots(len(curves), 3, squeeze=False)
    for row, curve in zip(axes, curves, strict=True):
        _tree_panels(row, result, curve)
    _shared_legend(fig, axes, ncol=5)
    fig.suptitle(f"{result.name}: postures (kinematic tree), hand path and CoM")
    return fig


def _shared_legend(fig: Figure, axes, ncol: int) -> None:
    """One legend below the figure with every label of ``axes`` once."""
    seen: dict = {}
    for ax in np.ravel(axes):
        handles, labels = ax.get_legend_handles_labels()
        for handle, label in zip(handles, labels, strict=True):
            seen.setdefault(label, handle)
    fig.legend(seen.values(), seen.keys(), loc="outside lower center", ncol=ncol, frameon=False)


def _planar_bounds(items) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits [m] holding every posture, path and the support of planar panels."""
    pts = []
    for result, curve in items:
        robot, scenario = result.scenario.robot, result.scenario
        h, v = robot.task_axes
        skel = _Skeleton(robot, scenario)
        for q, *_ in _postures(curve.plan):
            for a, b in skel.segments(q):
                pts += [a[[h, v]], b[[h, v]]]
        qs = curve.plan.trajectory.q
        pts += list(skel.frame_path(qs, robot.ee_frame_id)[:, [h, v]])
        pts += list(curve.plan.trajectory.com[:, [h, v]])
        support = scenario.support
        if support is not None and support.dim == 1:
            pts += [np.array([float(x), 0.0]) for x in support.vertices[:, 0]]
        pts += [p for o in scenario.obstacles for p in o.outline(h, v)]
    pts = np.array(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    lo, hi = lo - pad, hi + pad
    lo[1] = min(lo[1], -0.12)
    hi[0] += 0.1 * float(np.max(hi - lo))  # room for the summary box at the lower right
    return (float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1]))


def _planar_panel(ax, result, curve: _Curve, *, title: str | None = None, info=True) -> None:
    robot, scenario = result.scenario.robot, result.scenario
    plan = curve.plan
    h, v = robot.task_axes
    skel = _Skeleton(robot, scenario)
    qs = plan.trajectory.q
    for q, color, style, label in _postures(plan):
        _draw_skeleton(
            ax, skel.segments(q), h, v, color, style, label, 2.2 if style == "-" else 1.4
        )
        pts = skel.joints(q)
        ax.plot(pts[:, h], pts[:, v], "o", ls="none", ms=3.5, color=color, zorder=4)
    hand = skel.frame_path(qs, robot.ee_frame_id)
    target = _target_path(robot, plan, hand)
    ax.plot(hand[:, h], hand[:, v], color=HAND_COLOR, lw=2.4, label="hand path", zorder=5)
    _draw_target(ax, target, _target_marks(plan), h, v)
    goal = _goal_world(robot, plan, hand)
    ax.plot(goal[h], goal[v], "x", color=TARGET_COLOR, ms=8, mew=2, label="target", zorder=7)
    _other_effectors(ax, robot, plan, hand, h, v)
    if robot.load > 0:
        ax.plot(
            hand[-1, h],
            hand[-1, v],
            "s",
            color="0.2",
            ms=7,
            label=f"load {robot.load:g} kg",
            zorder=7,
        )
    _draw_obstacles(ax, scenario, h, v)
    ground = 0.0
    support = scenario.support
    com = plan.trajectory.com
    foot = 0.04
    if support is not None and support.dim == 1 and support.axes[0] == h:
        lo, hi = float(support.vertices[0, 0]), float(support.vertices[-1, 0])
        ax.fill_between(
            [lo, hi],
            ground - foot,
            ground,
            color=SUPPORT_COLOR,
            alpha=0.5,
            lw=0,
            label=f"support (foot): {AXIS_NAMES[h]} in [{lo:.2f}, {hi:.2f}] m",
            zorder=1,
        )
    ax.axhline(ground - foot, color="0.3", lw=0.8, zorder=0)
    ax.plot(com[:, h], com[:, v], ":", color=COM_COLOR, lw=1.2, label="CoM path", zorder=5)
    ax.plot(
        com[0, h], com[0, v], "o", mfc="white", mec=COM_COLOR, ms=6, label="CoM at start", zorder=6
    )
    ax.plot(com[-1, h], com[-1, v], "o", color=COM_COLOR, ms=6, label="CoM at the end", zorder=6)
    ax.plot(
        [com[:, h].min(), com[:, h].max()],
        [ground - foot / 2] * 2,
        color=COM_COLOR,
        lw=5,
        solid_capstyle="butt",
        label="CoM ground projection (range)",
        zorder=4,
    )
    ax.plot(
        com[-1, h],
        ground - foot / 2,
        "|",
        color="darkgreen",
        ms=12,
        mew=2,
        zorder=5,
    )
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(_axis_label(h, robot))
    ax.set_ylabel(_axis_label(v, robot))
    ax.set_title(title or curve.label, color=curve.color)
    if info:
        _info_box(ax, _plan_summary(plan), "lower right")


def _tree_panels(row, result, curve: _Curve) -> None:
    robot, scenario = result.scenario.robot, result.scenario
    plan = curve.plan
    qs = plan.trajectory.q
    skel = _Skeleton(robot, scenario)
    hand = skel.frame_path(qs, robot.ee_frame_id)
    target = _target_path(robot, plan, hand)
    goal = _goal_world(robot, plan, hand)
    com = plan.trajectory.com
    ground = _ground_height(robot, scenario, qs[0])
    support = scenario.support
    views = (
        ((0, 2), "sagittal plane (x-z)"),
        ((1, 2), "frontal plane (y-z)"),
        ((0, 1), "top view (x-y)"),
    )
    postures = [
        (skel.segments(q), color, style, label) for q, color, style, label in _postures(plan)
    ]
    marks = _target_marks(plan)
    for ax, ((h, v), name) in zip(row, views, strict=True):
        top = v != 2
        _draw_obstacles(ax, scenario, h, v)
        if top and support is not None and support.dim == 2:
            poly = np.vstack([support.vertices, support.vertices[:1]])
            ax.fill(poly[:, 0], poly[:, 1], color=SUPPORT_COLOR, alpha=0.35, lw=0, label="support")
            ax.plot(poly[:, 0], poly[:, 1], color=SUPPORT_COLOR, lw=1)
        for segments, color, style, label in postures:
            _draw_skeleton(ax, segments, h, v, color, style, label, 1.6 if style == "-" else 1.1)
        ax.plot(hand[:, h], hand[:, v], color=HAND_COLOR, lw=2.2, label="hand path", zorder=5)
        _draw_target(ax, target, marks, h, v)
        ax.plot(goal[h], goal[v], "x", color=TARGET_COLOR, ms=8, mew=2, label="target", zorder=7)
        _other_effectors(ax, robot, plan, hand, h, v)
        if top:
            ax.plot(com[:, h], com[:, v], color=COM_COLOR, lw=2, label="CoM ground path", zorder=6)
            ax.plot(com[-1, h], com[-1, v], "o", color=COM_COLOR, ms=5, zorder=6)
        else:
            ax.axhline(ground, color="0.3", lw=0.8, zorder=0)
            ax.plot(com[:, h], com[:, v], ":", color=COM_COLOR, lw=1.5, label="CoM path")
            ax.plot(
                [com[:, h].min(), com[:, h].max()],
                [ground] * 2,
                color=COM_COLOR,
                lw=5,
                solid_capstyle="butt",
                label="CoM ground projection (range)",
                zorder=4,
            )
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(_axis_label(h))
        ax.set_ylabel(_axis_label(v))
        ax.set_title(f"{curve.label}: {name}", color=curve.color)
    _info_box(row[0], _plan_summary(plan), "lower right")


def _other_effectors(ax, robot, plan, hand: np.ndarray, h: int, v: int) -> None:
    """The other effectors' paths, moving targets and targets, and a sequence's segment targets."""
    paths = plan.trajectory.effectors
    axes = list(robot.task_axes)
    for k, path in enumerate(paths[1:]):
        world = hand.copy()
        world[:, axes] = path.p
        target = hand.copy()
        target[:, axes] = path.p_target
        first = k == 0
        ax.plot(
            world[:, h],
            world[:, v],
            color=OTHER_HAND_COLOR,
            lw=2.2,
            zorder=5,
            label="other effectors' paths" if first else None,
        )
        _draw_target(ax, target, _target_marks(plan), h, v)
        ax.lines[-1].set_label(None)  # the first effector's entry names them
        ax.plot(target[-1, h], target[-1, v], "x", color=TARGET_COLOR, ms=8, mew=2, zorder=7)
    vias = [piece.goal for path in paths for piece in path.target.pieces[:-1]]
    for k, via in enumerate(vias):
        point = hand[-1].copy()
        point[axes] = via
        ax.plot(
            point[h],
            point[v],
            "+",
            color=TARGET_COLOR,
            ms=9,
            mew=1.5,
            zorder=7,
            label="segment targets" if k == 0 else None,
        )


def _draw_obstacles(ax, scenario, h: int, v: int) -> None:
    """Each obstacle's outline seen along the third axis, filled (``obstacles:``)."""
    for i, obstacle in enumerate(getattr(scenario, "obstacles", ())):
        poly = obstacle.outline(h, v)
        label = "obstacles" if i == 0 else None
        ax.fill(
            poly[:, 0], poly[:, 1], color=OBSTACLE_COLOR, alpha=0.35, lw=1, label=label, zorder=2
        )


# ---------------------------------------------------------------------------------- torques
def _salient(names: Sequence[str], peaks: np.ndarray, n: int = MAX_LINES) -> list[int]:
    """Indices of the ``n`` joints with the largest peaks, in model order."""
    if len(names) <= n:
        return list(range(len(names)))
    top = np.argsort(-np.asarray(peaks), kind="stable")[:n]
    return sorted(int(i) for i in top)


def _joint_colors(count: int) -> list:
    import matplotlib

    cmap = matplotlib.colormaps["tab10" if count <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(count)]


def torques_figure(result) -> Figure:
    """Joint torques of each plan with Q_peak, and their dynamic parts (``torques.png``)."""
    curves = _curves(result)
    fig = Figure(figsize=(5.6 * len(curves) + 2.2, 7.0), layout="constrained")
    axes = fig.subplots(2, len(curves), sharex=True, sharey="row", squeeze=False)
    colors = _torque_colors([curves])
    _place_notes(_torque_columns(axes, curves, _duration(result), colors))
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    _outside_legend(fig, axes)
    fig.suptitle(f"{result.name}: joint torques by inverse dynamics")
    return fig


def _torque_colors(rows: list[list[_Curve]]) -> dict[int, object]:
    """One colour per joint drawn in colour, the same in every panel (one legend for all).

    Each row's three largest joints are in, then the largest of all rows, up to
    :data:`MAX_LINES` joints (more when the rows' own peaks need it).
    """
    names = rows[0][0].plan.torques.names
    peaks = [np.max([np.abs(c.plan.torques.tau).max(axis=0) for c in row], axis=0) for row in rows]
    chosen: list[int] = []
    for row_peaks in peaks:
        chosen += [i for i in _salient(names, row_peaks, 3) if i not in chosen]
    for i in np.argsort(-np.max(peaks, axis=0), kind="stable"):
        if len(chosen) >= MAX_LINES:
            break
        if int(i) not in chosen:
            chosen.append(int(i))
    shown = sorted(chosen)
    return dict(zip(shown, _joint_colors(len(shown)), strict=True))


def _torque_columns(
    axes, curves: list[_Curve], duration: float, colors: dict, *, dynamic=True
) -> list:
    """Fill a grid column per plan: total torques (top row) and, optionally, their dynamic parts.

    Returns the panels' notes, to place with :func:`_place_notes` once every panel sharing their
    axes is drawn (the corner a note takes depends on the final limits).
    """
    names = curves[0].plan.torques.names
    notes = []
    for col, curve in enumerate(curves):
        tq = curve.plan.torques
        t = _time(curve.plan)
        ax = axes[0][col]
        _torque_lines(ax, t, tq.tau, names, colors, duration)
        ax.set_title(curve.label, color=curve.color)
        i_t, i_j = np.unravel_index(np.argmax(np.abs(tq.tau)), tq.tau.shape)
        (star,) = ax.plot(
            t[i_t],
            tq.tau[i_t, i_j],
            "*",
            color="black",
            ms=13,
            mfc="gold",
            zorder=10,
            label="Q_peak",
        )
        notes.append(
            (
                ax,
                f"Q_peak = {tq.q_peak:.1f} N m ({names[i_j]}, t = {t[i_t]:.2f} s)\n"
                f"peak of the static part g(q): {np.abs(tq.tau_static).max():.1f} N m",
                star,
                (float(t[i_t]), float(tq.tau[i_t, i_j])),
            )
        )
        if col == 0:
            ax.set_ylabel("Q(t) [N m]")
        if not dynamic:
            continue
        ax = axes[1][col]
        part = tq.tau - tq.tau_static
        _torque_lines(ax, t, part, names, colors, duration)
        k_t, k_j = np.unravel_index(np.argmax(np.abs(part)), part.shape)
        peak = (float(t[k_t]), float(part[k_t, k_j]))
        notes.append((ax, f"peak |Q - g(q)| = {np.abs(part).max():.1f} N m", None, peak))
        if col == 0:
            ax.set_ylabel("dynamic part Q - g(q) [N m]")
    return notes


def _place_notes(notes: list) -> None:
    """Put the notes :func:`_torque_columns` returned, each away from the peak it describes."""
    for ax, text, handle, peak in notes:
        _note(ax, text, handle, avoid=peak)


def _torque_lines(ax, t, data, names, colors: dict, duration: float) -> None:
    """The coloured joints as lines, the others as one grey collection (one artist: fast)."""
    from matplotlib.collections import LineCollection

    others = [i for i in range(len(names)) if i not in colors]
    if others:
        grey = LineCollection(
            [np.column_stack([t, data[:, i]]) for i in others],
            colors=["0.75"],
            linewidths=0.6,
            label=f"other {len(others)} joints",
        )
        ax.add_collection(grey, autolim=True)
    for i, color in colors.items():
        ax.plot(t, data[:, i], color=color, lw=1.4, label=names[i])
    ax.axhline(0, color="0.4", lw=0.6)
    if t[-1] > duration + 1e-9:
        ax.axvline(duration, color="0.4", lw=0.8, ls=":")
    ax.autoscale_view()


def _outside_legend(fig: Figure, axes) -> None:
    """The joints' legend to the right of the figure: every entry of ``axes`` once.

    The panels share one colour per joint (:func:`_torque_colors`), so one legend holds for all;
    the notes (Q_peak) stay in their panels.
    """
    seen: dict = {}
    for ax in np.ravel(axes):
        for artist in [*ax.collections, *ax.lines]:
            label = artist.get_label()
            if label and not label.startswith("_") and label != "Q_peak":
                seen.setdefault(label, artist)
    order = sorted(seen, key=lambda label: (label.startswith("other "), 0))
    fig.legend([seen[k] for k in order], order, loc="outside right upper")


def _note(ax, text: str, handle=None, *, avoid: tuple[float, float] | None = None) -> None:
    """A short note in a corner of the panel (a one-entry legend).

    ``avoid`` is a data point the note must not hide (a peak it describes): the note goes to the
    corner across the panel from it. Without one, where it hides the least data (``"best"``).
    """
    from matplotlib.lines import Line2D

    if handle is None:
        handle = Line2D([], [], lw=0)
    loc = "best"
    if avoid is not None:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        right = (avoid[0] - x0) > 0.5 * (x1 - x0)
        upper = (avoid[1] - y0) > 0.5 * (y1 - y0)
        loc = f"{'lower' if upper else 'upper'} {'left' if right else 'right'}"
    ax.legend(
        [handle],
        [text],
        loc=loc,
        handlelength=1.0 if handle.get_label() == "Q_peak" else 0.0,
        fontsize=8,
        framealpha=0.85,
    )


# ---------------------------------------------------------------------------------- dynamics
LIMIT_COLOR = "tab:red"
"""Colour of the feasibility limits in ``dynamics.png``."""
FOOT_COLORS = ("tab:purple", "tab:olive", "tab:cyan", "tab:brown")


def dynamics_figure(result) -> Figure:
    """ZMP margin, friction, normal force and effort over time, per plan (``dynamics.png``)."""
    curves = [c for c in _curves(result) if c.plan.dynamics is not None]
    fig = Figure(figsize=(5.6 * len(curves) + 0.6, 9.0), layout="constrained")
    axes = fig.subplots(4, len(curves), sharex=True, sharey="row", squeeze=False)
    for col, curve in enumerate(curves):
        _dynamics_column([row[col] for row in axes], curve, result)
        if col:
            for ax in axes[:, col]:
                ax.set_ylabel("")
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    fig.suptitle(f"{result.name}: could a robot perform the plan? (limits in red)")
    return fig


def _shade_infeasible(ax, t: np.ndarray, feasible: np.ndarray | None) -> None:
    """Grey spans over the samples where no contact split in the cones exists."""
    if feasible is None or feasible.all():
        return
    half = 0.5 * (t[1] - t[0]) if len(t) > 1 else 0.005
    bad = ~np.asarray(feasible)
    start = None
    for k in range(len(t) + 1):
        if k < len(t) and bad[k]:
            start = k if start is None else start
        elif start is not None:
            ax.axvspan(t[start] - half, t[k - 1] + half, color="0.85", lw=0, zorder=0)
            start = None


def _dynamics_column(axes, curve: _Curve, result) -> None:
    dyn = curve.plan.dynamics
    m = curve.plan.metrics
    t = _time(curve.plan)
    duration = _duration(result)
    margin_ax, friction_ax, normal_ax, effort_ax = axes
    margin_ax.set_title(curve.label, color=curve.color)
    for ax in axes:
        _shade_infeasible(ax, t, dyn.contact_feasible)
        if t[-1] > duration + 1e-9:
            ax.axvline(duration, color="0.4", lw=0.8, ls=":")
    # ZMP margin
    if dyn.zmp_margin is not None:
        margin_ax.plot(t, 1000 * dyn.zmp_margin, color=curve.color, lw=1.5, label="ZMP margin")
        margin_ax.axhline(0, color=LIMIT_COLOR, lw=1.0, ls="--", label="support boundary")
        verdict = "feasible" if m["dynamically_feasible"] else ", ".join(m["dynamic_violations"])
        _note(margin_ax, f"min {_mm(m['zmp_min_margin_m'])}: {verdict}")
    else:
        _note(margin_ax, "no support: no ZMP")
    margin_ax.set_ylabel("ZMP margin [mm]\n(< 0: the feet tip)")
    # friction
    if dyn.friction_ratio is not None:
        friction_ax.plot(t, dyn.friction_ratio, color="black", lw=1.5, label="total reaction")
        for (name, ratio), color in zip(dyn.feet_friction_ratio.items(), FOOT_COLORS, strict=False):
            if len(dyn.feet_friction_ratio) > 1:
                friction_ax.plot(t, ratio, color=color, lw=0.9, label=name)
        friction_ax.axhline(dyn.friction, color=LIMIT_COLOR, lw=1.0, ls="--", label="mu")
        friction_ax.legend(loc="upper left", fontsize=7, framealpha=0.85)
    friction_ax.set_ylabel("|F_t| / F_n")
    # normal force
    if dyn.normal_force is not None:
        normal_ax.plot(t, dyn.normal_force, color="black", lw=1.5, label="total F_z")
        for (name, force), color in zip(dyn.feet_normal_force.items(), FOOT_COLORS, strict=False):
            if len(dyn.feet_normal_force) > 1:
                normal_ax.plot(t, force, color=color, lw=0.9, label=name)
        weight = result.scenario.robot.total_mass() * 9.81
        normal_ax.axhline(weight, color="0.4", lw=0.8, ls=":", label="weight")
        normal_ax.axhline(0, color=LIMIT_COLOR, lw=1.0, ls="--")
        normal_ax.legend(loc="lower left", fontsize=7, framealpha=0.85)
    normal_ax.set_ylabel("normal force [N]")
    # effort
    if dyn.effort_ratio is not None:
        peaks = dyn.effort_ratio.max(axis=0)
        top = np.argsort(peaks)[::-1][:3]
        effort_ax.plot(t, dyn.effort_ratio.max(axis=1), color="black", lw=1.5, label="largest")
        for i, color in zip(top, _joint_colors(len(top)), strict=True):
            effort_ax.plot(
                t, dyn.effort_ratio[:, i], color=color, lw=0.9, label=dyn.effort_names[i]
            )
        effort_ax.axhline(1.0, color=LIMIT_COLOR, lw=1.0, ls="--", label="effort limit")
        effort_ax.legend(loc="upper left", fontsize=7, framealpha=0.85)
    else:
        _note(effort_ax, "no effort limits in the URDF")
    effort_ax.set_ylabel("|tau| / tau_max")


# ---------------------------------------------------------------------------------- joints
def _joint_angles(robot, qs: np.ndarray) -> list[tuple[str, str, np.ndarray]]:
    """(name, unit, values) of each one-dof actuated joint: revolute in [deg], prismatic in [m]."""
    out = []
    model = robot.model
    for j in robot.actuated_joint_ids:
        joint = model.joints[j]
        name = model.names[j]
        kind = joint.shortname()
        if joint.nv != 1:
            continue
        if joint.nq == 1 and kind.startswith("JointModelP"):
            out.append((name, "m", qs[:, joint.idx_q]))
        elif joint.nq == 1:
            out.append((name, "deg", np.degrees(qs[:, joint.idx_q])))
        elif joint.nq == 2:  # unbounded revolute: (cos, sin)
            angle = np.unwrap(np.arctan2(qs[:, joint.idx_q + 1], qs[:, joint.idx_q]))
            out.append((name, "deg", np.degrees(angle)))
    return out


def _min_span(ax, span: float) -> None:
    """Widen the y range to at least ``span`` so that tiny motions look tiny."""
    lo, hi = ax.get_ylim()
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - span / 2, mid + span / 2)


def joints_figure(result) -> Figure:
    """Joint angles against time, default (blue) and adapted (red) Cvec (``joints.png``)."""
    robot = result.scenario.robot
    curves = _curves(result)
    series = [_joint_angles(robot, c.plan.trajectory.q) for c in curves]
    count = len(series[0])
    spread = [max(np.ptp(s[i][2]) for s in series) for i in range(count)]
    moving = [i for i in range(count) if spread[i] >= MIN_PANEL_SPAN[series[0][i][1]]]
    ranked = sorted(moving, key=lambda i: -spread[i])[:MAX_JOINT_PANELS]
    order = sorted(ranked) or list(range(min(count, 1)))
    ncols = min(4 if len(order) <= 8 else 6, max(len(order), 1))
    nrows = max(1, math.ceil(len(order) / ncols))
    width, height = 3.0 * ncols + 0.4, 2.3 * nrows + 1.0
    # fixed margins [in]: constrained layout costs seconds with 30 panels
    fig = Figure(figsize=(width, height))
    grid = {
        "left": 0.75 / width,
        "right": 1 - 0.15 / width,
        "bottom": 0.75 / height,
        "top": 1 - 0.6 / height,
        "wspace": 0.45,
        "hspace": 0.5,
    }
    axes = fig.subplots(nrows, ncols, sharex=True, squeeze=False, gridspec_kw=grid).ravel()
    duration = _duration(result)
    for ax, i in zip(axes, order, strict=False):
        for curve, s in zip(curves, series, strict=True):
            name, unit, values = s[i]
            ax.plot(_time(curve.plan), values, color=curve.color, lw=1.5, label=curve.label)
        ax.set_title(name)
        ax.yaxis.set_major_locator(MaxNLocator(4))  # fewer ticks: each is an artist to draw
        ax.set_ylabel(f"angle [{unit}]" if unit == "deg" else f"position [{unit}]")
        ax.axvline(duration, color="0.5", lw=0.6, ls=":")
        _min_span(ax, MIN_ANGLE_SPAN_DEG if unit == "deg" else MIN_POSITION_SPAN_M)
    for ax in axes[len(order) :]:
        ax.set_visible(False)
    for ax in axes[max(0, len(order) - ncols) : len(order)]:
        ax.set_xlabel("time t [s]")
        ax.tick_params(labelbottom=True)
    handles, labels = axes[0].get_legend_handles_labels()
    if len(order) < len(axes):
        spare = axes[len(order)]
        spare.set_visible(True)
        spare.axis("off")
        spare.legend(handles, labels, loc="center", frameon=False, fontsize=9)
    else:
        fig.legend(handles, labels, loc="lower center", ncol=len(curves), frameon=False)
    shown = ""
    if len(order) < count:
        rest = [i for i in range(count) if i not in order]
        i_still = max(rest, key=lambda i: spread[i])
        unit = series[0][i_still][1]
        shown = (
            f" ({len(order)} of {count} that move most; the others move "
            f"{spread[i_still]:.2g} {unit} or less)"
        )
    fig.suptitle(f"{result.name}: joint angles{shown}")
    return fig


# ---------------------------------------------------------------------------------- speed
def minimum_jerk_speed(t: np.ndarray, distance: float, duration: float) -> np.ndarray:
    """Speed of a minimum-jerk point-to-point motion [m/s] (zero outside ``[0, T]``).

    Args:
        t: Time since the Go signal [s].
        distance: Distance covered [m].
        duration: Movement time T [s].
    """
    s = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return distance / duration * 30.0 * s**2 * (1.0 - s) ** 2


def speed_figure(result) -> Figure:
    """Hand speed against the minimum-jerk bell, and the path deviation (``speed.png``)."""
    from .metrics import segment_distance

    if result.scenario.per_effector:
        return _effectors_speed_figure(result)
    curves = _curves(result)
    duration = _duration(result)
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    ax, ax_dev = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    tr0 = curves[0].plan.trajectory
    distance = float(np.linalg.norm(np.asarray(tr0.goal) - np.asarray(tr0.start)))
    for curve in curves:
        tr = curve.plan.trajectory
        t = _time(curve.plan)
        lw = 3.0 if curve.color == DEFAULT_COLOR and len(curves) > 1 else 1.6
        ax.plot(t, tr.hand_speed(), color=curve.color, lw=lw, label=f"hand speed, {curve.label}")
        dev = segment_distance(tr.p_ee, tr.start, tr.goal)
        ax_dev.plot(t, 1000 * dev, color=curve.color, lw=1.5, label=curve.label)
    fine = np.linspace(0.0, float(_time(curves[0].plan)[-1]), 400)
    peak = PEAK_SPEED_FACTOR * distance / duration
    ax.plot(
        fine,
        minimum_jerk_speed(fine, distance, duration),
        "--",
        color="black",
        lw=1.2,
        label=f"minimum-jerk bell: peak 1.875 d/T = {peak:.3f} m/s at T/2",
    )
    ax.plot(duration / 2, peak, "o", mfc="white", mec="black", ms=6)
    ax.set_ylabel("hand speed [m/s]")
    ax.set_ylim(0, 1.25 * max(peak, ax.get_ylim()[1] / 1.05))
    ax.legend(loc="upper left")
    ax.set_title(f"{result.name}: hand speed, d = {distance:.3f} m in T = {duration:g} s")
    ax_dev.set_ylabel("distance from the\nstraight path [mm]")
    ax_dev.set_xlabel("time t [s]")
    ax_dev.set_ylim(bottom=0)
    ax_dev.legend(loc="upper left")
    return fig


def _effectors_speed_figure(result) -> Figure:
    """``speed.png`` with several effectors or a sequence.

    Each effector's speed against its moving target's (one minimum-jerk bell per segment; grey
    lines at the segment boundaries), and its distance from its segment's straight line.
    """
    from .metrics import path_deviation
    from .simulate import path_speed

    curves = _curves(result)
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    ax, ax_dev = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    styles = ("-", "-.", ":", (0, (5, 1)))
    for curve in curves:
        tr = curve.plan.trajectory
        t = _time(curve.plan)
        for k, path in enumerate(tr.effectors):
            style = styles[k % len(styles)]
            label = f"{path.frame}, {curve.label}"
            ax.plot(t, path_speed(path.p, tr.t), style, color=curve.color, lw=1.6, label=label)
            dev = path_deviation(path, tr.t)
            ax_dev.plot(t, 1000 * dev, style, color=curve.color, lw=1.5, label=label)
    tr0 = curves[0].plan.trajectory
    for k, path in enumerate(tr0.effectors):
        ax.plot(
            _time(curves[0].plan),
            path_speed(path.p_target, tr0.t),
            "--",
            color="black",
            lw=1.0,
            label="moving targets (minimum-jerk bells)" if k == 0 else None,
        )
        for end in path.target.ends[:-1]:
            ax.axvline(end - float(tr0.t[0]), color="0.6", lw=0.8)
    ax.set_ylabel("speed [m/s]")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper right")
    ax.set_title(f"{result.name}: effector speeds against their moving targets")
    ax_dev.set_ylabel("distance from the\nsegment's line [mm]")
    ax_dev.set_xlabel("time t [s]")
    ax_dev.set_ylim(bottom=0)
    return fig


# ---------------------------------------------------------------------------------- adaptation
def _cvec_axes(ax, groups: Sequence[str]) -> None:
    ax.set_yscale("log")
    ax.set_xticks(range(len(groups)))
    rotate = len(groups) > 8 or max((len(g) for g in groups), default=0) > 10
    ax.set_xticklabels(groups, rotation=90 if rotate else 0)
    ax.set_ylabel("Cvec (largest = 1), log scale")
    ax.set_xlabel("adapted joint or group")


def _nm(value: float) -> str:
    """A torque [N m] as the command line prints it (one decimal)."""
    return f"{value:.1f}"


def cvec_figure(result) -> Figure:
    """Cvec before (blue) and after (red) adaptation (``cvec.png``).

    The joints (or groups) are categories: markers only, no line between neighbours.
    """
    ad = result.adaptation
    groups = list(ad.groups) or [str(i) for i in range(len(ad.initial.cvec))]
    before = np.asarray(ad.initial.cvec, dtype=float)
    after = np.asarray(ad.adapted.cvec, dtype=float)
    fig = Figure(figsize=(max(6.0, 0.55 * len(groups) + 2.5), 4.6), layout="constrained")
    ax = fig.subplots()
    x = np.arange(len(groups))
    uniform = bool(np.allclose(before, before[0]))
    ax.plot(
        x,
        before,
        "o",
        ls="none",
        color=DEFAULT_COLOR,
        ms=8,
        label="before (uniform)" if uniform else "before (the config's Cvec)",
    )
    ax.plot(
        x,
        after,
        "s",
        ls="none",
        color=ADAPTED_COLOR,
        ms=8,
        label=_adapted_label(ad),
    )
    if len(groups) <= 12:
        for xi, value in zip(x, after, strict=True):
            ax.annotate(
                f"{value:.2g}",
                (xi, value),
                textcoords="offset points",
                xytext=(0, -14 if value < 0.999 else 8),
                ha="center",
                fontsize=7.5,
                color=ADAPTED_COLOR,
            )
    _cvec_axes(ax, groups)
    low = min(float(np.min(after)), float(np.min(before)))
    ax.set_ylim(low / 4, 2.5)
    ax.legend(loc="lower right")
    before_nm = (result.initial or result.plan).torques.q_peak  # the plans the CLI reports
    ax.set_title(
        f"{result.name}: compliance Cvec, Q_peak {_nm(before_nm)} -> "
        f"{_nm(result.plan.torques.q_peak)} N m"
    )
    return fig


def _adapted_label(ad) -> str:
    """``after adaptation`` with the step the run reports, as the command line counts them."""
    steps = len(ad.history) - 1
    best = ad.adapted.step
    if best == steps:
        return f"after {steps} adaptation steps"
    return f"after adaptation (the best of {steps} steps: step {best})"


def qpeak_figure(result) -> Figure:
    """Q_peak and the final error of each accepted adaptation step (``qpeak.png``).

    The legends sit beside the panels, where they hide no step.
    """
    ad = result.adaptation
    steps = np.array([h.step for h in ad.history])
    q = np.array([h.q_peak for h in ad.history])
    err = np.array([h.final_error for h in ad.history])
    fig = Figure(figsize=(8.6, 5.6), layout="constrained")
    ax, ax_err = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    ax.plot(steps, q, "-o", color="black", ms=5, label="Q_peak of the accepted step")
    best = ad.adapted
    ax.plot(
        best.step,
        best.q_peak,
        "*",
        ls="none",
        color=ADAPTED_COLOR,
        ms=15,
        label=f"adapted (step {best.step}): {_nm(best.q_peak)} N m, -{100 * ad.reduction:.0f} %",
        zorder=5,
    )
    ax.plot(
        steps[0],
        q[0],
        "o",
        ls="none",
        color=DEFAULT_COLOR,
        ms=9,
        label=f"uniform Cvec: {_nm(q[0])} N m",
        zorder=4,
    )
    ax.set_ylabel("Q_peak [N m]")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(f"{result.name}: compliance adaptation ({ad.stop_reason})")
    ax_err.plot(steps, 1000 * err, "-o", color="0.3", ms=4, label="final error")
    tol = result.scenario.tolerance
    ax_err.axhline(1000 * tol, color=ADAPTED_COLOR, ls="--", lw=1, label="reach tolerance")
    ax_err.set_ylabel("final error [mm]")
    ax_err.set_xlabel("adaptation step")
    ax_err.set_ylim(bottom=0, top=max(1000 * tol * 1.3, 1000 * float(np.max(err)) * 1.1))
    ax_err.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax_err.xaxis.get_major_locator().set_params(integer=True)
    return fig


# ---------------------------------------------------------------------------------- suites
def suite_posture_figure(variants: dict) -> Figure:
    """Postures of every variant: one row each, default and adapted Cvec (``postures.png``)."""
    names = list(variants)
    first = variants[names[0]]
    ncols = max(len(_curves(r)) for r in variants.values())
    planar = _is_planar(first.scenario.robot)
    if not planar:
        fig = Figure(figsize=(14, 4.4 * len(names) + 0.7), layout="constrained")
        axes = fig.subplots(len(names), 3, squeeze=False)
        for row, name in zip(axes, names, strict=True):
            r = variants[name]
            _tree_panels(row, r, _curves(r)[-1])
            row[0].set_ylabel(f"{name}\n{_axis_label(2)}")
        _shared_legend(fig, axes, ncol=5)
        fig.suptitle("postures of each variant (final plan)")
        return fig
    (x0, x1), (y0, y1) = _planar_bounds([(r, c) for r in variants.values() for c in _curves(r)])
    width = float(np.clip(4.6 * (x1 - x0) / (y1 - y0), 2.5, 7.0))
    fig = Figure(figsize=(width * ncols + 1.0, 5.0 * len(names) + 0.8), layout="constrained")
    axes = fig.subplots(len(names), ncols, sharex=True, sharey=True, squeeze=False)
    for row, name in zip(axes, names, strict=True):
        r = variants[name]
        curves = _curves(r)
        for ax, curve in zip(row, curves, strict=False):
            _planar_panel(ax, r, curve, title=f"{name}: {curve.label}")
        for ax in row[len(curves) :]:
            ax.set_visible(False)
    axes[0][0].set_xlim(x0, x1)
    axes[0][0].set_ylim(y0, y1)
    _shared_legend(fig, axes, ncol=4)
    fig.suptitle("postures of each variant")
    return fig


def suite_torques_figure(variants: dict) -> Figure:
    """Joint torques of every variant, default and adapted Cvec (``torques.png``).

    One colour per joint in every row (:func:`_torque_colors`), so that the one legend holds for
    all rows.
    """
    names = list(variants)
    ncols = max(len(_curves(r)) for r in variants.values())
    fig = Figure(figsize=(5.0 * ncols + 2.2, 3.2 * len(names) + 0.8), layout="constrained")
    axes = fig.subplots(len(names), ncols, sharex=True, sharey=True, squeeze=False)
    colors = _torque_colors([_curves(variants[name]) for name in names])
    notes = []
    for row, name in zip(axes, names, strict=True):
        r = variants[name]
        curves = _curves(r)
        notes += _torque_columns([row], curves, _duration(r), colors, dynamic=False)
        for ax, curve in zip(row, curves, strict=False):
            ax.set_title(f"{name}: {curve.label}", color=curve.color)
        for ax in row[len(curves) :]:
            ax.set_visible(False)
    _place_notes(notes)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    _outside_legend(fig, axes)
    fig.suptitle("joint torques of each variant")
    return fig


def suite_cvec_figure(variants: dict) -> Figure:
    """Adapted Cvec of every variant (``cvec.png``)."""
    import matplotlib

    adapted = {n: r for n, r in variants.items() if r.adaptation is not None}
    groups = next(iter(adapted.values())).adaptation.groups
    fig = Figure(figsize=(max(6.5, 0.6 * len(groups) + 3.0), 4.8), layout="constrained")
    ax = fig.subplots()
    x = np.arange(len(groups))
    ax.plot(x, np.ones(len(groups)), "-o", color=DEFAULT_COLOR, ms=8, lw=0.8, label="uniform")
    cmap = matplotlib.colormaps["autumn"]
    markers = "sD^v<>ph"
    lows = [1.0]
    for k, (name, r) in enumerate(adapted.items()):
        ad = r.adaptation
        shade = cmap(0.75 * k / max(1, len(adapted) - 1))
        color = ADAPTED_COLOR if len(adapted) == 1 else shade
        after = np.asarray(ad.adapted.cvec, dtype=float)
        lows.append(float(after.min()))
        ax.plot(
            x + 0.08 * (k - (len(adapted) - 1) / 2),
            after,
            "-" + markers[k % len(markers)],
            color=color,
            mec="0.2",
            ms=7,
            lw=0.9,
            label=f"{name}: adapted (-{100 * ad.reduction:.0f} % Q_peak)",
        )
    _cvec_axes(ax, list(groups))
    ax.set_ylim(min(lows) / 4, 2.5)
    ax.legend(loc="lower right")
    ax.set_title("compliance Cvec before (blue) and after adaptation, per variant")
    return fig


def suite_qpeak_figure(variants: dict) -> Figure:
    """Q_peak before / after per variant, and the static / dynamic parts (``qpeak.png``).

    Without any adaptation in the suite: one bar per variant (its plan), titled so.
    """
    names = list(variants)
    adapted = any(variants[n].initial is not None for n in names)
    fig = Figure(figsize=(max(8.0, 2.4 * len(names) + 3.0), 4.6), layout="constrained")
    ax, ax_parts = fig.subplots(1, 2)
    x = np.arange(len(names))
    kinds = [("plan", DEFAULT_COLOR, lambda r: r.plan)]
    if adapted:
        kinds = [
            ("default Cvec", DEFAULT_COLOR, lambda r: r.initial or r.plan),
            ("adapted Cvec", ADAPTED_COLOR, lambda r: r.plan if r.initial else None),
        ]
    width = 0.38 if adapted else 0.6
    for k, (label, color, pick) in enumerate(kinds):
        offset = (k - 0.5) * width if adapted else 0.0
        values = [pick(variants[n]) for n in names]
        heights = [np.nan if p is None else p.torques.q_peak for p in values]
        bars = ax.bar(x + offset, heights, width, color=color, label=label if adapted else None)
        if k == 0:
            ax.bar_label(bars, fmt="%.1f", fontsize=7.5, padding=2)
        else:
            before = [(variants[n].initial or variants[n].plan).torques.q_peak for n in names]
            texts = [
                "" if np.isnan(hv) else f"{hv:.1f}\n({100 * (hv / b - 1):+.0f} %)"
                for hv, b in zip(heights, before, strict=True)
            ]
            ax.bar_label(bars, labels=texts, fontsize=7.5, padding=2)
        shown = [(xi, p) for xi, p in zip(x + offset, values, strict=True) if p is not None]
        xs = [xi for xi, _ in shown]
        static = [np.abs(p.torques.tau_static).max() for _, p in shown]
        dynamic = [np.abs(p.torques.tau - p.torques.tau_static).max() for _, p in shown]
        suffix = f", {label}" if adapted else ""
        ax_parts.plot(xs, static, "o", ls="none", color=color, ms=8, label=f"static{suffix}")
        ax_parts.plot(
            xs,
            dynamic,
            "^",
            ls="none",
            color=color,
            mfc="white",
            mew=1.5,
            ms=8,
            label=f"dynamic{suffix}",
        )
    for a in (ax, ax_parts):
        a.set_xticks(x)
        a.set_xticklabels(names)
        a.set_ylim(bottom=0)
        a.set_xlabel("variant")
    ax.set_ylabel("Q_peak [N m]")
    ax.set_title("Q_peak before and after adaptation" if adapted else "Q_peak of each variant")
    if adapted:
        ax.legend(loc="upper left")
    ax_parts.set_ylabel("peak |g(q)| and peak |Q - g(q)| [N m]")
    ax_parts.set_title("static (gravity) and dynamic parts")
    ax_parts.legend(loc="upper left", fontsize=7)
    ymax = ax.get_ylim()[1]
    ax.set_ylim(0, ymax * 1.12)
    return fig


VARIANT_COLORS = ("tab:purple", "tab:orange", "tab:green", "tab:brown", "tab:pink", "tab:olive")
"""Colours of the variants of a suite in the speed comparison."""


def suite_speed_figure(variants: dict) -> Figure:
    """Hand speed and distance from the straight path of every variant (``speed.png``)."""
    from .metrics import segment_distance

    fig = Figure(figsize=(8.5, 6.8), layout="constrained")
    ax, ax_dev = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    for k, (name, r) in enumerate(variants.items()):
        color = VARIANT_COLORS[k % len(VARIANT_COLORS)]
        duration = _duration(r)
        for curve in _curves(r):
            tr = curve.plan.trajectory
            t = _time(curve.plan)
            adapted = curve.color == ADAPTED_COLOR
            style = "--" if adapted else "-"
            label = f"{name}, {'adapted' if adapted else 'default'} Cvec"
            ax.plot(t, tr.hand_speed(), style, color=color, lw=1.6, label=label)
            dev = 1000 * segment_distance(tr.p_ee, tr.start, tr.goal)
            ax_dev.plot(
                t, dev, style, color=color, lw=1.4, label=f"{label}: max {dev.max():.2f} mm"
            )
        tr = _curves(r)[0].plan.trajectory
        distance = float(np.linalg.norm(np.asarray(tr.goal) - np.asarray(tr.start)))
        fine = np.linspace(0.0, float(_time(_curves(r)[0].plan)[-1]), 400)
        ax.plot(
            fine,
            minimum_jerk_speed(fine, distance, duration),
            ":",
            color="black",
            lw=1.0,
            label="minimum-jerk bell" if k == 0 else None,
        )
    ax.set_ylabel("hand speed [m/s]")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title("hand speed of each variant (dotted: minimum-jerk bell, peak 1.875 d/T at T/2)")
    ax_dev.set_ylabel("distance from the\nstraight path [mm]")
    ax_dev.set_xlabel("time t [s]")
    ax_dev.set_ylim(bottom=0)
    ax_dev.legend(loc="upper left", fontsize=7, ncol=2)
    return fig
