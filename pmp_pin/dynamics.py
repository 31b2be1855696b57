"""Joint torques of a planned motion by inverse dynamics (eqs. 13-14), and Q_peak (eq. 15).

The paper turns the planned ``q(t)`` into generalised forces with the Lagrange equations; here
``Q = rnea(q, q_dot, q_ddot)`` with gravity along -z, where

* ``q_dot`` and ``q_ddot`` are the integrator's own, from its steps on the integration grid (see
  :mod:`pmp_pin.simulate`), not differences of decimated samples;
* the load is a point mass inside the model (:meth:`pmp_pin.Robot.with_load`), so RNEA and the CoM
  both see it (the paper's eq. 14 keeps only its potential and rotational terms at link 7).

The ground wrench (what the floor must push with, moments about the world origin) comes from the
same RNEA pass: the spatial force each child joint of the world transmits (``data.f``, moved to the
world by ``data.liMi``), plus, for a fixed base, the weight of the root link (the paper body's
foot). For a floating base it is shared between the held feet inside their contact wrench cones
(:mod:`pmp_pin.contact`); the joint torques are then ``tau = rnea - sum_i J_i^T w_i``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .composer import Composer
from .contact import DEFAULT_FRICTION, ContactSolution, ContactSurface, WrenchDistributor
from .errors import TaskError
from .kernels.fields import frame_jacobian_into
from .model import has_free_flyer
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
        contact_wrenches: Per held foot, the ground wrench at the foot frame's origin, world
            axes [N, N m], shape (N, n_feet, 6), or None.
        base_residual: Largest base-row residual after the contact wrenches [N or N m] (floating
            base): zero where the feet's cones can balance the base, else what they cannot.
        ground_wrench: Total ground wrench ``[F; M]`` the motion needs, moments about the world
            origin, world axes [N, N m], shape (N, 6).
        contacts: The feet's wrench distribution (floating base with held feet), or None.
        surfaces: The feet's contact surfaces (with ``contacts``).
    """

    t: np.ndarray
    tau: np.ndarray
    names: tuple[str, ...]
    tau_static: np.ndarray | None
    contact_wrenches: np.ndarray | None = None
    base_residual: float = 0.0
    ground_wrench: np.ndarray | None = None
    contacts: ContactSolution | None = None
    surfaces: tuple[ContactSurface, ...] = ()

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


class GroundWrench:
    """The ground wrench of a model: what the world joint's children transmit, plus the root's weight.

    After ``rnea`` (or ``computeGeneralizedGravity``), ``data.f[j]`` is the spatial force the
    parent passes to joint ``j``'s subtree, in ``j``'s frame; for the children of the world it is
    moved to the world by ``data.liMi[j]``. A fixed base's root link (on joint 0: the paper body's
    foot) adds its own weight. A free-flyer root transmits exactly its RNEA base rows, so for a
    floating base the wrench is formed from those rows after the loop, all samples at once
    (:meth:`from_base_rows`).

    Args:
        model: The model (fixed or floating base).
    """

    def __init__(self, model: pin.Model):
        self.model = model
        self.roots = [j for j in range(1, model.njoints) if model.parents[j] == 0]
        self.root_weight = (model.inertias[0] * (-model.gravity)).vector.copy()
        self.free_flyer = self.roots == [1] and has_free_flyer(model)

    def __call__(self, data: pin.Data) -> np.ndarray:
        """``[F; M]`` [N, N m] about the world origin, world axes, from ``data``'s last pass."""
        out = self.root_weight.copy()
        for j in self.roots:
            out += data.liMi[j].act(data.f[j]).vector
        return out

    def from_base_rows(self, q: np.ndarray, tau_base: np.ndarray) -> np.ndarray:
        """The same for a free-flyer root, from its configurations (N, nq) and RNEA base rows.

        ``tau_base`` (N, 6) is the base wrench in the base frame: rotated and moved to the world
        by the root's placement ``jointPlacement * (x, y, z, quaternion)``.
        """
        joint = self.model.joints[1]
        x, y, z, w = (q[:, joint.idx_q + 3 + i] for i in range(4))
        rot = np.stack(
            [
                np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
            ],
            axis=1,
        )
        placement = self.model.jointPlacements[1]
        rot = placement.rotation @ rot
        pos = placement.translation + q[:, joint.idx_q : joint.idx_q + 3] @ placement.rotation.T
        force = np.einsum("kab,kb->ka", rot, tau_base[:, :3])
        moment = np.einsum("kab,kb->ka", rot, tau_base[:, 3:]) + np.cross(pos, force)
        return np.concatenate([force, moment], axis=1) + self.root_weight


