"""The focal field (eqs. 4-5): the end-effector pulled to the moving target.

``F_e = K_e (p_mt(t) - p_e)`` along the task axes and ``tau_foc = J_e^T F_e``, with ``J_e`` the rows
of the end-effector's world-aligned frame Jacobian for those axes. Its potential is
``U = K_e |p_mt - p_e|^2 / 2`` and its Gauss-Newton stiffness ``K_e J_e^T J_e``.

The pull saturates at ``max_force`` (a Huber potential: quadratic up to ``e_s = max_force / K_e``,
linear beyond). A feasible reach lags by well under a millimetre (~1 N at 2000 N/m) and never meets
the saturation; an unreachable target would otherwise pull with ``K_e`` times its distance (kN) and
drag the CoM through its wall and the joints through theirs. With the default 100 N the balance and
range walls (400 N at the pelvis, 300 N m per joint) always win, so such a task ends balanced and
reports what stopped it.

A sequence (``segments``) chains minimum-jerk moves: the moving target is then a
:class:`~pmp_pin.moving_target.SequenceTarget`, the sum of one bell per segment, and the field is
still one frame attractor term (one PIECE row per later segment). Several effectors are several
focal fields, one per frame: the composer sums them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import terms
from ..checks import number, vector
from ..errors import ModelError
from ..model import task_axes
from ..moving_target import MovingTarget, Segment, SequenceTarget
from ..robot import Robot
from ..state import RobotState
from .base import Field, Samples
from .compiled import TermField
from .registry import FocalSpec, default

if TYPE_CHECKING:
    from ..scenario import BuildContext
    from ..simulate import EffectorPath

DEFAULT_STIFFNESS: float = default(FocalSpec, "stiffness")
"""[N/m] tracking lags well under 1 mm on the planar body at C = 1 (``K_e`` is not in the paper)."""
DEFAULT_MAX_FORCE: float | None = default(FocalSpec, "max_force")
"""[N] saturation of the pull (only an unreachable target meets it)."""


class FocalField(TermField):
    """Attract a frame to a minimum-jerk moving target.

    Args:
        robot: The robot.
        duration: Movement time T [s] (None with ``segments``: theirs).
        goal: Absolute target along the task axes [m], or None to use ``offset``.
        offset: Target relative to the frame's start position [m] (used when ``goal`` is None).
        segments: A sequence of moves instead of ``goal`` / ``offset``: each segment's offset is
            relative to the previous segment's goal (the first's to the start).
        stiffness: ``K_e`` [N/m].
        max_force: Saturation of the pull [N] (None: a linear spring, as printed).
        frame: Frame to pull (default: the robot's end-effector).
        axes: World axes of the task (default: the robot's task axes).
        name: Field name.
    """

    symmetric_stiffness = True

    def __init__(
        self,
        robot: Robot,
        duration: float | None,
        *,
        goal: np.ndarray | None = None,
        offset: np.ndarray | None = None,
        segments: list[Segment] | None = None,
        stiffness: float = DEFAULT_STIFFNESS,
        max_force: float | None = DEFAULT_MAX_FORCE,
        frame: str | None = None,
        axes: tuple[int, ...] | None = None,
        name: str = "focal",
    ):
        self.name = name
        self.frame = frame or robot.end_effector
        self.frame_id = robot.frame_id(self.frame)
        self.axes = robot.task_axes if axes is None else task_axes(axes)
        k = len(self.axes)
        self.segments: tuple[Segment, ...] | None = None
        if segments is not None:
            if goal is not None or offset is not None or duration is not None:
                raise ModelError("give segments alone (each has its goal or offset and duration)")
            segments = list(segments)
            if not segments or not all(isinstance(seg, Segment) for seg in segments):
                raise ModelError("segments must be a non-empty list of pmp_pin.Segment")
            for i, seg in enumerate(segments):
                vec = seg.goal if seg.goal is not None else seg.offset
                vector(f"segment {i} (one value per task axis)", vec, k)
            self.segments = tuple(segments)
            duration = sum(seg.duration + seg.hold for seg in segments)
        elif (goal is None) == (offset is None):
            raise ModelError("give exactly one of goal (absolute target) and offset")
        for label, vec in (("goal", goal), ("offset", offset)):
            if vec is not None:
                vector(f"{label} (one value per task axis)", vec, k)
        self.stiffness = number("focal stiffness", stiffness, "N/m", positive=True)
        duration = number("duration", duration, "s", positive=True)
        limit = (
            None if max_force is None else number("focal max_force", max_force, "N", positive=True)
        )
        self.max_force = limit
        self._max_force = 0.0 if limit is None else limit
        """The saturated pull [N] (0: none, the kernels' convention)."""
        self._e_sat = np.inf if limit is None else limit / self.stiffness
        self._e_sat2 = self._e_sat**2
        rows = list(self.axes)
        contiguous = rows == list(range(rows[0], rows[0] + len(rows)))
        self._rows = slice(rows[0], rows[-1] + 1) if contiguous else np.array(rows)
        self._axes = np.array(rows, dtype=np.int64)
        self.duration = float(duration)
        self._goal = None if goal is None else np.asarray(goal, float).copy()
        self._offset = None if offset is None else np.asarray(offset, float).copy()
        self._goals: list[np.ndarray] | None = None
        self.target: MovingTarget | SequenceTarget | None = None

    @property
    def goal(self) -> np.ndarray | None:
        """The absolute goal along the task axes [m] (known once the field has started)."""
        return self._goal

    @property
    def goals(self) -> list[np.ndarray] | None:
        """Each segment's absolute goal [m] (one for a single move; known once started)."""
        return None if self._goal is None else (self._goals or [self._goal])

    def position(self, state: RobotState) -> np.ndarray:
        """Position of the frame along the task axes [m]."""
        return state.view_translation(self.frame_id)[self._rows].copy()

    def start(self, state: RobotState, t0: float) -> None:
        """Start the moving target at the frame's current position.

        The goal is fixed in the world the first time (``offset`` is relative to that position);
        a later call only moves the moving target's start.
        """
        p0 = self.position(state)
        if self.segments is not None:
            if self._goals is None:  # offsets chain from the first start's position
                first = SequenceTarget.build(p0, list(self.segments), t0)
                self._goals = first.goals
                self._goal = self._goals[-1]
            fixed = [
                Segment(seg.duration, goal=g, hold=seg.hold)
                for seg, g in zip(self.segments, self._goals, strict=True)
            ]
            self.target = SequenceTarget.build(p0, fixed, t0)
        else:
            if self._goal is None:
                self._goal = p0 + self._offset
            self.target = MovingTarget(p0, self._goal, t0, self.duration)
        self.generation += 1  # a new moving target: a program packed with the old one is stale

    def _gain(self, err: np.ndarray) -> float:
        norm2 = float(err @ err)
        if norm2 <= self._e_sat2:
            return self.stiffness
        return self._max_force / np.sqrt(norm2)

    def force(self, state: RobotState, t: float) -> np.ndarray:
        """``F_e = K_e (p_mt - p_e)`` [N] along the task axes, saturated at ``max_force``."""
        err = self.moving_target.position(t) - state.view_translation(self.frame_id)[self._rows]
        return self._gain(err) * err

    @property
    def moving_target(self) -> MovingTarget | SequenceTarget:
        """The moving target (:attr:`target`, which the field sets when it starts)."""
        if self.target is None:
            raise self.not_started()
        return self.target

    def terms(self) -> list[terms.Term]:
        """One frame attractor toward the moving target (the field must have started)."""
        return [
            terms.Attract(
                self.frame_id,
                self._axes,
                self.moving_target,
                self.stiffness,
                self._e_sat2,
                self._max_force,
            )
        ]

    def potential(self, state: RobotState, t: float) -> float:
        """``K_e |e|^2 / 2`` [J], continued linearly beyond the saturation."""
        err = self.moving_target.position(t) - self.position(state)
        norm = float(np.sqrt(err @ err))
        if norm <= self._e_sat:
            return 0.5 * self.stiffness * norm**2
        return self._max_force * (norm - 0.5 * self._e_sat)

    # ------------------------------------------------------------------ plan hooks (Field)
    def recorded_frames(self) -> tuple[int, ...]:
        """The effector's frame (its path is recorded at every sample)."""
        return (self.frame_id,)

    def effector_path(self, samples: Samples) -> EffectorPath:
        """The effector along the task axes and its moving target at the samples [m]."""
        from ..simulate import EffectorPath  # the plan's record (simulate imports the fields)

        p = samples.positions[:, 0][:, self._rows]
        return EffectorPath(
            frame=self.frame,
            field=self.name,
            p=p,
            p_target=self.moving_target.positions(samples.t),
            start=p[0].copy(),
            goal=np.array(self.goal, dtype=float),
            target=self.moving_target,
        )


def from_spec(spec: FocalSpec, ctx: BuildContext) -> list[Field]:
    """``fields.focal`` and ``task``: the focal fields, their orientations and the gaze, in order.

    The single-effector form (``task.offset|target|sequence`` on ``robot.end_effector``) is one
    focal field named ``focal``; ``task.effectors`` gives one named ``focal:<frame>`` per entry,
    with its own duration (default ``task.duration``), weight (scaling ``fields.focal``'s stiffness
    and max force) and orientation (``orientation:<frame>``). The focal fields are the role
    ``focal`` of the context.
    """
    from .gaze import from_task as gaze_from_task
    from .orientation import OrientationField

    robot, task = ctx.robot, ctx.config.spec.task
    focals: list[FocalField] = []
    orientations: list[Field] = []
    if task.effectors is None:
        segments = None
        goal = ctx.vector(task.target, "task.target")
        offset = ctx.vector(task.offset, "task.offset")
        if task.sequence is not None:
            segments = ctx.segments(task.sequence, "task.sequence")
        with ctx.at("fields.focal"):
            focals.append(
                FocalField(
                    robot,
                    None if segments else task.duration,
                    goal=goal,
                    offset=offset,
                    segments=segments,
                    stiffness=spec.stiffness,
                    max_force=spec.max_force,
                )
            )
        if task.orientation is not None and task.orientation.rpy_deg is not None:
            with ctx.at("task.orientation"):
                orientations.append(
                    OrientationField(
                        robot,
                        task.motion_duration(),
                        rpy_deg=task.orientation.rpy_deg,
                        relative=task.orientation.relative,
                        stiffness=task.orientation.stiffness,
                    )
                )
    else:
        for i, eff in enumerate(task.effectors):
            key = f"task.effectors[{i}]"
            with ctx.at(f"{key}.frame"):
                robot.frame_id(eff.frame)
            segments = None
            if eff.sequence is not None:
                segments = ctx.segments(eff.sequence, f"{key}.sequence")
            duration = eff.duration if eff.duration is not None else task.duration
            with ctx.at("fields.focal"):
                effector = FocalField(
                    robot,
                    None if segments else duration,
                    goal=ctx.vector(eff.target, f"{key}.target"),
                    offset=ctx.vector(eff.offset, f"{key}.offset"),
                    segments=segments,
                    stiffness=eff.weight * spec.stiffness,
                    max_force=None if spec.max_force is None else eff.weight * spec.max_force,
                    frame=eff.frame,
                    name=f"focal:{eff.frame}",
                )
            focals.append(effector)
            if eff.orientation is not None and eff.orientation.rpy_deg is not None:
                with ctx.at(f"{key}.orientation"):
                    orientations.append(
                        OrientationField(
                            robot,
                            effector.duration,
                            rpy_deg=eff.orientation.rpy_deg,
                            relative=eff.orientation.relative,
                            stiffness=eff.orientation.stiffness,
                            frame=eff.frame,
                            name=f"orientation:{eff.frame}",
                        )
                    )
    ctx.roles["focal"] = focals
    gaze = [] if task.gaze is None else [gaze_from_task(ctx, focals)]
    return [*focals, *orientations, *gaze]
