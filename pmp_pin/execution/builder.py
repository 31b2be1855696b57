"""A MuJoCo model built from the Pinocchio model, so any URDF executes (no mesh is read).

:func:`build_model` walks the Pinocchio model (after locked joints, with the load) through
``mujoco.MjSpec``:

* one MuJoCo body per Pinocchio joint, placed by ``model.jointPlacements`` under its parent's body,
  with the joint's inertia (mass, centre of mass, full tensor) as an explicit inertial;
* the joint itself: a hinge for a revolute joint (about its axis; a continuous joint is an unlimited
  hinge), a slide for a prismatic one, with the position limits, ``model.armature`` (at least
  :func:`servo_armature` of its servo), ``model.damping`` and ``model.friction`` (dry friction
  loss);
* one actuator per actuated degree of freedom, a joint-space PD servo (gain ``kp`` on the control,
  bias ``-kp q - kd q_dot``) whose force is clamped to the URDF effort limit (``forcerange``); the
  feed-forward torque rides on the control (:mod:`~pmp_pin.execution.tracker`);
* one site per Pinocchio frame, at ``frame.placement`` in its parent joint's body;
* the root: a floating base gets a free joint. A fixed-base robot (the planar body is fixed at the
  ankle in Pinocchio) stands on its root link instead, which becomes a *foot* body that nothing
  holds: with two task axes it moves in their plane (slides along both, a hinge about their normal:
  the sagittal-plane joints), otherwise it gets a free joint. Its mass is ``foot_mass`` (Pinocchio's
  root link has none);
* contact: each foot's sole outline (:mod:`pmp_pin.soles`, or ``support.foot_polygon``), made flat
  and horizontal at the start posture, as small spheres along the boundary of its convex hull (the
  vertices, and at most :data:`SOLE_SPACING` apart on each edge), resting on a ground plane at the
  sole's height. A convex sole's contact wrenches are those of its boundary, and spheres keep every
  point in contact (MuJoCo's plane-mesh collision keeps only four). No other link has contact
  geometry.

The MuJoCo world frame is Pinocchio's: positions, frames and the CoM compare directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import ExecutionError
from ..robot import Robot
from .engine import import_mujoco

SOLE_SPHERE_RADIUS = 0.002
"""[m] radius of the contact spheres along the sole's boundary."""
SOLE_SPACING = 0.05
"""[m] largest distance between contact spheres along a sole's edge. Spheres at the corners only
(a rectangular sole has four) let a rocking foot's lightly loaded edge drop out of contact for a
step, a 600 N dip of the planar body's ground reaction; 5 cm spacing removes it."""
CONTACT_TIMECONST = 0.005
"""[s] time constant of the sole contacts (MuJoCo's ``solref``; at least twice the step): stiffer
than MuJoCo's 0.02 s default, so a standing robot sinks ~0.1 mm instead of ~0.5 mm."""
CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
"""MuJoCo's ``solimp`` of the sole contacts (impedance 0.95 to 0.99 over 1 mm of penetration)."""
MIN_INERTIA = 1.0e-6
"""[kg m^2] smallest principal inertia of a body: a Pinocchio point mass (zero rotational inertia,
as iCub's leg links have) gets this much about every axis."""
SERVO_ARMATURE = 4.0
"""A dof's armature is at least ``SERVO_ARMATURE kp dt^2`` [kg m^2], so that ``omega dt = dt
sqrt(kp / armature) <= 1/2``: MuJoCo integrates the servo's spring ``kp`` explicitly (the
reflected rotor inertia URDFs omit; see :func:`servo_armature`)."""
UNLIMITED = 1.0e10
"""A position or effort limit beyond this (Pinocchio's ``1.8e308`` default) means no limit."""
FOOT_CONTYPE, FLOOR_CONTYPE = 2, 1
"""Contact bits: soles touch the floor only (never each other)."""

