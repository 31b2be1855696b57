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
"""

from __future__ import annotations

import numpy as np

from .checks import number
from .errors import ModelError, TaskError
from .limits import JointRanges
from .moving_target import PEAK_SPEED_FACTOR
from .simulate import Trajectory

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
