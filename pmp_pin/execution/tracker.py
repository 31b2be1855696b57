"""Track a planned motion in MuJoCo: feed-forward torques plus joint PD, at MuJoCo's time step.

Every actuated dof gets ``u = tau_ff(t) + kp (q_plan(t) - q) + kd (v_plan(t) - q_dot)``, clamped to
its effort limit. The plan's samples (every ``record_dt``, 10 ms by default) are interpolated
linearly to each MuJoCo step (1 ms by default): joint coordinates, velocities and the feed-forward
torques ``tau`` of :func:`pmp_pin.dynamics.torque_profile` (for a floating base: its actuated rows,
after the contact split). After the plan's last sample the last posture is held, at rest, with the
last torques, for ``hold`` seconds.

The PD sits inside MuJoCo's actuator (gain ``kp`` on the control, bias ``-kp q - kd q_dot``) and the
feed-forward term rides on the control, ``ctrl = q_plan + (tau_ff + kd v_plan) / kp``: the actuator
force is the sum above, and MuJoCo's ``implicitfast`` integrator treats its damping implicitly, so
stiff gains on light links (a wrist) stay stable at 1 ms.

The robot *fell* (and the run stops there) when any foot tilts by more than ``fall_tilt_deg`` from
its start, when the centre of mass drops below ``fall_com_ratio`` times its start height above the
ground, or when MuJoCo reports an unstable state.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .builder import MujocoModel
from .engine import import_mujoco


@dataclass(frozen=True)
class Motion:
    """A planned motion to execute.

    Attributes:
        t: Sample times [s], shape (N,), increasing (the first is the start).
        q: Pinocchio configurations, shape (N, nq).
        v: Velocities, shape (N, nv).
        tau: Feed-forward actuated torques [N m], shape (N, n_actuated).
        tau_hold: Torques held after the plan [N m], shape (n_actuated,): the gravity torques of
            the last posture (default: the last sample of ``tau``).
        goal: The task's goal along the task axes [m], shape (k,), or None.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    goal: np.ndarray | None = None
    tau_hold: np.ndarray | None = None


@dataclass(frozen=True)
class Tracking:
    """How to execute.

    Attributes:
        kp: PD stiffness per actuated dof [N m/rad], shape (n,).
        kd: PD damping per actuated dof [N m s/rad], shape (n,).
        hold: Time the last posture is held after the plan [s].
        settle: Time the robot is left to settle on its soles, holding the plan's first sample,
            before the plan starts [s] (not recorded: the soft contacts take up the weight).
        fall_tilt_deg: A foot tilting more than this [deg] means the robot fell.
        fall_com_ratio: The CoM height above the ground falling below this share of its start
            value means the robot fell.
    """

    kp: np.ndarray
    kd: np.ndarray
    hold: float = 0.5
    settle: float = 0.2
    fall_tilt_deg: float = 10.0
    fall_com_ratio: float = 0.5


@dataclass
class Execution:
    """What MuJoCo did, one row per MuJoCo step (the state at the start of the step).

    Attributes:
        t: Times [s] from the plan's start, shape (S,).
        qpos: MuJoCo positions, shape (S, nq_mujoco).
        qvel: MuJoCo velocities, shape (S, nv_mujoco).
        q: The same as Pinocchio configurations, shape (S, nq).
        v: Pinocchio velocities, shape (S, nv).
        root_pose: World pose of Pinocchio's root frame (``[x, y, z, qx, qy, qz, qw]``): the foot
            of a fixed base, the identity for a floating base, shape (S, 7).
        q_plan: Planned actuated joint coordinates at each step, shape (S, n).
        q_joint: Executed actuated joint coordinates, shape (S, n).
        tau: Actuator torques applied (after clamping) [N m], shape (S, n).
        tau_ff: Feed-forward torques [N m], shape (S, n).
        at_limit: Whether each actuator was at its effort limit, shape (S, n).
        saturated: Whether any actuator was at its effort limit, shape (S,).
        p_ee: End-effector position in the world [m], shape (S, 3).
        p_ee_plan: Planned end-effector position [m], shape (S, 3).
        com: Centre of mass [m], shape (S, 3).
        feet_pos: Foot frame positions [m], shape (S, F, 3).
        feet_rot: Foot frame rotations, shape (S, F, 3, 3).
        sole_center: World position of each sole's centroid [m], shape (S, F, 3).
        contact_force: Ground reaction on each foot in the world [N], shape (S, F, 3).
        cop: Centre of pressure of each foot on the ground (world x, y) [m], shape (S, F, 2),
            NaN while the foot carries no load.
        foot_names: The feet's frames.
        soles: Each foot's flat sole in its frame [m], shapes (K, 3).
        joint_names: Actuated dof names.
        effort: Effort limit of each actuated dof [N m], ``inf`` when unlimited, shape (n,).
        fell: Whether the robot fell.
        fell_at: Time of the fall [s], or None.
        fell_because: ``tilt``, ``com`` or ``unstable``, or None.
        wall_time: Wall time of the simulation loop [s].
        dt: MuJoCo time step [s].
        plan_end: Time the plan ends and the hold starts [s].
    """

    t: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    q: np.ndarray
    v: np.ndarray
    root_pose: np.ndarray
    q_plan: np.ndarray
    q_joint: np.ndarray
    tau: np.ndarray
    tau_ff: np.ndarray
    at_limit: np.ndarray
    saturated: np.ndarray
    p_ee: np.ndarray
    p_ee_plan: np.ndarray
    com: np.ndarray
    feet_pos: np.ndarray
    feet_rot: np.ndarray
    sole_center: np.ndarray
    contact_force: np.ndarray
    cop: np.ndarray
    foot_names: tuple[str, ...]
    soles: tuple[np.ndarray, ...]
    joint_names: tuple[str, ...]
    effort: np.ndarray
    fell: bool
    fell_at: float | None
    fell_because: str | None
    wall_time: float
    dt: float
    plan_end: float
    notes: list[str] = field(default_factory=list)