_HINGE_AXES = {"RX": (1.0, 0.0, 0.0), "RY": (0.0, 1.0, 0.0), "RZ": (0.0, 0.0, 1.0)}
_SLIDE_AXES = {"PX": (1.0, 0.0, 0.0), "PY": (0.0, 1.0, 0.0), "PZ": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class JointMap:
    """How one actuated Pinocchio joint appears in MuJoCo.

    Attributes:
        name: Joint name (the same in both models).
        kind: ``revolute``, ``continuous`` (Pinocchio's ``(cos, sin)``) or ``prismatic``.
        idx_q: Index in Pinocchio's configuration.
        idx_v: Index in Pinocchio's velocity.
        qpos: Address in MuJoCo's ``qpos``.
        dof: Address in MuJoCo's ``qvel``.
    """

    name: str
    kind: str
    idx_q: int
    idx_v: int
    qpos: int
    dof: int


@dataclass
class Foot:
    """A foot in contact with the ground.

    Attributes:
        frame: The Pinocchio frame of the foot (the root frame for a fixed base).
        frame_id: Its id in the Pinocchio model.
        body: MuJoCo body carrying the foot.
        site: MuJoCo site at the foot frame.
        geoms: MuJoCo contact geoms of the sole, shape (K,).
        sole: The flat sole polygon's vertices in the foot frame [m], shape (K, 3).
    """

    frame: str
    frame_id: int
    body: int
    site: int
    geoms: np.ndarray
    sole: np.ndarray

    @property
    def center(self) -> np.ndarray:
        """Centroid of the sole's vertices in the foot frame [m], shape (3,)."""
        return self.sole.mean(axis=0)


@dataclass
class MujocoModel:
    """A compiled MuJoCo model and its correspondence with the Pinocchio model.

    Attributes:
        robot: The robot it was built from.
        model: The compiled ``mujoco.MjModel``.
        root: ``free`` (floating base), ``sagittal`` (a fixed base standing in its task plane) or
            ``free-foot`` (a 3D fixed base standing on its root link).
        joints: One entry per actuated dof, in the robot's ``actuated_v_idx`` order.
        feet: The feet in contact with the ground.
        ground_height: Height of the ground plane [m].
        effort: Effort limit of each actuated dof [N m or N], ``inf`` when unlimited.
        frame_sites: MuJoCo site of each Pinocchio frame, shape (nframes,).
        root_qpos: Addresses of the root joint(s) in ``qpos``.
        root_dof: Addresses of the root joint(s) in ``qvel``.
        foot_mass: Mass [kg] of the added foot body (fixed base), 0 for a floating base.
        root_axes: Sagittal root: world axes of the two slides and of the hinge.
        notes: What the builder adjusted (raised inertias, lowered soles).
    """

    robot: Robot
    model: Any  # mujoco.MjModel
    root: str
    joints: list[JointMap]
    feet: list[Foot]
    ground_height: float
    effort: np.ndarray
    frame_sites: np.ndarray
    root_qpos: np.ndarray
    root_dof: np.ndarray
    foot_mass: float = 0.0
    root_axes: tuple[int, int, int] | None = None
    notes: list[str] = field(default_factory=list)

    # ------------------------------------------------------------------ coordinates
    @property
    def act_qpos(self) -> np.ndarray:
        """``qpos`` addresses of the actuated dofs."""
        return np.array([j.qpos for j in self.joints], dtype=int)

    @property
    def act_dof(self) -> np.ndarray:
        """``qvel`` addresses of the actuated dofs."""
        return np.array([j.dof for j in self.joints], dtype=int)

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Actuated joint coordinates of Pinocchio configurations [rad or m], shape (..., n).

        A continuous joint's ``(cos, sin)`` becomes its angle, unwrapped along the first axis of a
        sequence so that interpolating between samples never jumps by 2 pi.
        """
        q = np.asarray(q, dtype=float)
        out = np.empty((*q.shape[:-1], len(self.joints)))
        for i, j in enumerate(self.joints):
            if j.kind == "continuous":
                angle = np.arctan2(q[..., j.idx_q + 1], q[..., j.idx_q])
                out[..., i] = np.unwrap(angle, axis=0) if angle.ndim else angle
            else:
                out[..., i] = q[..., j.idx_q]
        return out

    def qpos(self, q: np.ndarray, root: pin.SE3 | None = None) -> np.ndarray:
        """MuJoCo ``qpos`` of a Pinocchio configuration.

        Args:
            q: Pinocchio configuration, shape (nq,).
            root: Fixed base only: the world pose of Pinocchio's root frame (default: where
                Pinocchio has it, the identity).
        """
        model = self.robot.model
        out = np.array(self.model.qpos0, dtype=float)
        if self.root == "free":
            joint = model.joints[1]
            pose = model.jointPlacements[1] * pin.XYZQUATToSE3(q[joint.idx_q : joint.idx_q + 7])
            out[self.root_qpos] = _xyz_wxyz(pose)
        elif root is not None:
            if self.root == "free-foot":
                out[self.root_qpos] = _xyz_wxyz(root)
            else:
                assert self.root_axes is not None  # a sagittal root has its axes
                out[self.root_qpos] = _sagittal_coordinates(root, self.root_axes)
        out[self.act_qpos] = self.joint_positions(q)
        return out

    def qvel(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """MuJoCo ``qvel`` of a Pinocchio state (the root at rest for a fixed base)."""
        model = self.robot.model
        out = np.zeros(self.model.nv)
        if self.root == "free":
            joint = model.joints[1]
            pose = model.jointPlacements[1] * pin.XYZQUATToSE3(q[joint.idx_q : joint.idx_q + 7])
            lin, ang = v[joint.idx_v : joint.idx_v + 3], v[joint.idx_v + 3 : joint.idx_v + 6]
            out[self.root_dof] = np.concatenate([pose.rotation @ lin, ang])  # MuJoCo: world lin.
        out[self.act_dof] = v[[j.idx_v for j in self.joints]]
        return out

    def configuration(self, qpos: np.ndarray) -> tuple[np.ndarray, pin.SE3]:
        """Pinocchio configuration of a MuJoCo ``qpos``, and the world pose of Pinocchio's root.

        Returns:
            ``(q, root)``: ``q`` of shape (nq,); ``root`` the pose of the Pinocchio world frame in
            MuJoCo's world (the identity for a floating base; the foot's pose for a fixed base).
        """
        model = self.robot.model
        q = pin.neutral(model)
        root = pin.SE3.Identity()
        if self.root == "free":
            joint = model.joints[1]
            pose = model.jointPlacements[1].inverse() * _se3_of_xyz_wxyz(qpos[self.root_qpos])
            q[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(pose)
        elif self.root == "free-foot":
            root = _se3_of_xyz_wxyz(qpos[self.root_qpos])
        else:
            assert self.root_axes is not None  # a sagittal root has its axes
            root = _sagittal_pose(qpos[self.root_qpos], self.root_axes)
        for j in self.joints:
            value = qpos[j.qpos]
            if j.kind == "continuous":
                q[j.idx_q : j.idx_q + 2] = (math.cos(value), math.sin(value))
            else:
                q[j.idx_q] = value
        return q, root

    def configurations(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`configuration` of each row of ``qpos`` (S, nq_mujoco).

        Returns:
            ``(q, root)``: Pinocchio configurations (S, nq) and root poses
            ``[x, y, z, qx, qy, qz, qw]`` (S, 7).
        """
        pairs = [self.configuration(row) for row in qpos]
        q = np.array([p[0] for p in pairs]).reshape(len(qpos), self.robot.nq)
        root = np.array([pin.SE3ToXYZQUAT(p[1]) for p in pairs]).reshape(len(qpos), 7)
        return q, root

    def velocity(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """Pinocchio velocity of a MuJoCo state (the root's motion is not part of it)."""
        model = self.robot.model
        v = np.zeros(model.nv)
        if self.root == "free":
            joint = model.joints[1]
            rot = _se3_of_xyz_wxyz(qpos[self.root_qpos]).rotation
            v[joint.idx_v : joint.idx_v + 3] = rot.T @ qvel[self.root_dof[:3]]
            v[joint.idx_v + 3 : joint.idx_v + 6] = qvel[self.root_dof[3:]]
        v[[j.idx_v for j in self.joints]] = qvel[self.act_dof]
        return v

    def total_mass(self) -> float:
        """Mass of the MuJoCo model [kg] (the robot's plus the added foot's)."""
        return float(np.sum(self.model.body_mass))


def _xyz_wxyz(pose: pin.SE3) -> np.ndarray:
    xyzw = pin.SE3ToXYZQUAT(pose)
    return np.concatenate([xyzw[:3], [xyzw[6]], xyzw[3:6]])


def _se3_of_xyz_wxyz(x: np.ndarray) -> pin.SE3:
    x = np.asarray(x, dtype=float)
    return pin.XYZQUATToSE3(np.concatenate([x[:3], x[4:7], [x[3]]]))


def _wxyz(rotation: np.ndarray) -> list[float]:
    x, y, z, w = pin.Quaternion(rotation).normalized().coeffs()
    return [float(w), float(x), float(y), float(z)]


def _sagittal_coordinates(root: pin.SE3, axes: tuple[int, int, int]) -> np.ndarray:
    a, b, n = axes
    rot = root.rotation
    angle = math.atan2(rot[(n + 2) % 3, (n + 1) % 3], rot[(n + 1) % 3, (n + 1) % 3])
    return np.array([root.translation[a], root.translation[b], angle])


def _sagittal_pose(x: np.ndarray, axes: tuple[int, int, int]) -> pin.SE3:
    a, b, n = axes
    axis = np.zeros(3)
    axis[n] = 1.0
    translation = np.zeros(3)
    translation[a], translation[b] = x[0], x[1]
    return pin.SE3(pin.exp3(axis * x[2]), translation)


def _joint_kind(joint) -> tuple[str, str, np.ndarray]:
    """``(mujoco type, kind, axis)`` of a 1-dof Pinocchio joint, or raise."""
    short = joint.shortname().removeprefix("JointModel")
    if short in _HINGE_AXES:
        return "hinge", "revolute", np.array(_HINGE_AXES[short])
    if short in ("RUBX", "RUBY", "RUBZ"):
        return "hinge", "continuous", np.array(_HINGE_AXES["R" + short[-1]])
    if short in _SLIDE_AXES:
        return "slide", "prismatic", np.array(_SLIDE_AXES[short])
    if short == "RevoluteUnaligned":
        return "hinge", "revolute", np.asarray(joint.extract().axis, dtype=float)
    if short == "RevoluteUnboundedUnaligned":
        return "hinge", "continuous", np.asarray(joint.extract().axis, dtype=float)
    if short == "PrismaticUnaligned":
        return "slide", "prismatic", np.asarray(joint.extract().axis, dtype=float)
    raise ExecutionError(f"cannot execute a {joint.shortname()} joint (only 1-dof joints)")


def flat_sole(
    robot: Robot,
    frame_id: int,
    outline: np.ndarray,
    q: np.ndarray,
    spacing: float = SOLE_SPACING,
) -> np.ndarray:
    """A foot's sole made flat and horizontal at posture ``q``, in the foot frame [m], (K, 3).

    The outline's points (foot frame; a 2D polygon lies in the frame's xy plane) are placed in the
    world, dropped to the height of the lowest one, and their convex hull taken on the ground; the
    points returned run along the hull's boundary, its vertices and points at most ``spacing`` [m]
    apart on each edge.
    """
    from scipy.spatial import ConvexHull, QhullError

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    oMf = data.oMf[frame_id]
    local = np.asarray(outline, dtype=float)
    if local.shape[1] == 2:
        local = np.column_stack([local, np.zeros(len(local))])
    world = local @ oMf.rotation.T + oMf.translation
    world[:, 2] = world[:, 2].min()
    try:
        hull = ConvexHull(world[:, :2])
    except (QhullError, ValueError) as exc:
        raise ExecutionError(
            f"foot {robot.model.frames[frame_id].name!r}: its sole has no area"
        ) from exc
    ring = world[hull.vertices]
    points = []
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / spacing))
        points += [a + (b - a) * k / n for k in range(n)]
    return (np.array(points) - oMf.translation) @ oMf.rotation


