"""The execution metrics of ``metrics.json`` and the arrays of ``executed.npz``.

``execution`` in ``metrics.json`` (the names are the run contract):

``engine``
    The physics engine (``mujoco``).
``fell``
    Whether the robot fell (a foot tilted beyond ``execution.fall_tilt_deg``, the CoM dropped below
    ``execution.fall_com_ratio`` of its start height above the ground, or the simulation became
    unstable); the execution stops at that moment.
``hand_final_error_m``
    Distance from the executed end-effector to the task's goal, along the task axes, at the end of
    the execution (after the hold, or at the fall) [m]: the plan's ``final_error_m``, executed.
``hand_max_tracking_error_m``
    Largest distance between the executed and the planned end-effector at the same time [m].
``foot_max_slip_m``
    Largest horizontal displacement of a sole's centroid from where it started [m].
``foot_max_tilt_deg``
    Largest rotation of a foot's vertical axis from its start [deg] (a foot tipping over its edge).
``torque_saturated_s``
    Time during which at least one actuator was at its effort limit [s].

Extra keys: ``fell_at_s`` and ``fell_because`` (``tilt``, ``com``, ``unstable``; null when it did
not fall), ``saturated_joints`` (the joints that reached their limit), ``simulated_s``, ``dt_s``,
``min_normal_force_n`` (the smallest total vertical ground reaction), ``wall_time_s``, ``notes``
(what the model builder adjusted: raised inertias, lowered soles).
"""

from __future__ import annotations

import numpy as np

from .tracker import Execution


def foot_slip(ex: Execution) -> np.ndarray:
    """Horizontal displacement of each sole's centroid from its start [m], shape (S, F)."""
    return np.linalg.norm((ex.sole_center - ex.sole_center[0])[..., :2], axis=-1)


def foot_tilt_deg(ex: Execution) -> np.ndarray:
    """Rotation of each foot's vertical axis from its start [deg], shape (S, F)."""
    up = ex.feet_rot[:, :, 2, :]  # rows R[2, :]: the world's z in each foot frame
    cos = np.clip(np.sum(up * up[0], axis=-1), -1.0, 1.0)
    return np.degrees(np.arccos(cos))


def hand_tracking_error(ex: Execution) -> np.ndarray:
    """Distance between the executed and planned end-effector [m], shape (S,)."""
    return np.linalg.norm(ex.p_ee - ex.p_ee_plan, axis=1)


def execution_metrics(
    ex: Execution, task_axes: tuple[int, ...], goal: np.ndarray, engine: str = "mujoco"
) -> dict:
    """The ``execution`` entry of ``metrics.json``.

    Args:
        ex: The executed motion.
        task_axes: World axes of the task.
        goal: The task's goal along the task axes [m].
        engine: The engine's name.
    """
    axes = list(task_axes)
    final = float(np.linalg.norm(ex.p_ee[-1, axes] - np.asarray(goal, dtype=float)))
    at_limit = np.any(ex.at_limit, axis=0)
    return {
        "engine": engine,
        "fell": bool(ex.fell),
        "hand_final_error_m": final,
        "hand_max_tracking_error_m": float(hand_tracking_error(ex).max()),
        "foot_max_slip_m": float(foot_slip(ex).max()),
        "foot_max_tilt_deg": float(foot_tilt_deg(ex).max()),
        "torque_saturated_s": float(np.count_nonzero(ex.saturated) * ex.dt),
        "fell_at_s": ex.fell_at,
        "fell_because": ex.fell_because,
        "saturated_joints": [n for n, hit in zip(ex.joint_names, at_limit, strict=True) if hit],
        "min_normal_force_n": float(ex.contact_force[..., 2].sum(axis=1).min()),
        "simulated_s": float(ex.t[-1]),
        "dt_s": ex.dt,
        "wall_time_s": ex.wall_time,
        "notes": list(ex.notes),
    }


def executed_arrays(ex: Execution, prefix: str = "") -> dict[str, np.ndarray]:
    """The arrays of ``executed.npz`` (``prefix`` ``initial_`` for the uniform plan's execution)."""
    arrays = {
        "t": ex.t,
        "q": ex.q,
        "v": ex.v,
        "root_pose": ex.root_pose,
        "qpos_mujoco": ex.qpos,
        "q_joint": ex.q_joint,
        "q_joint_plan": ex.q_plan,
        "tau": ex.tau,
        "tau_ff": ex.tau_ff,
        "saturated": ex.saturated,
        "at_limit": ex.at_limit,
        "p_ee": ex.p_ee,
        "p_ee_plan": ex.p_ee_plan,
        "com": ex.com,
        "feet_pos": ex.feet_pos,
        "feet_rot": ex.feet_rot,
        "sole_center": ex.sole_center,
        "contact_force": ex.contact_force,
        "cop": ex.cop,
        "foot_slip": foot_slip(ex),
        "foot_tilt_deg": foot_tilt_deg(ex),
    }
    arrays["sole_min"] = np.array([s.min(axis=0) for s in ex.soles])
    arrays["sole_max"] = np.array([s.max(axis=0) for s in ex.soles])
    arrays["fell"] = np.array(ex.fell)
    arrays["fell_at"] = np.array(np.nan if ex.fell_at is None else ex.fell_at)
    out = {prefix + k: np.asarray(v) for k, v in arrays.items()}
    if not prefix:
        out["foot_names"] = np.array(ex.foot_names)
        out["joint_names"] = np.array(ex.joint_names)
        out["plan_end"] = np.array(ex.plan_end)
        out["effort"] = ex.effort
    else:
        out[prefix + "plan_end"] = np.array(ex.plan_end)
    return out