def _interpolate(t_new: np.ndarray, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Linear interpolation of each column of ``x`` (N, m) at ``t_new``, held past the ends."""
    idx = np.clip(np.searchsorted(t, t_new, side="right") - 1, 0, len(t) - 1)
    nxt = np.minimum(idx + 1, len(t) - 1)
    span = np.where(nxt > idx, t[nxt] - t[idx], 1.0)
    a = np.clip((t_new - t[idx]) / span, 0.0, 1.0)[:, None]
    return (1.0 - a) * x[idx] + a * x[nxt]


def hand_positions(mj: MujocoModel, q: np.ndarray) -> np.ndarray:
    """World positions of the end-effector at Pinocchio configurations [m], shape (N, 3)."""
    robot = mj.robot
    data = robot.model.createData()
    out = np.empty((len(q), 3))
    for i, qi in enumerate(q):
        pin.forwardKinematics(robot.model, data, qi)
        out[i] = pin.updateFramePlacement(robot.model, data, robot.ee_frame_id).translation
    return out


def execute(mj: MujocoModel, motion: Motion, tracking: Tracking) -> Execution:
    """Run a planned motion in MuJoCo.

    Args:
        mj: The MuJoCo model (its actuators carry ``tracking.kp`` / ``tracking.kd``).
        motion: The plan.
        tracking: Gains, hold time and fall thresholds.

    Returns:
        The executed motion, up to the end of the hold or to the fall.
    """
    mujoco = import_mujoco()
    model = mj.model
    data = mujoco.MjData(model)
    dt = float(model.opt.timestep)
    t_plan = np.asarray(motion.t, dtype=float) - float(motion.t[0])
    plan_end = float(t_plan[-1])
    n_steps = round((plan_end + tracking.hold) / dt) + 1
    t = np.arange(n_steps) * dt

    act_v = [j.idx_v for j in mj.joints]
    q_joint_plan = mj.joint_positions(motion.q)
    v_plan = np.asarray(motion.v, dtype=float)[:, act_v]
    tau_plan = np.asarray(motion.tau, dtype=float)
    q_des = _interpolate(t, t_plan, q_joint_plan)
    v_des = _interpolate(t, t_plan, v_plan)
    v_des[t > plan_end] = 0.0
    tau_ff = _interpolate(t, t_plan, tau_plan)
    if motion.tau_hold is not None:
        tau_ff[t > plan_end] = motion.tau_hold
    kp, kd = np.asarray(tracking.kp, float), np.asarray(tracking.kd, float)
    ctrl = q_des + (tau_ff + kd * v_des) / kp

    data.qpos[:] = mj.qpos(motion.q[0])
    data.qvel[:] = mj.qvel(motion.q[0], motion.v[0])
    data.ctrl[:] = q_des[0] + tau_ff[0] / kp
    for _ in range(round(tracking.settle / dt)):
        mujoco.mj_step(model, data)
    data.time = 0.0
    mujoco.mj_forward(model, data)

    nf = len(mj.feet)
    foot_sites = np.array([f.site for f in mj.feet], dtype=int)
    ee_site = int(mj.frame_sites[mj.robot.ee_frame_id])
    geom_foot = np.full(model.ngeom, -1, dtype=int)
    for i, foot in enumerate(mj.feet):
        geom_foot[foot.geoms] = i
    centers = np.array([f.center for f in mj.feet])
    effort = mj.effort
    limit = np.where(np.isfinite(effort), effort * (1.0 - 1e-9), np.inf)

    qpos = np.empty((n_steps, model.nq))
    qvel = np.empty((n_steps, model.nv))
    tau = np.empty((n_steps, len(mj.joints)))
    p_ee = np.empty((n_steps, 3))
    com = np.empty((n_steps, 3))
    feet_pos = np.empty((n_steps, nf, 3))
    feet_rot = np.empty((n_steps, nf, 3, 3))
    force = np.zeros((n_steps, nf, 3))
    cop = np.full((n_steps, nf, 2), np.nan)

    up0 = data.site_xmat[foot_sites].reshape(nf, 3, 3)[:, 2, :].copy()  # rows: R[2, :]
    cos_tilt = math.cos(math.radians(tracking.fall_tilt_deg))
    com_floor = tracking.fall_com_ratio * (float(data.subtree_com[0][2]) - mj.ground_height)
    fell_because = None
    steps = n_steps
    start = time.perf_counter()
    for k in range(n_steps):
        qpos[k] = data.qpos
        qvel[k] = data.qvel
        data.ctrl[:] = ctrl[k]
        mujoco.mj_step(model, data)
        # Kinematics and forces of this step belong to the state before it (row k).
        tau[k] = data.actuator_force
        p_ee[k] = data.site_xpos[ee_site]
        com[k] = data.subtree_com[0]
        rot = data.site_xmat[foot_sites].reshape(nf, 3, 3)
        feet_rot[k] = rot
        feet_pos[k] = data.site_xpos[foot_sites]
        ncon = data.ncon
        if ncon:
            _contact_forces(data, ncon, geom_foot, force[k], cop[k])
        if (
            not np.all(np.isfinite(data.qpos))
            or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
        ):
            fell_because = "unstable"
        elif np.any(np.sum(rot[:, 2, :] * up0, axis=1) < cos_tilt):
            fell_because = "tilt"
        elif com[k, 2] - mj.ground_height < com_floor:
            fell_because = "com"
        if fell_because is not None:
            steps = k + 1
            break
    wall = time.perf_counter() - start

    sl = slice(0, steps)
    qpos, qvel, t = qpos[sl], qvel[sl], t[sl]
    q, root = mj.configurations(qpos)
    v = np.array([mj.velocity(a, b) for a, b in zip(qpos, qvel, strict=True)])
    q_joint = qpos[:, mj.act_qpos]
    sole_center = np.einsum("sfij,fj->sfi", feet_rot[sl], centers) + feet_pos[sl]
    p_plan_samples = hand_positions(mj, motion.q)
    p_ee_plan = _interpolate(t, t_plan, p_plan_samples)
    at_limit = np.abs(tau[sl]) >= limit
    return Execution(
        t=t,
        qpos=qpos,
        qvel=qvel,
        q=q,
        v=v,
        root_pose=root,
        q_plan=q_des[sl],
        q_joint=q_joint,
        tau=tau[sl],
        tau_ff=tau_ff[sl],
        at_limit=at_limit,
        saturated=np.any(at_limit, axis=1),
        p_ee=p_ee[sl],
        p_ee_plan=p_ee_plan,
        com=com[sl],
        feet_pos=feet_pos[sl],
        feet_rot=feet_rot[sl],
        sole_center=sole_center,
        contact_force=force[sl],
        cop=cop[sl],
        foot_names=tuple(f.frame for f in mj.feet),
        soles=tuple(f.sole.copy() for f in mj.feet),
        joint_names=tuple(j.name for j in mj.joints),
        effort=mj.effort.copy(),
        fell=fell_because is not None,
        fell_at=None if fell_because is None else float(t[-1]),
        fell_because=fell_because,
        wall_time=wall,
        dt=dt,
        plan_end=plan_end,
        notes=list(mj.notes),
    )


def _contact_forces(data, ncon: int, geom_foot: np.ndarray, force: np.ndarray, cop: np.ndarray):
    """The ground's force on each foot (world) and its centre of pressure, written in place.

    With elliptic cones a contact's constraint forces are its force in the contact frame (normal,
    then the two tangents); the contact frame's rows are those axes in the world, the normal
    pointing from the first geom to the second.
    """
    contact = data.contact
    geoms = contact.geom[:ncon]
    adr = contact.efc_address[:ncon]
    foot2 = geom_foot[geoms[:, 1]]
    foot = np.where(foot2 >= 0, foot2, geom_foot[geoms[:, 0]])
    keep = (foot >= 0) & (adr >= 0)
    if not np.any(keep):
        return
    foot, adr = foot[keep], adr[keep]
    local = data.efc_force[adr[:, None] + np.arange(3)]
    frames = contact.frame[:ncon][keep].reshape(-1, 3, 3)
    sign = np.where(foot2[keep] >= 0, 1.0, -1.0)  # the force on the foot's geom
    world = np.einsum("ci,cij->cj", local, frames) * sign[:, None]
    moment = world[:, 2:3] * contact.pos[:ncon][keep, :2]
    for i in range(len(force)):
        mine = foot == i
        force[i] = world[mine].sum(axis=0)
        if force[i, 2] > 1e-9:
            cop[i] = moment[mine].sum(axis=0) / force[i, 2]