def build_model(
    robot: Robot,
    q_start: np.ndarray,
    feet: dict[str, np.ndarray],
    *,
    kp: np.ndarray,
    kd: np.ndarray,
    friction: float = 0.7,
    dt: float = 1.0e-3,
    foot_mass: float = 1.0,
    impratio: float = 10.0,
) -> MujocoModel:
    """Build and compile the MuJoCo model of ``robot``.

    Args:
        robot: The robot (its model after locked joints, load included).
        q_start: The posture the soles are made flat at (the plan's first sample), (nq,).
        feet: Sole outline of each foot frame (points of the foot frame [m], (K, 3) or (K, 2)).
            For a fixed base, the feet must be frames of the root link.
        kp: PD stiffness per actuated dof [N m/rad or N/m], shape (n_actuated,).
        kd: PD damping per actuated dof [N m s/rad or N s/m], shape (n_actuated,).
        friction: Coulomb friction coefficient of the soles on the ground.
        dt: MuJoCo time step [s].
        foot_mass: Fixed base: mass of the foot body [kg] that stands on the ground.
        impratio: MuJoCo's ratio of friction to normal constraint impedance (> 1 limits the
            slip of the soft contacts).

    Returns:
        The compiled model and its correspondence with Pinocchio.

    Raises:
        ExecutionError: for a joint MuJoCo cannot carry, no feet, or a model MuJoCo refuses.
    """
    mujoco = import_mujoco()
    model = robot.model
    if not feet:
        raise ExecutionError("nothing stands on the ground: give support.feet")
    kp, kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # joint ranges in radians
    opt = spec.option
    opt.timestep = dt
    opt.gravity = np.asarray(model.gravity.linear, dtype=float)
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = impratio

    soles = {name: flat_sole(robot, robot.frame_id(name), o, q_start) for name, o in feet.items()}
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_start)
    heights = {n: _sole_height(data, robot.frame_id(n), s) for n, s in soles.items()}
    ground = min(heights.values())
    notes = []
    for name, sole in soles.items():  # every sole starts on the ground, as the plan holds them
        gap = heights[name] - ground
        soles[name] = sole - gap * _up_in_frame(data, robot.frame_id(name))
        if gap > 1e-3:
            notes.append(f"foot {name!r}: sole lowered by {1e3 * gap:.1f} mm onto the ground")
    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 1.0]
    floor.pos = [0.0, 0.0, ground]
    floor.friction = [friction, 0.005, 0.0001]
    floor.contype, floor.conaffinity = FLOOR_CONTYPE, FOOT_CONTYPE

    bodies: dict[int, Any] = {}  # mujoco.MjsBody by Pinocchio joint
    root_kind = "free"
    root_axes = None
    added_mass = 0.0
    if not robot.floating_base:
        foot = spec.worldbody.add_body()
        foot.name = "pmp_root_foot"
        added_mass = float(foot_mass)
        _foot_inertia(foot, np.vstack(list(soles.values())), added_mass)
        if len(robot.task_axes) == 2:
            a, b = robot.task_axes
            n = 3 - a - b
            root_kind, root_axes = "sagittal", (a, b, n)
            for axis, kind in ((a, "slide"), (b, "slide"), (n, "hinge")):
                j = foot.add_joint()
                j.name = f"pmp_root_{kind}_{'xyz'[axis]}"
                j.type = getattr(mujoco.mjtJoint, f"mjJNT_{kind.upper()}")
                vec = np.zeros(3)
                vec[axis] = 1.0
                j.axis = vec
        else:
            root_kind = "free-foot"
            foot.add_freejoint().name = "pmp_root_free"
        bodies[0] = foot

    joint_maps: list[tuple[int, str, str]] = []
    raised: list[str] = []
    armed: list[str] = []
    act_index = {int(iv): k for k, iv in enumerate(robot.actuated_v_idx)}
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        parent = bodies.get(model.parents[jid], spec.worldbody)
        body = parent.add_body()
        body.name = model.names[jid]
        placement = model.jointPlacements[jid]
        body.pos = placement.translation
        body.quat = _wxyz(placement.rotation)
        inertia = model.inertias[jid]
        body.explicitinertial = True
        body.mass = float(inertia.mass)
        body.ipos = np.asarray(inertia.lever, dtype=float)
        i = np.asarray(inertia.inertia, dtype=float)
        floor = MIN_INERTIA - float(np.linalg.eigvalsh(i)[0])
        if floor > 0:  # a point mass (iCub's legs): MuJoCo needs a positive definite tensor
            i = i + floor * np.eye(3)
            raised.append(model.names[jid])
        body.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
        bodies[jid] = body
        if jid == 1 and robot.floating_base:
            body.add_freejoint().name = model.names[jid]
            continue
        if joint.nv != 1:
            raise ExecutionError(
                f"joint {model.names[jid]!r}: cannot execute a {joint.shortname()} joint "
                "(only 1-dof joints besides the free-flyer root)"
            )
        mjtype, kind, joint_axis = _joint_kind(joint)
        mj_joint = body.add_joint()
        mj_joint.name = model.names[jid]
        mj_joint.type = getattr(mujoco.mjtJoint, f"mjJNT_{mjtype.upper()}")
        mj_joint.axis = joint_axis
        iv = joint.idx_v
        armature = float(model.armature[iv])
        floor = servo_armature(kp[act_index[iv]], dt) if iv in act_index else 0.0
        if floor > armature:
            armature = floor
            armed.append(model.names[jid])
        mj_joint.armature = armature
        mj_joint.damping = [float(model.damping[iv]), 0.0, 0.0]
        mj_joint.frictionloss = float(model.friction[iv])
        lo, hi = (
            float(model.lowerPositionLimit[joint.idx_q]),
            float(model.upperPositionLimit[joint.idx_q]),
        )
        if kind != "continuous" and abs(lo) < UNLIMITED and abs(hi) < UNLIMITED and lo < hi:
            mj_joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            mj_joint.range = [lo, hi]
        else:
            mj_joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        joint_maps.append((jid, kind, model.names[jid]))

    if raised:
        notes.append(
            f"rotational inertia raised to {MIN_INERTIA:g} kg m^2 (MuJoCo needs it > 0): "
            + ", ".join(raised)
        )
    if armed:
        notes.append(
            f"armature raised to {SERVO_ARMATURE:g} x kp dt^2 (the servo's spring is explicit): "
            + ", ".join(armed)
        )
    act_names = [name for _, _, name in joint_maps]
    if act_names != list(robot.actuated_joint_names):  # pragma: no cover - same walk as Robot
        raise ExecutionError("actuated joints do not map one to one onto MuJoCo joints")
    effort = np.array(
        [float(model.effortLimit[model.joints[jid].idx_v]) for jid, _, _ in joint_maps]
    )
    effort = np.where((effort > 0) & (effort < UNLIMITED), effort, np.inf)
    for k, (_, _, name) in enumerate(joint_maps):
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.gainprm[0] = kp[k]
        act.biasprm[:3] = [0.0, -kp[k], -kd[k]]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        if math.isfinite(effort[k]):
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-effort[k], effort[k]]
        else:
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE

    site_names = []
    used: set[str] = set()
    for fid, frame in enumerate(model.frames):
        body = bodies.get(frame.parentJoint, spec.worldbody)
        site = body.add_site()
        name = frame.name if frame.name not in used else f"{frame.name}#{fid}"
        used.add(name)
        site.name = name
        site.pos = frame.placement.translation
        site.quat = _wxyz(frame.placement.rotation)
        site_names.append(name)

    for name, sole in soles.items():
        fid = robot.frame_id(name)
        frame = model.frames[fid]
        if frame.parentJoint not in bodies:
            raise ExecutionError(
                f"foot {name!r} is on the fixed base's world frame; it cannot stand on the ground"
            )
        body = bodies[frame.parentJoint]
        for k, point in enumerate(sole):
            geom = body.add_geom()
            geom.name = f"{name}_sole_{k}"
            geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
            geom.size = [SOLE_SPHERE_RADIUS, 0.0, 0.0]
            center = frame.placement.act(point + _up_in_frame(data, fid) * SOLE_SPHERE_RADIUS)
            geom.pos = center
            geom.friction = [friction, 0.005, 0.0001]
            geom.contype, geom.conaffinity = FOOT_CONTYPE, FLOOR_CONTYPE
            geom.condim = 3
            geom.solref = [max(CONTACT_TIMECONST, 2.0 * dt), 1.0]
            geom.solimp = list(CONTACT_SOLIMP)

    try:
        compiled = spec.compile()
    except ValueError as exc:
        raise ExecutionError(
            f"MuJoCo cannot compile the model of {robot.name!r}: {str(exc).splitlines()[0]}"
        ) from exc

    def jid_of(kind, name):
        return mujoco.mj_name2id(compiled, kind, name)

    joints = []
    for jid, kind, name in joint_maps:
        mj = jid_of(mujoco.mjtObj.mjOBJ_JOINT, name)
        joint = model.joints[jid]
        joints.append(
            JointMap(
                name,
                kind,
                joint.idx_q,
                joint.idx_v,
                int(compiled.jnt_qposadr[mj]),
                int(compiled.jnt_dofadr[mj]),
            )
        )
    if root_kind == "free":
        root_body = jid_of(mujoco.mjtObj.mjOBJ_BODY, model.names[1])
    else:
        root_body = jid_of(mujoco.mjtObj.mjOBJ_BODY, "pmp_root_foot")
    first_jnt = int(compiled.body_jntadr[root_body])
    n_root = int(compiled.body_jntnum[root_body])
    root_qpos: list[int] = []
    root_dof: list[int] = []
    for j in range(first_jnt, first_jnt + n_root):
        width = {0: 7, 1: 4}.get(int(compiled.jnt_type[j]), 1)
        root_qpos += range(compiled.jnt_qposadr[j], compiled.jnt_qposadr[j] + width)
        nv = {0: 6, 1: 3}.get(int(compiled.jnt_type[j]), 1)
        root_dof += range(compiled.jnt_dofadr[j], compiled.jnt_dofadr[j] + nv)
    sites = np.array([jid_of(mujoco.mjtObj.mjOBJ_SITE, n) for n in site_names], dtype=int)
    feet_out = []
    for name, sole in soles.items():
        fid = robot.frame_id(name)
        geoms = np.array(
            [jid_of(mujoco.mjtObj.mjOBJ_GEOM, f"{name}_sole_{k}") for k in range(len(sole))]
        )
        feet_out.append(
            Foot(name, fid, int(compiled.geom_bodyid[geoms[0]]), int(sites[fid]), geoms, sole)
        )
    return MujocoModel(
        robot=robot,
        model=compiled,
        root=root_kind,
        joints=joints,
        feet=feet_out,
        ground_height=ground,
        effort=effort,
        frame_sites=sites,
        root_qpos=np.array(root_qpos, dtype=int),
        root_dof=np.array(root_dof, dtype=int),
        foot_mass=added_mass,
        root_axes=root_axes,
        notes=notes,
    )


