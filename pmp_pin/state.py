"""The kinematic state every field reads: one Pinocchio pass per configuration.

:meth:`RobotState.update` runs ``computeJointJacobians`` (which includes forward kinematics),
``updateFramePlacements`` and, when a field needs it, ``jacobianCenterOfMass`` once; every frame
Jacobian is then derived from that pass, so adding a field adds no kinematics pass. All Jacobians are
expressed in ``LOCAL_WORLD_ALIGNED``: origin at the frame, axes of the world.

Hot-loop access. Pinocchio's ``data`` arrays are allocated once and overwritten in place by each
pass, so the views a state hands out (:meth:`RobotState.frame`, :attr:`RobotState.joint_jacobians`,
:meth:`RobotState.view_com`) are *live*: taken once, they always show the last update. The built-in
fields pass them straight to their compiled kernels, which form each frame's Jacobian from the joint
Jacobians (:func:`~pmp_pin.kernels.fields.frame_jacobian`) over the columns of the joints that move
the frame: no Pinocchio accessor and no copy per step.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .errors import ModelError
from .kernels.fields import frame_jacobian_into
from .robot import Robot

WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class FrameView(NamedTuple):
    """Live views of one frame's placement, and the Jacobian columns that can move it.

    Attributes:
        translation: Position in the world [m], shape (3,), a live view into ``data``.
        rotation: Rotation to the world, shape (3, 3), a live view into ``data``.
        columns: Velocity indices of the joints supporting the frame (root to parent joint),
            int64, shape (m,): the frame Jacobian is zero elsewhere.
    """

    translation: np.ndarray
    rotation: np.ndarray
    columns: np.ndarray


def support_columns(model: pin.Model, frame_id: int) -> np.ndarray:
    """Velocity indices of the joints from the root to a frame's parent joint (int64, sorted)."""
    cols: list[int] = []
    for j in model.supports[model.frames[frame_id].parentJoint]:
        if j == 0:  # the universe
            continue
        joint = model.joints[j]
        cols.extend(range(joint.idx_v, joint.idx_v + joint.nv))
    return np.array(sorted(cols), dtype=np.int64)