def foot_surfaces(
    robot: Robot, feet: Sequence[str], friction: float = DEFAULT_FRICTION
) -> tuple[ContactSurface, ...]:
    """Contact surfaces of feet whose soles are read from their collision geometry."""
    from .contact import contact_surface
    from .soles import sole_outline

    return tuple(contact_surface(robot, f, sole_outline(robot, f), friction) for f in feet)


def torque_profile(
    composer: Composer,
    traj: Trajectory,
    *,
    feet: list[str] | None = None,
    acceleration: np.ndarray | None = None,
    static: bool = True,
    surfaces: Sequence[ContactSurface] | None = None,
) -> TorqueProfile:
    """Inverse dynamics of a planned motion.

    Args:
        composer: The composer that planned ``traj`` (its robot carries the load).
        traj: The planned motion.
        feet: Floating base: frames in contact with the ground (default: the composer's foot
            anchors, or the frames of ``surfaces``). Their wrenches absorb the base rows.
        acceleration: ``q_ddot`` per sample (default: the trajectory's own).
        static: Also compute the gravity torques ``tau_static`` (the adaptation's plans, which
            read only ``tau``, skip them).
        surfaces: The feet's contact surfaces (default: from their collision geometry, with
            friction :data:`~pmp_pin.contact.DEFAULT_FRICTION`).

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
    ground = GroundWrench(model)
    if robot.floating_base and surfaces is None:
        if feet is None:
            held = (f.contact_frames() for f in composer.fields)
            feet = next((frames for frames in held if frames), [])
        surfaces = foot_surfaces(robot, feet) if feet else ()
    surfaces = tuple(surfaces or ()) if robot.floating_base else ()
    full = np.zeros((n, model.nv))
    grav = np.zeros((n, model.nv))
    wrench = np.zeros((n, 6))
    wrench_static = np.zeros((n, 6))
    split = bool(surfaces)
    if split:  # the feet Jacobians, formed from the joint Jacobians (the state's live views)
        nf = len(surfaces)
        feet_views = [state.frame(s.frame_id) for s in surfaces]
        jac = np.zeros((n, 6 * nf, model.nv))
        foot_rotation = np.zeros((n, nf, 3, 3))
        foot_position = np.zeros((n, nf, 3))
    per_sample = not ground.free_flyer
    for k in range(n):
        q = traj.q[k]
        full[k] = pin.rnea(model, data, q, traj.v[k], acc[k])
        if per_sample:
            wrench[k] = ground(data)
        if static:
            grav[k] = pin.computeGeneralizedGravity(model, data, q)
            if per_sample:
                wrench_static[k] = ground(data)
        if split:
            state.update(q)
            for i, view in enumerate(feet_views):
                frame_jacobian_into(
                    state.joint_jacobians, view.columns, view.translation, jac[k, 6 * i : 6 * i + 6]
                )
                foot_rotation[k, i] = view.rotation
                foot_position[k, i] = view.translation
    if not per_sample:  # both wrenches at once: [full; static] rows
        base = robot.base_v_idx
        rows = np.vstack([full[:, base], grav[:, base]]) if static else full[:, base]
        both = ground.from_base_rows(np.vstack([traj.q, traj.q]) if static else traj.q, rows)
        wrench, wrench_static = both[:n], both[n:] if static else wrench_static
    contacts = None
    wrenches = None
    residual = 0.0
    if split:
        distributor = WrenchDistributor(surfaces)
        geometry = distributor.geometry(foot_rotation, foot_position)
        contacts = distributor.distribute(wrench, geometry)
        wrenches = contacts.wrench_world
        full -= np.einsum("kmv,km->kv", jac, wrenches.reshape(n, -1))
        if static:
            still = distributor.distribute(wrench_static, geometry)
            grav -= np.einsum("kmv,km->kv", jac, still.wrench_world.reshape(n, -1))
        residual = float(np.abs(full[:, robot.base_v_idx]).max())
    tau_static = grav[:, act] if static else None
    return TorqueProfile(
        traj.t.copy(),
        full[:, act],
        robot.actuated_dof_names,
        tau_static,
        wrenches,
        residual,
        ground_wrench=wrench,
        contacts=contacts,
        surfaces=surfaces,
    )
