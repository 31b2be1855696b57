"""The gaze field: a camera axis of a frame (the head) kept pointing at a point.

With ``a = R(q) a_local`` the camera axis in the world, ``p(q)`` the frame's origin, ``x(t)`` the
point looked at and ``u = (x - p) / |x - p|`` the unit vector to it, the potential is

    U = k (1 - a . u) = k |a - u|^2 / 2        (both unit vectors),

zero when the axis points at the point and ``2 k`` when it points away. With the world-aligned
frame Jacobian ``[J_v; J_w]`` (``da = w x a``, ``du = -(I - u u^T) J_v dq / |x - p|``) the residual
``r = a - u`` has the Jacobian ``J_r = -[a]_x J_w + (I - u u^T) J_v / |x - p|``, the torque is

    tau = -dU/dq = -k J_r^T r = k J_w^T (a x u) - k J_v^T (a - (a . u) u) / |x - p|,

(the moment ``k a x u`` turns the axis toward the point; the force term moves the head so that the
point comes onto the axis) and the Gauss-Newton stiffness ``k J_r^T J_r``. The point is fixed in
the world, or follows a focal field's moving target (the head then turns with the hand's commanded
path, and ends looking at its goal); ``x`` never depends on ``q``.

The field may act on a subset of the joints that move the frame (``joints``, e.g. the neck): the
torque is then the partial gradient ``-dU/dq_j`` on those joints' coordinates and zero elsewhere
(the Jacobian's other columns dropped), so looking never bends the trunk or pulls on the hands.
:func:`neck_joints` finds that subset: the joints that carry the frame and no other given frame.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..checks import number, vector
from ..config import GazeSpec
from ..errors import ConfigError, ModelError, suggestion
from ..robot import Robot
from ..state import RobotState, support_columns
from .base import Field
from .focal import FocalField
from .registry import default

if TYPE_CHECKING:
    from ..scenario import BuildContext

DEFAULT_STIFFNESS: float = default(GazeSpec, "stiffness")
"""[N m] ``k``: the largest gaze moment (the axis at 90 deg from the point) [N m]."""
MIN_DISTANCE = 1.0e-6
"""[m] closer than this to the frame's origin, the point has no direction: no gaze torque."""


class GazeField(Field):
    """Point a frame's camera axis at a world point or at an effector's moving target.

    Args:
        robot: The robot.
        frame: The frame carrying the camera (e.g. Talos ``head_2_link``).
        axis: The camera axis in the frame's own coordinates (normalised).
        point: World point to look at [m], shape (3,); or None to ``follow`` an effector.
        follow: A focal field whose moving target is looked at (its non-task world coordinates
            are the effector's at the start).
        stiffness: ``k`` [N m].
        joints: Names of the joints the gaze turns (None: every joint that moves the frame).
        name: Field name.
    """

    symmetric_stiffness = True

    def __init__(
        self,
        robot: Robot,
        *,
        frame: str,
        axis=(1.0, 0.0, 0.0),
        point=None,
        follow: FocalField | None = None,
        stiffness: float = DEFAULT_STIFFNESS,
        joints: list[str] | None = None,
        name: str = "gaze",
    ):
        self.name = name
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        moving = support_columns(robot.model, self.frame_id)
        if joints is None:
            self.columns = moving
        else:
            if isinstance(joints, str) or not all(isinstance(j, str) for j in joints):
                raise ModelError(f"gaze joints must be a list of joint names, got {joints!r}")
            cols: list[int] = []
            for name_j in joints:
                joint = robot.model.joints[robot.joint_id(name_j)]
                dofs = range(joint.idx_v, joint.idx_v + joint.nv)
                if not set(dofs) <= set(moving.tolist()):
                    raise ModelError(f"gaze joint {name_j!r} does not move the frame {frame!r}")
                cols.extend(dofs)
            self.columns = np.array(sorted(set(cols)), dtype=np.int64)
        if len(self.columns) == 0:
            raise ModelError(f"no joint turns the gaze frame {frame!r} (are they all locked?)")
        self.joints = None if joints is None else list(joints)
        axis = vector("gaze axis", axis, 3)
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            raise ModelError(f"gaze axis must not be zero, got {[float(x) for x in axis]}")
        self.axis = axis / norm
        if (point is None) == (follow is None):
            raise ModelError("give exactly one of point (a world point) and follow (a focal field)")
        if follow is not None and not isinstance(follow, FocalField):
            raise ModelError(f"follow must be a FocalField, got {type(follow).__name__}")
        self.point = None if point is None else vector("gaze point", point, 3)
        self.follow = follow
        self.stiffness = number("gaze stiffness", stiffness, "N m", positive=True)
        self._fill: np.ndarray | None = None

    def start(self, state: RobotState, t0: float) -> None:
        """Capture the followed effector's world position (for its non-task coordinates)."""
        if self.follow is not None:
            self._fill = state.frame_position(self.follow.frame_id)

    def point_at(self, t: float) -> np.ndarray:
        """World point looked at, at time ``t`` [m], shape (3,)."""
        if self.point is not None:
            return self.point
        assert self.follow is not None  # one of point and follow (checked when built)
        target = self.follow.target
        if target is None or self._fill is None:
            raise self.not_started()
        out = self._fill.copy()
        out[list(self.follow.axes)] = target.position(t)
        return out

    def goal_point(self) -> np.ndarray:
        """The point looked at once the motion is over [m] (the followed effector's goal)."""
        if self.point is not None:
            return self.point
        assert self.follow is not None  # one of point and follow (checked when built)
        if self.follow.goal is None or self._fill is None:
            raise self.not_started()
        out = self._fill.copy()
        out[list(self.follow.axes)] = self.follow.goal
        return out

    def _geometry(self, state: RobotState, x: np.ndarray):
        """Camera axis ``a``, unit vector ``u`` to ``x`` and the distance (None when too close)."""
        view = state.frame(self.frame_id)
        a = view.rotation @ self.axis
        d = x - view.translation
        dist = math.sqrt(float(d @ d))
        if dist < MIN_DISTANCE:
            return a, None, dist
        return a, d / dist, dist

    def error(self, state: RobotState, t: float | None = None) -> float:
        """Angle between the camera axis and the direction to the point [rad].

        At time ``t``, or (None) to the final point.
        """
        x = self.goal_point() if t is None else self.point_at(t)
        a, u, _ = self._geometry(state, x)
        if u is None:
            return 0.0
        return math.atan2(float(np.linalg.norm(np.cross(a, u))), float(a @ u))

    def accumulate(self, state, t, tau, stiffness=None) -> None:
        """Add ``-k J_r^T (a - u)`` and the Gauss-Newton stiffness ``k J_r^T J_r``."""
        a, u, dist = self._geometry(state, self.point_at(t))
        if u is None:
            return
        cols = self.columns
        jac = state.frame_jacobian(self.frame_id)[:, cols]
        skew = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        jac_r = -skew @ jac[3:] + (np.eye(3) - np.outer(u, u)) @ jac[:3] / dist
        k = self.stiffness
        tau[cols] -= k * (jac_r.T @ (a - u))
        if stiffness is not None:
            stiffness[np.ix_(cols, cols)] += k * (jac_r.T @ jac_r)

    def potential(self, state: RobotState, t: float) -> float:
        """``k (1 - a . u)`` [J]."""
        a, u, _ = self._geometry(state, self.point_at(t))
        if u is None:
            return 0.0
        return self.stiffness * (1.0 - float(a @ u))

    # ------------------------------------------------------------------ plan hooks (Field)
    def plan_metrics(self, trajectory, state: RobotState) -> dict:
        """The gaze's angle to its point [deg]: ``gaze_error_deg`` and ``gaze_max_error_deg``.

        ``gaze_error_deg`` at the end, to the final point; ``gaze_max_error_deg`` the largest
        over the samples, each to the point looked at then.
        """
        scratch = RobotState(state.robot, with_com=False)
        worst = 0.0
        for t, q in zip(trajectory.t, trajectory.q, strict=True):
            worst = max(worst, self.error(scratch.update(q), float(t)))
        return {
            "gaze_error_deg": float(np.degrees(self.error(scratch.update(trajectory.q[-1])))),
            "gaze_max_error_deg": float(np.degrees(worst)),
        }


