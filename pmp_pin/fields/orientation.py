"""Orientation attractor: the end-effector's rotation pulled along a minimum-jerk geodesic.

The same idea as the focal field, in SO(3): the moving target rotation is
``R_mt(t) = R0 exp(rho(d) log(R0^T R_goal))`` (a geodesic with the minimum-jerk time scaling, arriving
at exactly T), the error ``e = log3(R_mt^T R)``, the moment ``M = -K_r R_mt e`` and
``tau = J_w^T M`` with the frame's world-aligned angular Jacobian. ``U = K_r |e|^2 / 2`` and
``tau = -dU/dq`` exactly. Off unless a config asks for it (``task.orientation``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..checks import number, vector
from ..config import OrientationSpec
from ..kernels.fields import attractor
from ..moving_target import rho
from ..robot import Robot
from ..state import RobotState
from .base import Field
from .registry import default

_NO_STIFFNESS = np.zeros((1, 1))
_ZERO3 = np.zeros(3)


class OrientationField(Field):
    """Attract a frame's orientation to a rotation target.

    Args:
        robot: The robot.
        duration: Movement time T [s].
        rpy_deg: Target roll, pitch, yaw [deg].
        relative: The target is relative to the start orientation (in the frame's own axes);
            otherwise it is the absolute world orientation.
        stiffness: ``K_r`` [N m/rad].
        frame: Frame to orient (default: the end-effector).
        name: Field name.
    """

    symmetric_stiffness = True

    def __init__(
        self,
        robot: Robot,
        duration: float,
        *,
        rpy_deg: tuple[float, float, float],
        relative: bool = True,
        stiffness: float = default(OrientationSpec, "stiffness"),
        frame: str | None = None,
        name: str = "orientation",
    ):
        self.name = name
        self.frame = frame or robot.end_effector
        self.frame_id = robot.frame_id(self.frame)
        self.duration = number("duration", duration, "s", positive=True)
        self.stiffness = number("orientation stiffness", stiffness, "N m/rad", positive=True)
        self.relative = bool(relative)
        self.rotation = pin.rpy.rpyToMatrix(*np.radians(vector("rpy_deg", rpy_deg, 3)))
        self.goal: np.ndarray | None = None
        self._start: np.ndarray | None = None
        self._log = np.zeros(3)
        self.t0 = 0.0

    def start(self, state: RobotState, t0: float) -> None:
        """Start the rotation target at the frame's current orientation."""
        r0 = state.frame_rotation(self.frame_id)
        if self.goal is None:
            self.goal = r0 @ self.rotation if self.relative else self.rotation.copy()
        self._start = r0
        self._log = pin.log3(r0.T @ self.goal)
        self.t0 = t0

    def target(self, t: float) -> np.ndarray:
        """Moving target rotation at ``t``."""
        if self._start is None:
            raise self.not_started()
        return self._start @ pin.exp3(rho((t - self.t0) / self.duration) * self._log)

    def error(self, state: RobotState, t: float) -> float:
        """Angle between the frame and the final target [rad]."""
        if self.goal is None:
            raise self.not_started()
        r = state.frame_rotation(self.frame_id)
        return float(np.linalg.norm(pin.log3(self.goal.T @ r)))

    def _moment(self, state: RobotState, t: float) -> tuple[np.ndarray, np.ndarray]:
        r_mt = self.target(t)
        e = pin.log3(r_mt.T @ state.frame_rotation(self.frame_id))
        return -self.stiffness * (r_mt @ e), e

    def accumulate(self, state, t, tau, stiffness=None) -> None:
        """Add ``J_w^T M`` and the Gauss-Newton stiffness ``K_r J_w^T J_w``."""
        r_mt = self.target(t)
        current = r_mt @ pin.log3(r_mt.T @ state.frame_rotation(self.frame_id))
        attractor(
            state.frame_jacobian(self.frame_id)[3:],
            state.all_columns,
            _ZERO3,
            current,
            self.stiffness,
            np.inf,
            0.0,
            tau,
            _NO_STIFFNESS if stiffness is None else stiffness,
            stiffness is not None,
        )

    def potential(self, state: RobotState, t: float) -> float:
        """``K_r |e|^2 / 2`` [J]."""
        _, e = self._moment(state, t)
        return 0.5 * self.stiffness * float(e @ e)

    # ------------------------------------------------------------------ plan hooks (Field)
    def plan_metrics(self, trajectory, state: RobotState) -> dict:
        """``orientation_error_deg``: :meth:`error` at the plan's end [deg]."""
        return {"orientation_error_deg": float(np.degrees(self.error(state, trajectory.t[-1])))}

    @property
    def metrics_frame(self) -> str:
        """The oriented frame (an effector's, with ``task.effectors``)."""
        return self.frame
