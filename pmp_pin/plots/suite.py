"""The figures comparing the variants of a suite.

``postures.png``, ``torques.png``, ``cvec.png``, ``qpeak.png`` and ``speed.png`` (see
:func:`pmp_pin.plots.write_suite_figures`).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..moving_target import PEAK_SPEED_FACTOR, minimum_jerk_speed
from .panels import (
    _cvec_axes,
    _outside_legend,
    _place_notes,
    _planar_bounds,
    _planar_panel,
    _shared_legend,
    _torque_colors,
    _torque_columns,
    _tree_panels,
)
from .style import ADAPTED_COLOR, DEFAULT_COLOR, _axis_label, _curves, _duration, _is_planar, _time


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
    from ..metrics import segment_distance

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
    ax.set_title(
        "hand speed of each variant (dotted: minimum-jerk bell, "
        f"peak {PEAK_SPEED_FACTOR:g} d/T at T/2)"
    )
    ax_dev.set_ylabel("distance from the\nstraight path [mm]")
    ax_dev.set_xlabel("time t [s]")
    ax_dev.set_ylim(bottom=0)
    ax_dev.legend(loc="upper left", fontsize=7, ncol=2)
    return fig
