"""Reach metrics of a planned motion, with the names of the run contract.

``final_error_m``
    Distance of the end-effector to the target at the end [m] (along the task axes).
``path_max_deviation_m``
    Largest distance of the end-effector from the straight start-target segment [m].
``com_min_margin_m``
    Smallest signed distance of the CoM's ground projection to the support boundary [m]
    (negative = outside); None without a support.
``rom_min_margin_rad``
    Smallest distance of an actuated joint to its nearer limit [rad] (negative = beyond).
``foot_max_drift_m``
    Largest distance of a held foot frame from its anchor [m] (floating base); None otherwise.
``reached``
    ``final_error_m <= tolerance`` (default 1 mm).

With ``task.effectors`` or a ``sequence`` (:func:`effector_metrics`) each effector gets these
metrics under ``effectors.<frame>`` (and a sequence's segments under ``segments``), and the
top-level ones become the worst over the effectors (:func:`worst_over_effectors`).
"""

from __future__ import annotations

import numpy as np

from .checks import number
from .errors import ModelError, TaskError
from .limits import JointRanges
from .moving_target import PEAK_SPEED_FACTOR
from .simulate import EffectorPath, Trajectory, path_speed

REACH_TOLERANCE = 1.0e-3
"""[m] a reach is ``reached`` when the final error is at most this."""


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point (N, k) to the segment from ``a`` to ``b`` [m]."""
    ab = b - a
    denom = float(ab @ ab)
    if denom == 0.0:
        return np.linalg.norm(points - a, axis=1)
    s = np.clip((points - a) @ ab / denom, 0.0, 1.0)
    return np.linalg.norm(points - (a + s[:, None] * ab), axis=1)


def joint_travel(robot, traj: Trajectory) -> dict[str, float]:
    """Change of each actuated one-dof joint from the first to the last sample [deg or m]."""
    import pinocchio as pin

    dq = pin.difference(robot.model, traj.q[0], traj.q[-1])
    out = {}
    for j in robot.actuated_joint_ids:
        joint = robot.model.joints[j]
        if joint.nv == 1:
            value = dq[joint.idx_v]
            prismatic = "Prismatic" in joint.shortname()
            out[robot.model.names[j]] = float(value if prismatic else np.degrees(value))
    return out


def reach_metrics(
    traj: Trajectory,
    ranges: JointRanges,
    *,
    tolerance: float = REACH_TOLERANCE,
    duration: float | None = None,
) -> dict:
    """Compute the contract's metrics (and a few more) from a trajectory.

    Args:
        traj: The planned motion.
        ranges: Joint ranges of the actuated joints (for the RoM margin).
        tolerance: Reach tolerance [m].
        duration: Movement time T [s] for the speed-profile figures (default: the trajectory's).

    Returns:
        A JSON-ready dict.
    """
    if not isinstance(traj, Trajectory):
        raise TaskError(f"reach_metrics needs a Trajectory (simulate()), got {type(traj).__name__}")
    if not isinstance(ranges, JointRanges):
        raise ModelError(f"ranges must be JointRanges (joint_ranges(robot)), got {ranges!r}")
    tolerance = number("tolerance", tolerance, "m", positive=True, error=TaskError)
    if duration is not None:
        duration = number("duration", duration, "s", positive=True, error=TaskError)
    final_error = float(np.linalg.norm(traj.p_ee[-1] - traj.goal))
    deviation = segment_distance(traj.p_ee, traj.start, traj.goal)
    rom_margin, rom_joint = ranges.min_margin(traj.q)
    speed = traj.hand_speed()
    i_peak = int(np.argmax(speed))
    T = traj.duration if duration is None else duration
    distance = float(np.linalg.norm(traj.goal - traj.start))
    out = {
        "final_error_m": final_error,
        "path_max_deviation_m": float(deviation.max()),
        "com_min_margin_m": None if traj.com_margin is None else float(traj.com_margin.min()),
        "rom_min_margin_rad": None if not np.isfinite(rom_margin) else rom_margin,
        "rom_min_margin_joint": rom_joint,
        "foot_max_drift_m": None if traj.foot_drift is None else float(traj.foot_drift.max()),
        "reached": bool(final_error <= tolerance),
        "reach_tolerance_m": tolerance,
        "distance_m": distance,
        "peak_speed_m_s": float(speed[i_peak]),
        "peak_speed_time_s": float(traj.t[i_peak] - traj.t[0]),
        "peak_speed_expected_m_s": PEAK_SPEED_FACTOR * distance / T if T > 0 else None,
        "max_tracking_lag_m": float(np.linalg.norm(traj.p_ee - traj.p_target, axis=1).max()),
        "com_min_m": [float(x) for x in traj.com.min(axis=0)],
        "com_max_m": [float(x) for x in traj.com.max(axis=0)],
        "steps": int(traj.steps),
        "integrator": traj.integrator.method,
        "dt_s": float(traj.integrator.dt),
        "relaxation": traj.relaxation.as_dict(),
    }
    return out


def _at(t: np.ndarray, p: np.ndarray, time: float) -> np.ndarray:
    """``p`` (N, k) linearly interpolated at ``time`` [s] (clamped to the samples)."""
    return np.array([np.interp(time, t, p[:, j]) for j in range(p.shape[1])])


def segment_windows(path: EffectorPath, t: np.ndarray) -> list[np.ndarray]:
    """Which samples belong to each segment (boolean masks of ``t``).

    Segment ``i`` holds the samples from its Go time ``t_i`` up to the next segment's (the first
    also those before it, the last all those after it: the settle).
    """
    starts = [piece.t0 for piece in path.target.pieces]
    out = []
    for i in range(len(starts)):
        mask = np.ones(len(t), dtype=bool) if i == 0 else t >= starts[i] - 1e-12
        if i + 1 < len(starts):
            mask &= t < starts[i + 1] - 1e-12
        out.append(mask)
    return out


def path_deviation(path: EffectorPath, t: np.ndarray) -> np.ndarray:
    """Distance of each sample from the straight line of its segment [m], shape (N,).

    The first segment's line starts at the effector's start, each next one at the previous
    segment's target; one move: :func:`segment_distance` from the start to the goal.
    """
    pieces = path.target.pieces
    out = np.zeros(len(t))
    for i, mask in enumerate(segment_windows(path, t)):
        a = path.start if i == 0 else pieces[i - 1].goal
        out[mask] = segment_distance(path.p[mask], a, pieces[i].goal)
    return out


def segment_metrics(path: EffectorPath, t: np.ndarray, tolerance: float) -> list[dict]:
    """Per-segment metrics of a sequence (``segments[i]``).

    ``final_error_m`` is the distance to the segment's target at the end of its hold (positions
    interpolated between samples), ``end_speed_m_s`` the effector's speed when the segment's bell
    ends (``t_i + T_i``: ~0, each bell starts and ends at rest); the path deviation and peak speed
    are over the segment's samples (:func:`segment_windows`).
    """
    pieces = path.target.pieces
    speed = path_speed(path.p, t)
    deviation = path_deviation(path, t)
    t0 = float(t[0])
    out = []
    for i, (piece, end, mask) in enumerate(
        zip(pieces, path.target.ends, segment_windows(path, t), strict=True)
    ):
        a = path.start if i == 0 else pieces[i - 1].goal
        error = float(np.linalg.norm(_at(t, path.p, end) - piece.goal))
        distance = float(np.linalg.norm(piece.goal - a))
        out.append(
            {
                "target_m": [float(x) for x in piece.goal],
                "start_time_s": float(piece.t0 - t0),
                "duration_s": float(piece.duration),
                "hold_s": float(end - piece.t0 - piece.duration),
                "final_error_m": error,
                "reached": bool(error <= tolerance),
                "path_max_deviation_m": float(deviation[mask].max()) if mask.any() else 0.0,
                "distance_m": distance,
                "peak_speed_m_s": float(speed[mask].max()) if mask.any() else 0.0,
                "peak_speed_expected_m_s": PEAK_SPEED_FACTOR * distance / piece.duration,
                "end_speed_m_s": float(np.interp(piece.t0 + piece.duration, t, speed)),
            }
        )
    return out


def effector_metrics(path: EffectorPath, t: np.ndarray, tolerance: float) -> dict:
    """The reach metrics of one effector (``effectors.<frame>``), segments included.

    ``final_error_m`` is at the last sample; ``reached`` needs it and every segment's
    ``final_error_m`` within ``tolerance``. ``path_max_deviation_m`` is the largest of the
    segments' (each from its own straight line), ``distance_m`` the length of the target's path.
    """
    final_error = float(np.linalg.norm(path.p[-1] - path.goal))
    speed = path_speed(path.p, t)
    i_peak = int(np.argmax(speed))
    sequence = len(path.target.pieces) > 1
    segments = segment_metrics(path, t, tolerance) if sequence else []
    deviation = float(path_deviation(path, t).max())
    if sequence:
        distance = float(sum(s["distance_m"] for s in segments))
        expected = max(s["peak_speed_expected_m_s"] for s in segments)
    else:
        distance = float(np.linalg.norm(path.goal - path.start))
        expected = PEAK_SPEED_FACTOR * distance / path.target.duration
    out = {
        "final_error_m": final_error,
        "path_max_deviation_m": deviation,
        "reached": bool(final_error <= tolerance and all(s["reached"] for s in segments)),
        "distance_m": distance,
        "peak_speed_m_s": float(speed[i_peak]),
        "peak_speed_time_s": float(t[i_peak] - t[0]),
        "peak_speed_expected_m_s": expected,
        "max_tracking_lag_m": float(np.linalg.norm(path.p - path.p_target, axis=1).max()),
        "target_m": [float(x) for x in path.goal],
    }
    if sequence:
        out["segments"] = segments
    return out


WORST_KEYS = (
    "final_error_m",
    "path_max_deviation_m",
    "distance_m",
    "peak_speed_expected_m_s",
    "max_tracking_lag_m",
)
"""Top-level metrics that become the largest over the effectors (``reached``: all of them;
``peak_speed_m_s`` / ``peak_speed_time_s``: the fastest effector's)."""


def worst_over_effectors(per_effector: dict[str, dict]) -> dict:
    """The top-level reach metrics from the per-effector ones (see :data:`WORST_KEYS`)."""
    values = list(per_effector.values())
    out = {k: max(v[k] for v in values) for k in WORST_KEYS}
    fastest = max(values, key=lambda v: v["peak_speed_m_s"])
    out["peak_speed_m_s"] = fastest["peak_speed_m_s"]
    out["peak_speed_time_s"] = fastest["peak_speed_time_s"]
    out["reached"] = all(v["reached"] for v in values)
    return out


def worst_reach_error(traj: Trajectory) -> float:
    """The largest distance of an effector to its target [m], at the end and at each segment's.

    What the adaptation keeps within the reach tolerance (one effector, one move: the final error).
    """
    if not traj.effectors:
        return float(np.linalg.norm(traj.p_ee[-1] - traj.goal))
    worst = 0.0
    for path in traj.effectors:
        worst = max(worst, float(np.linalg.norm(path.p[-1] - path.goal)))
        target = path.target
        if len(target.pieces) > 1:
            for piece, end in zip(target.pieces, target.ends, strict=True):
                worst = max(worst, float(np.linalg.norm(_at(traj.t, path.p, end) - piece.goal)))
    return worst
