"""``figures/execution.png``: what MuJoCo did with the plan, beside the plan.

Six panels, each with every executed plan (the config's Cvec in blue, the adapted one in red; the
plan thin and solid, the execution thick and dashed): the hand path in the task plane, the hand's
distance from the plan, the joints that strayed most from the plan, the feet's tilt (with the fall
threshold) and slip, and the largest torque as a share of its effort limit. The title states the
outcome of each execution; a cross marks a fall.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .report import foot_slip, foot_tilt_deg, hand_tracking_error

COLORS = {"initial": "tab:blue", "final": "tab:red"}
"""Colour of each execution: the config's Cvec (blue), the reported (adapted) plan (red)."""
MAX_JOINTS = 4
"""Joints drawn in the joint panel (those whose execution strayed most from the plan)."""
MAX_POINTS = 500
"""Samples drawn per line (the 1 ms steps thinned out; the last one is always kept)."""


def _label(result, name: str) -> str:
    if name == "initial":
        return "uniform Cvec" if result.adaptation is not None else "plan"
    return "adapted Cvec" if result.adaptation is not None else "plan"


def outcome(ex, metrics: dict) -> str:
    """One line: fell (when, why) or stayed up, with the hand's final error."""
    if ex.fell:
        why = {"tilt": "a foot tipped", "com": "the CoM dropped", "unstable": "unstable"}[
            ex.fell_because
        ]
        return f"fell at {ex.fell_at:.2f} s ({why})"
    return (
        f"stayed up, hand {1e3 * metrics['hand_final_error_m']:.1f} mm from the goal, "
        f"slip {1e3 * metrics['foot_max_slip_m']:.2f} mm"
    )


def execution_figure(result) -> Figure:
    """The figure of a run's executions (``result.executions``)."""
    robot = result.scenario.robot
    order = [n for n in ("initial", "final") if n in result.executions]
    fig = Figure(figsize=(15.0, 8.6), layout="constrained")
    axes = fig.subplots(2, 3)
    (path_ax, err_ax, joint_ax), (tilt_ax, slip_ax, tau_ax) = axes
    plans = {"initial": result.initial, "final": result.plan}
    task = list(robot.task_axes)
    shown = task if len(task) == 2 else _widest(result, task)
    names = "xyz"
    lines = []
    for name in order:
        ex = _thinned(result.executions[name])
        metrics = result.metrics["execution" if name == "final" else "initial_execution"]
        color, label = COLORS[name], _label(result, name)
        lines.append(f"{label}: {outcome(ex, metrics)}")
        tag = f"{label}: " if len(order) > 1 else ""
        t = ex.t
        path_ax.plot(*ex.p_ee_plan[:, shown].T, color=color, lw=1.0, label=f"{tag}plan")
        path_ax.plot(*ex.p_ee[:, shown].T, color=color, lw=2.2, ls="--", label=f"{tag}MuJoCo")
        goal = plans[name].trajectory.goal
        path_ax.plot(*[goal[task.index(a)] for a in shown], "k*", ms=10)
        err_ax.plot(t, 1e3 * hand_tracking_error(ex), color=color, lw=1.6, label=label)
        for i in _strayed(ex, MAX_JOINTS):
            deg = np.degrees
            joint_ax.plot(t, deg(ex.q_plan[:, i]), color=color, lw=1.0)
            joint_ax.plot(t, deg(ex.q_joint[:, i]), color=color, lw=2.0, ls="--")
            joint_ax.annotate(
                ex.joint_names[i], (t[-1], deg(ex.q_joint[-1, i])), fontsize=7, color=color
            )
        tilt, slip = foot_tilt_deg(ex), foot_slip(ex)
        for f, foot in enumerate(ex.foot_names):
            style = "-" if f == 0 else ":"
            tilt_ax.plot(t, tilt[:, f], color=color, ls=style, lw=1.6, label=f"{tag}{foot}")
            slip_ax.plot(t, 1e3 * slip[:, f], color=color, ls=style, lw=1.6)
        finite = np.isfinite(ex.effort)
        if np.any(finite):
            ratio = np.abs(ex.tau[:, finite]) / ex.effort[finite]
            tau_ax.plot(t, ratio.max(axis=1), color=color, lw=1.6, label=label)
        for ax in (err_ax, tilt_ax, slip_ax):
            ax.axvline(ex.plan_end, color="0.6", lw=0.8, ls=":")
        if ex.fell:
            tilt_ax.plot(ex.fell_at, tilt[-1].max(), "x", color=color, ms=10, mew=2.5)
            path_ax.plot(*ex.p_ee[-1, shown], "x", color=color, ms=10, mew=2.5)
    threshold = result.scenario.config.spec.execution.fall_tilt_deg
    tilt_ax.axhline(threshold, color="k", lw=0.8, ls="--", label=f"fall: {threshold:g} deg")
    tau_ax.axhline(1.0, color="k", lw=0.8, ls="--", label="effort limit")
    path_ax.set_xlabel(f"{names[shown[0]]} [m]")
    path_ax.set_ylabel(f"{names[shown[1]]} [m]")
    path_ax.set_aspect("equal", adjustable="datalim")
    path_ax.set_title("hand path (star: goal)")
    path_ax.legend(fontsize=7)
    err_ax.set(title="hand: MuJoCo vs plan", xlabel="t [s]", ylabel="distance [mm]")
    joint_ax.set(
        title="joints that strayed most (plan solid, MuJoCo dashed)",
        xlabel="t [s]",
        ylabel="angle [deg]",
    )
    tilt_ax.set(title="foot tilt", xlabel="t [s]", ylabel="[deg]")
    tilt_ax.legend(fontsize=7)
    slip_ax.set(title="foot slip (sole centroid, horizontal)", xlabel="t [s]", ylabel="[mm]")
    tau_ax.set(title="largest |torque| / effort limit", xlabel="t [s]", ylabel="ratio")
    tau_ax.legend(fontsize=7)
    err_ax.legend(fontsize=7)
    fig.suptitle(f"{result.name}: executed in MuJoCo (free feet)\n" + "\n".join(lines))
    return fig


def _thinned(ex):
    """The execution's arrays at most :data:`MAX_POINTS` samples long (for drawing)."""
    from dataclasses import fields, replace

    n = len(ex.t)
    if n <= MAX_POINTS:
        return ex
    keep = np.unique(np.append(np.linspace(0, n - 1, MAX_POINTS).astype(int), n - 1))
    arrays = {
        f.name: getattr(ex, f.name)[keep]
        for f in fields(ex)
        if isinstance(getattr(ex, f.name), np.ndarray) and getattr(ex, f.name).shape[:1] == (n,)
    }
    return replace(ex, **arrays)


def _widest(result, task: list[int]) -> list[int]:
    """The two task axes along which the planned hand moves most."""
    p = result.plan.trajectory.p_ee
    spread = np.ptp(p, axis=0)
    best = sorted(np.argsort(spread)[-2:])
    return [task[i] for i in best]


def _strayed(ex, n: int) -> list[int]:
    """Indices of the ``n`` joints with the largest executed-vs-planned deviation."""
    dev = np.abs(ex.q_joint - ex.q_plan).max(axis=0)
    return [int(i) for i in np.argsort(dev)[::-1][:n]]
