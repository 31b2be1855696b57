"""Joint torques of a planned motion by inverse dynamics (eqs. 13-14), and Q_peak (eq. 15).

The paper turns the planned ``q(t)`` into generalised forces with the Lagrange equations; here
``Q = rnea(q, q_dot, q_ddot)`` with gravity along -z, where

* ``q_dot`` and ``q_ddot`` are the integrator's own, from its steps on the integration grid (see
  :mod:`pmp_pin.simulate`), not differences of decimated samples;
* the load is a point mass inside the model (:meth:`pmp_pin.Robot.with_load`), so RNEA and the CoM
  both see it (the paper's eq. 14 keeps only its potential and rotational terms at link 7).

For a floating base, RNEA's base rows are the wrench the ground must supply; it is shared between the
held feet by the rule of :func:`contact_wrenches`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .composer import Composer
from .errors import TaskError
from .kernels import contact_split, frame_jacobian_into
from .robot import Robot
from .simulate import Trajectory


@dataclass
class TorqueProfile:
    """Joint torques of a planned motion.

    Attributes:
        t: Sample times [s], shape (N,).
        tau: Actuated joint torques [N m], shape (N, n_actuated).
        names: Actuated dof names.
        tau_static: Gravity part ``g(q)`` of ``tau``, shape (N, n_actuated), or None when not
            computed (``torque_profile(..., static=False)``).
        contact_wrenches: Per held foot, the ground wrench [N, N m], shape (N, n_feet, 6), or None.
        base_residual: Largest base-row residual after the contact wrenches [N or N m] (floating base).
    """

    t: np.ndarray
    tau: np.ndarray
    names: tuple[str, ...]
    tau_static: np.ndarray | None
    contact_wrenches: np.ndarray | None = None
    base_residual: float = 0.0

    @property
    def q_peak(self) -> float:
        """``Q_peak = max over joints and time of |Q_i(t)|`` [N m] (eq. 15)."""
        return float(np.max(np.abs(self.tau)))

    @property
    def peak_joint(self) -> str:
        """Name of the joint where ``Q_peak`` occurs."""
        return self.names[int(np.argmax(np.abs(self.tau).max(axis=0)))]

    @property
    def peak_time(self) -> float:
        """Time of ``Q_peak`` [s]."""
        return float(self.t[int(np.argmax(np.abs(self.tau).max(axis=1)))])

    def per_joint_peak(self) -> dict[str, float]:
        """Peak |torque| of each joint [N m]."""
        return {n: float(v) for n, v in zip(self.names, np.abs(self.tau).max(axis=0), strict=True)}


def contact_wrenches(
    robot: Robot, data: pin.Data, foot_ids: list[int], base_wrench: np.ndarray
) -> np.ndarray:
    """Share the base wrench RNEA reports between the held feet.

    Rule: the minimum-norm set of foot wrenches ``w_i`` (each [F; M] at the foot frame's origin,
    world-aligned axes) with ``sum_i J_i,base^T w_i = tau_base``, i.e. the feet supply exactly what
    the floating base needs: ``w = J_b (J_b^T J_b)^-1 tau_b``. With one foot the solution is unique
    (single support); with two it splits the load between them. (Friction cones and unilateral
    contact are not modelled.)

    Args:
        robot: The robot (floating base).
        data: Pinocchio data with joint Jacobians computed at the sample.
        foot_ids: Frame ids of the feet.
        base_wrench: RNEA's base rows, shape (6,).

    Returns:
        Foot wrenches, shape (n_feet, 6).
    """
    jac = np.vstack(
        [pin.getFrameJacobian(robot.model, data, f, pin.LOCAL_WORLD_ALIGNED) for f in foot_ids]
    )
    base = np.ascontiguousarray(robot.base_v_idx, dtype=np.int64)
    full = np.zeros(robot.nv)
    full[base] = base_wrench
    wrench = np.zeros((1, 6 * len(foot_ids)))
    contact_split(jac[None], base, full[None], np.zeros((1, robot.nv)), wrench)
    return wrench.reshape(len(foot_ids), 6)


def torque_profile(
    composer: Composer,
    traj: Trajectory,
    *,
    feet: list[str] | None = None,
    acceleration: np.ndarray | None = None,
    static: bool = True,
) -> TorqueProfile:
    """Inverse dynamics of a planned motion.

    Args:
        composer: The composer that planned ``traj`` (its robot carries the load).
        traj: The planned motion.
        feet: Floating base: frames in contact with the ground (default: the composer's foot
            anchors). Their wrenches absorb the base rows (see :func:`contact_wrenches`).
        acceleration: ``q_ddot`` per sample (default: the trajectory's own).
        static: Also compute the gravity torques ``tau_static`` (the adaptation's plans, which
            read only ``tau``, skip them).

    Returns:
        The actuated joint torques.
    """
    if not isinstance(composer, Composer):
        raise TaskError(
            f"torque_profile needs the Composer that planned the motion, got {type(composer).__name__}"
        )
    missing = [k for k in ("t", "q", "v", "a") if not hasattr(traj, k)]
    if missing:  # a Trajectory, or anything with its samples (a standing still plan)
        raise TaskError(
            f"torque_profile needs a Trajectory (simulate()), got {type(traj).__name__} "
            f"without {', '.join(missing)}"
        )
    robot = composer.robot
    model = robot.model
    state = composer.scratch_state
    data = state.data
    acc = traj.a if acceleration is None else acceleration
    act = robot.actuated_v_idx
    n = len(traj.t)
    wrenches = None
    residual = 0.0
    foot_ids: list[int] = []
    if robot.floating_base:
        if feet is None:
            from .fields.feet import FootAnchorField

            anchors = [f for f in composer.fields if isinstance(f, FootAnchorField)]
            feet = anchors[0].frames if anchors else []
        foot_ids = [robot.frame_id(f) for f in feet]
    base = np.ascontiguousarray(robot.base_v_idx, dtype=np.int64)
    full = np.zeros((n, model.nv))
    grav = np.zeros((n, model.nv))
    split = robot.floating_base and bool(foot_ids)
    if split:  # the feet Jacobians, formed from the joint Jacobians (the state's live views)
        feet_views = [state.frame(f) for f in foot_ids]
        jac = np.zeros((n, 6 * len(foot_ids), model.nv))
    for k in range(n):
        q = traj.q[k]
        full[k] = pin.rnea(model, data, q, traj.v[k], acc[k])
        if static:
            grav[k] = pin.computeGeneralizedGravity(model, data, q)
        if split:
            state.update(q)
            for i, view in enumerate(feet_views):
                frame_jacobian_into(
                    state.joint_jacobians, view.columns, view.translation, jac[k, 6 * i : 6 * i + 6]
                )
    if split:
        flat = np.zeros((n, 6 * len(foot_ids)))
        residual = contact_split(jac, base, full, grav, flat)
        wrenches = flat.reshape(n, len(foot_ids), 6)
    tau_static = grav[:, act] if static else None
    return TorqueProfile(
        traj.t.copy(), full[:, act], robot.actuated_dof_names, tau_static, wrenches, residual
    )