def _live_matrix(array: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """``array`` (a view of Pinocchio's data) as a (rows, cols) view of the same memory."""
    view = array.reshape(rows, cols)
    if not np.shares_memory(view, array):  # pragma: no cover - reshape of a contiguous view
        raise RuntimeError("Pinocchio's data array cannot be viewed as a matrix")
    return view


def _com_pass_fills_joint_jacobians(robot: Robot) -> bool:
    """Whether ``jacobianCenterOfMass(q)`` also leaves the joint Jacobians in ``data.J``.

    Pinocchio's CoM-Jacobian pass computes every joint's motion subspace in the world frame on
    its way (one pass instead of two); this is checked once per state, at a configuration away
    from the reference posture, against ``computeJointJacobians``, so a Pinocchio without this
    property falls back to the two passes.
    """
    model = robot.model
    step = np.linspace(0.1, 0.4, model.nv)
    q = pin.integrate(model, robot.q0, step)
    expected, data = model.createData(), model.createData()
    pin.computeJointJacobians(model, expected, q)
    pin.jacobianCenterOfMass(model, data, q, False)
    return bool(np.array_equal(data.J, expected.J))


class RobotState:
    """Kinematics of one configuration, computed once and shared by all fields.

    Args:
        robot: The robot.
        with_com: Compute the centre of mass and its Jacobian on each update.
    """

    def __init__(self, robot: Robot, with_com: bool = True):
        if not isinstance(robot, Robot):
            raise ModelError(f"robot must be a pmp_pin.Robot, got {type(robot).__name__}")
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.with_com = with_com
        self.q = robot.q0.copy()
        self.velocity = np.zeros(robot.nv)
        """The flow's velocity ``q_dot`` [rad/s or m/s], shape (nv,): the last accepted step's,
        set by :meth:`Composer.accept <pmp_pin.composer.Composer.accept>` (zero at rest). Walls
        that look ahead read it; :meth:`update` leaves it alone. A live array: written in place."""
        self._jacobians: dict[int, np.ndarray] = {}
        self._frames: dict[int, FrameView] = {}
        self._groups: dict[tuple[int, ...], tuple] = {}
        # eigenpy hands a (6, 1) or (3, 1) matrix over as a vector: reshape keeps the live view.
        self.joint_jacobians = _live_matrix(self.data.J, 6, robot.nv)
        """Joint Jacobians in the world frame at the world origin, shape (6, nv), a live view."""
        self._com = self.data.com[0]
        self._com_jacobian = _live_matrix(self.data.Jcom, 3, robot.nv)
        self.all_columns = np.arange(robot.nv, dtype=np.int64)
        """Every velocity index, int64 (the CoM Jacobian's columns)."""
        self._one_pass = with_com and _com_pass_fills_joint_jacobians(robot)
        self.update(self.q)

    # Views point into this state's ``data``: a copy (pickle, deepcopy) rebuilds them on its own.
    def __getstate__(self) -> dict:
        return {
            "robot": self.robot,
            "with_com": self.with_com,
            "q": np.array(self.q),
            "velocity": np.array(self.velocity),
        }

    def __setstate__(self, state: dict) -> None:
        RobotState.__init__(self, state["robot"], state["with_com"])
        self.update(state["q"])
        self.velocity[:] = state.get("velocity", 0.0)

    def update(self, q: np.ndarray) -> RobotState:
        """Recompute kinematics at configuration ``q`` (shape (nq,)); returns ``self``."""
        self.q = q
        model, data = self.model, self.data
        try:
            if self._one_pass:  # forward kinematics, joint Jacobians and the CoM Jacobian at once
                pin.jacobianCenterOfMass(model, data, q, False)
            else:
                pin.computeJointJacobians(model, data, q)
                if self.with_com:
                    pin.jacobianCenterOfMass(model, data, False)
        except (ValueError, TypeError) as exc:  # Pinocchio's check of q (costs nothing when fine)
            raise ModelError(
                f"configuration must be {model.nq} numbers (nq), got {np.shape(q)}: "
                f"{str(exc).strip().splitlines()[-1]}"
            ) from None
        pin.updateFramePlacements(model, data)
        if self._jacobians:
            self._jacobians.clear()
        return self

    # ------------------------------------------------------------------ hot-loop views (live)
    def frame(self, frame_id: int) -> FrameView:
        """Live views of a frame's placement and its Jacobian's columns (see :class:`FrameView`)."""
        view = self._frames.get(frame_id)
        if view is None:
            self._check_frame(frame_id)
            oMf = self.data.oMf[frame_id]
            view = FrameView(oMf.translation, oMf.rotation, support_columns(self.model, frame_id))
            self._frames[frame_id] = view
        return view

    def _check_frame(self, frame_id: object) -> None:
        if (
            isinstance(frame_id, bool)
            or not isinstance(frame_id, int | np.integer)
            or not 0 <= frame_id < self.model.nframes
        ):
            raise ModelError(
                f"frame id must be an int in [0, {self.model.nframes}) (robot.frame_id(name)), "
                f"got {frame_id!r}"
            )

    def frames(self, frame_ids: tuple[int, ...]) -> tuple[tuple, tuple, tuple]:
        """Live views of several frames, as tuples for a kernel: (translations, rotations, columns)."""
        group = self._groups.get(frame_ids)
        if group is None:
            views = [self.frame(f) for f in frame_ids]
            group = tuple(tuple(v[k] for v in views) for k in range(3))
            self._groups[frame_ids] = group
        return group

    def view_translation(self, frame_id: int) -> np.ndarray:
        """World position of a frame, a live view into ``data`` [m]."""
        return self.frame(frame_id).translation

    def view_com(self) -> np.ndarray:
        """Centre of mass [m], a live view into ``data``."""
        return self._com

    def view_com_jacobian(self) -> np.ndarray:
        """CoM Jacobian (3, nv), a live view into ``data``."""
        return self._com_jacobian

    # ------------------------------------------------------------------ reads (copies)
    def frame_jacobian(self, frame_id: int) -> np.ndarray:
        """Frame Jacobian (6, nv), rows [linear; angular], world-aligned axes [m/rad, 1].

        Computed once per update and cached; do not modify it.
        """
        jac = self._jacobians.get(frame_id)
        if jac is None:
            view = self.frame(frame_id)
            jac = np.zeros((6, self.model.nv))
            frame_jacobian_into(self.joint_jacobians, view.columns, view.translation, jac)
            self._jacobians[frame_id] = jac
        return jac

    def frame_position(self, frame_id: int) -> np.ndarray:
        """Position of a frame in the world [m], shape (3,)."""
        return np.array(self.frame(frame_id).translation)

    def frame_rotation(self, frame_id: int) -> np.ndarray:
        """Rotation of a frame in the world, shape (3, 3)."""
        return np.array(self.frame(frame_id).rotation)

    def frame_placement(self, frame_id: int) -> pin.SE3:
        """Placement of a frame in the world (``oMf``), a copy."""
        self._check_frame(frame_id)
        return pin.SE3(self.data.oMf[frame_id])

    @property
    def com(self) -> np.ndarray:
        """Centre of mass in the world [m], shape (3,), load included."""
        return np.array(self._com)

    @property
    def com_jacobian(self) -> np.ndarray:
        """Jacobian of the centre of mass, shape (3, nv)."""
        return np.array(self._com_jacobian)

    @property
    def p_world_ee(self) -> np.ndarray:
        """Position of the end-effector in the world [m], shape (3,)."""
        return self.frame_position(self.robot.ee_frame_id)