def servo_armature(kp: float, dt: float) -> float:
    """The smallest armature [kg m^2] of a dof driven by a servo of stiffness ``kp`` at step ``dt``.

    MuJoCo's ``implicitfast`` integrator treats the servo's damping implicitly but its spring
    ``kp (ctrl - q)`` explicitly: a dof of inertia ``I`` alone oscillates at ``sqrt(kp / I)``, and an
    explicit step keeps it only when ``dt sqrt(kp / I)`` is of order 1. A URDF gives the links'
    inertia without the motors' reflected rotor inertia (armature), so a light link between two
    servos (G1's ankle-pitch link, 0.074 kg, 7e-6 kg m^2, between two 350 N m/rad servos: ``omega
    dt`` = 7 at 1 ms) chatters on the ground and walks the feet. ``SERVO_ARMATURE kp dt^2`` is
    4e-3 kg m^2 for a 1000 N m/rad servo at 1 ms (G1's ankles: 1.4e-3); the plan's torques then
    miss ``armature q_ddot``, hundredths of a N m at the humanoids' accelerations.
    """
    return SERVO_ARMATURE * float(kp) * float(dt) ** 2


def _sole_height(data: pin.Data, frame_id: int, sole: np.ndarray) -> float:
    """World height of a flat sole (foot frame points) at the posture ``data`` holds [m]."""
    oMf = data.oMf[frame_id]
    return float(np.min(sole @ oMf.rotation[2] + oMf.translation[2]))


def _up_in_frame(data: pin.Data, frame_id: int) -> np.ndarray:
    """The world's up direction in a frame's axes (at the posture ``data`` holds)."""
    return data.oMf[frame_id].rotation.T @ np.array([0.0, 0.0, 1.0])


def _foot_inertia(body, sole: np.ndarray, mass: float) -> None:
    """The added foot's inertia: a uniform box spanning the sole and the root frame's origin."""
    pts = np.vstack([sole, np.zeros((1, 3))])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    size = np.maximum(hi - lo, 0.01)
    body.explicitinertial = True
    body.mass = mass
    body.ipos = (lo + hi) / 2
    body.inertia = [
        mass * (size[1] ** 2 + size[2] ** 2) / 12,
        mass * (size[0] ** 2 + size[2] ** 2) / 12,
        mass * (size[0] ** 2 + size[1] ** 2) / 12,
    ]
