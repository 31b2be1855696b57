"""The figures of one run.

``posture.png``, ``torques.png``, ``joints.png``, ``speed.png``, ``dynamics.png``, ``cvec.png`` and
``qpeak.png`` (see :mod:`pmp_pin.plots`).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ..model import joint_config_series
from ..moving_target import PEAK_SPEED_FACTOR, minimum_jerk_speed
from .panels import (
    _cvec_axes,
    _joint_colors,
    _note,
    _outside_legend,
    _place_notes,
    _planar_bounds,
    _planar_panel,
    _shared_legend,
    _torque_colors,
    _torque_columns,
    _tree_panels,
)
from .style import (
    ADAPTED_COLOR,
    DEFAULT_COLOR,
    MAX_JOINT_PANELS,
    MIN_ANGLE_SPAN_DEG,
    MIN_PANEL_SPAN,
    MIN_POSITION_SPAN_M,
    _Curve,
    _curves,
    _duration,
    _is_planar,
    _mm,
    _nm,
    _time,
)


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


def _joint_angles(robot, qs: np.ndarray) -> list[tuple[str, str, np.ndarray]]:
    """(name, unit, values) of each one-dof actuated joint: revolute in [deg], prismatic in [m]."""
    out = []
    for j in robot.actuated_joint_ids:
        series = joint_config_series(robot.model.joints[j], qs)
        if series is not None:
            out.append((robot.model.names[j], *series))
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


def speed_figure(result) -> Figure:
    """Hand speed against the minimum-jerk bell, and the path deviation (``speed.png``)."""
    from ..metrics import segment_distance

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
        label=f"minimum-jerk bell: peak {PEAK_SPEED_FACTOR:g} d/T = {peak:.3f} m/s at T/2",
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
    from ..metrics import path_deviation
    from ..simulate import path_speed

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
