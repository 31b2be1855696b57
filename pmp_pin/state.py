"""The kinematic state every field reads: one Pinocchio pass per configuration.

:meth:`RobotState.update` runs ``computeJointJacobians`` (which includes forward kinematics),
``updateFramePlacements`` and, when a field needs it, ``jacobianCenterOfMass`` once; frame Jacobians
are then read from that cache, so adding a field adds no kinematics pass. All Jacobians are expressed
in ``LOCAL_WORLD_ALIGNED``: origin at the frame, axes of the world.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .robot import Robot

WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class RobotState:
    """Kinematics of one configuration, computed once and shared by all fields.

    Args:
        robot: The robot.
        with_com: Compute the centre of mass and its Jacobian on each update.
    """

    def __init__(self, robot: Robot, with_com: bool = True):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.with_com = with_com
        self.q = robot.q0.copy()
        self._jacobians: dict[int, np.ndarray] = {}
        self.update(self.q)

    def update(self, q: np.ndarray) -> RobotState:
        """Recompute kinematics at configuration ``q`` (shape (nq,)); returns ``self``."""
        self.q = q
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        if self.with_com:
            pin.jacobianCenterOfMass(self.model, self.data, False)
        self._jacobians.clear()
        return self

    # ------------------------------------------------------------------ reads
    def frame_jacobian(self, frame_id: int) -> np.ndarray:
        """Frame Jacobian (6, nv), rows [linear; angular], world-aligned axes [m/rad, 1]."""
        jac = self._jacobians.get(frame_id)
        if jac is None:
            jac = pin.getFrameJacobian(self.model, self.data, frame_id, WORLD_ALIGNED)  # a copy
            self._jacobians[frame_id] = jac
        return jac

    # Reads return copies: Pinocchio's arrays are views into ``data`` and would dangle once the
    # state is gone. Fields use the ``view_*`` variants in the hot loop (valid until the next update).
    def view_translation(self, frame_id: int) -> np.ndarray:
        """World position of a frame, a view into ``data`` (valid until the next update)."""
        return self.data.oMf[frame_id].translation

    def view_com(self) -> np.ndarray:
        """Centre of mass, a view into ``data`` (valid until the next update)."""
        return self.data.com[0]

    def view_com_jacobian(self) -> np.ndarray:
        """CoM Jacobian, a view into ``data`` (valid until the next update)."""
        return self.data.Jcom

    def frame_position(self, frame_id: int) -> np.ndarray:
        """Position of a frame in the world [m], shape (3,)."""
        return np.array(self.data.oMf[frame_id].translation)

    def frame_rotation(self, frame_id: int) -> np.ndarray:
        """Rotation of a frame in the world, shape (3, 3)."""
        return np.array(self.data.oMf[frame_id].rotation)

    def frame_placement(self, frame_id: int) -> pin.SE3:
        """Placement of a frame in the world (``oMf``), a copy."""
        return pin.SE3(self.data.oMf[frame_id])

    @property
    def com(self) -> np.ndarray:
        """Centre of mass in the world [m], shape (3,), load included."""
        return np.array(self.data.com[0])

    @property
    def com_jacobian(self) -> np.ndarray:
        """Jacobian of the centre of mass, shape (3, nv)."""
        return np.array(self.data.Jcom)

    @property
    def p_world_ee(self) -> np.ndarray:
        """Position of the end-effector in the world [m], shape (3,)."""
        return self.frame_position(self.robot.ee_frame_id)
