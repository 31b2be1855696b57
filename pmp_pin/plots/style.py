"""What every figure shares: colours, limits, the rc style, saving, the plans a run draws.

:class:`_Curve` is one plan with its label and colour; :func:`_curves` the plans of a run (the
config's Cvec, then the adapted one).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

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


DPI = 110


AXIS_NAMES = ("x", "y", "z")


_STYLE: dict[Any, Any] = {  # matplotlib's rc keys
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
    plan: Any  # a pmp_pin.runner.Plan (not imported: the figures import no engine)


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=DPI, metadata={"Software": None})
    return path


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


def _mm(value) -> str:
    return "-" if value is None else f"{1000 * value:.3g} mm"


def _nm(value: float) -> str:
    """A torque [N m] as the command line prints it (one decimal)."""
    return f"{value:.1f}"
