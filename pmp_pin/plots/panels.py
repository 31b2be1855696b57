"""Panels that the figures of one run and of a suite both draw.

Stick figures over the support, hand and target paths, torque columns with one colour per joint,
notes and legends.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from matplotlib.figure import Figure

from ..skeleton import Skeleton
from .style import (
    AXIS_NAMES,
    COM_COLOR,
    CONFIGURED_POSTURE_COLOR,
    FINAL_POSTURE_COLOR,
    HAND_COLOR,
    INITIAL_POSTURE_COLOR,
    MAX_LINES,
    MIN_DRAWN_RELAX_DEG,
    OBSTACLE_COLOR,
    OTHER_HAND_COLOR,
    SUPPORT_COLOR,
    TARGET_COLOR,
    TARGET_MARK_DT,
    _axis_label,
    _Curve,
    _mm,
    _time,
)


def _ground_height(robot, scenario, q0: np.ndarray) -> float:
    """Height of the ground [m]: the lowest held foot at the start, else the world origin."""
    if robot.floating_base and scenario.feet:
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q0)
        return float(min(data.oMf[robot.frame_id(f)].translation[2] for f in scenario.feet))
    return 0.0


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
        skel = Skeleton(robot, scenario)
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
    points = np.array(pts)
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    lo, hi = lo - pad, hi + pad
    lo[1] = min(lo[1], -0.12)
    hi[0] += 0.1 * float(np.max(hi - lo))  # room for the summary box at the lower right
    return (float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1]))


def _planar_panel(ax, result, curve: _Curve, *, title: str | None = None, info=True) -> None:
    robot, scenario = result.scenario.robot, result.scenario
    plan = curve.plan
    h, v = robot.task_axes
    skel = Skeleton(robot, scenario)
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
    skel = Skeleton(robot, scenario)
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


def _cvec_axes(ax, groups: Sequence[str]) -> None:
    ax.set_yscale("log")
    ax.set_xticks(range(len(groups)))
    rotate = len(groups) > 8 or max((len(g) for g in groups), default=0) > 10
    ax.set_xticklabels(groups, rotation=90 if rotate else 0)
    ax.set_ylabel("Cvec (largest = 1), log scale")
    ax.set_xlabel("adapted joint or group")