def neck_joints(robot: Robot, frame: str, others: list[str]) -> list[str]:
    """The actuated joints that move ``frame`` and none of the ``others`` (effectors, feet).

    For a head frame and the hands: the neck (Talos ``head_1_joint``, ``head_2_joint``; iCub
    ``neck_pitch``, ``neck_roll``, ``neck_yaw``), in model order.
    """
    model = robot.model
    moving = set(support_columns(model, robot.frame_id(frame)).tolist())
    for other in others:
        moving -= set(support_columns(model, robot.frame_id(other)).tolist())
    out = []
    for j in robot.actuated_joint_ids:
        joint = model.joints[j]
        if set(range(joint.idx_v, joint.idx_v + joint.nv)) <= moving:
            out.append(model.names[j])
    return out


def from_task(ctx: BuildContext, focals: list[FocalField]) -> Field:
    """``task.gaze``: look at a world point or at an effector's moving target (of ``focals``)."""
    config, robot = ctx.config, ctx.robot
    gaze = config.spec.task.gaze
    assert gaze is not None  # called for a task with a gaze
    with ctx.at("task.gaze.frame"):
        robot.frame_id(gaze.frame)
    point, follow = None, None
    if isinstance(gaze.target, str):
        frames = [f.frame for f in focals]
        if gaze.target == "effector":
            follow = focals[0]
        elif gaze.target in frames and config.spec.task.effectors is not None:
            follow = focals[frames.index(gaze.target)]
        else:
            listed = ", ".join(repr(f) for f in frames) if config.spec.task.effectors else ""
            raise ConfigError(
                "must be 'effector', [x, y, z] [m]"
                + (f" or an effector's frame ({listed})" if listed else "")
                + f", got {gaze.target!r}{suggestion(gaze.target, ['effector', *frames])}",
                key="task.gaze.target",
                file=config.file_label,
            )
    else:
        point = np.array(gaze.target, dtype=float)
    joints: list[str] | None
    if gaze.joints == "neck":
        others = [f.frame for f in focals] + list(
            config.spec.support.feet if config.spec.support else []
        )
        joints = neck_joints(robot, gaze.frame, others)
        if not joints:
            raise ConfigError(
                f"no actuated joint turns {gaze.frame!r} without moving an effector or a foot "
                "(is the neck in robot.locked_joints?); list the joints instead",
                key="task.gaze.joints",
                file=config.file_label,
            )
    elif gaze.joints == "all":
        joints = None
    else:
        joints = gaze.joints
        for i, name in enumerate(joints):
            with ctx.at(f"task.gaze.joints[{i}]"):
                robot.joint_id(name)
    with ctx.at("task.gaze.joints" if isinstance(gaze.joints, list) else "task.gaze"):
        return GazeField(
            robot,
            frame=gaze.frame,
            axis=gaze.axis,
            point=point,
            follow=follow,
            stiffness=gaze.stiffness,
            joints=joints,
        )
