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

The modules: :mod:`.single` (the figures of one run), :mod:`.suite` (the variants side by side),
:mod:`.panels` (what both draw) and :mod:`.style` (colours, limits, saving); the minimum-jerk bell is
:mod:`pmp_pin.moving_target`'s, the stick figure :mod:`pmp_pin.skeleton`'s.
"""

from __future__ import annotations

from pathlib import Path

from ..moving_target import PEAK_SPEED_FACTOR, minimum_jerk_speed
from ..skeleton import Skeleton as _Skeleton  # noqa: F401  (its former name here)
from .panels import _salient  # noqa: F401
from .single import (
    FOOT_COLORS,
    LIMIT_COLOR,
    cvec_figure,
    dynamics_figure,
    joints_figure,
    posture_figure,
    qpeak_figure,
    speed_figure,
    torques_figure,
)
from .style import (
    _STYLE,
    ADAPTED_COLOR,
    AXIS_NAMES,
    COM_COLOR,
    DEFAULT_COLOR,
    DPI,
    MAX_JOINT_PANELS,
    MAX_LINES,
    MIN_PANEL_SPAN,
    _curves,
    _save,
)
from .suite import (
    VARIANT_COLORS,
    suite_cvec_figure,
    suite_posture_figure,
    suite_qpeak_figure,
    suite_speed_figure,
    suite_torques_figure,
)

__all__ = [
    "ADAPTED_COLOR",
    "AXIS_NAMES",
    "COM_COLOR",
    "DEFAULT_COLOR",
    "DPI",
    "FOOT_COLORS",
    "LIMIT_COLOR",
    "MAX_JOINT_PANELS",
    "MAX_LINES",
    "MIN_PANEL_SPAN",
    "PEAK_SPEED_FACTOR",
    "VARIANT_COLORS",
    "cvec_figure",
    "dynamics_figure",
    "joints_figure",
    "minimum_jerk_speed",
    "posture_figure",
    "qpeak_figure",
    "speed_figure",
    "suite_cvec_figure",
    "suite_posture_figure",
    "suite_qpeak_figure",
    "suite_speed_figure",
    "suite_torques_figure",
    "torques_figure",
    "write_figures",
    "write_suite_figures",
]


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
            from ..execution.figure import execution_figure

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
