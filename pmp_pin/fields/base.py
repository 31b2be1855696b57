"""The :class:`Field` interface: a generalised force on the robot, its potential and its stiffness.

A field maps the shared :class:`~pmp_pin.state.RobotState` (and the time) to a torque of shape
(nv,) in the tangent space of the configuration. Conservative fields are ``tau = -dU/dq`` for the
potential ``U`` they report (derivatives taken through ``pin.integrate``, so they hold for a floating
base as well). Each field can also give its *stiffness* ``K ~ -d tau / dq`` (nv, nv), which the
linearly-implicit integrator uses to take large stable steps through stiff attractors and walls.

A field implements one method, :meth:`Field.accumulate`, which *adds* its torque (and stiffness)
into buffers the composer owns: the hot loop allocates nothing per field. :meth:`Field.torque` and
:meth:`Field.linearize` are derived from it. The built-in fields are
:class:`~pmp_pin.fields.compiled.TermField`: they describe themselves as compiled terms
(:mod:`pmp_pin.terms`) and their ``accumulate`` evaluates those, so one description serves a field
alone and the composer's program of all of them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import TaskError
from ..terms import Term

if TYPE_CHECKING:
    from ..simulate import EffectorPath, Trajectory
    from ..state import RobotState


@dataclass(frozen=True)
class Samples:
    """A plan's samples, as a field's post-processing hooks see them.

    Attributes:
        t: Sample times [s], shape (N,).
        q: Configurations, shape (N, nq).
        com: Centre of mass [m], shape (N, 3).
        positions: World positions of the field's :meth:`Field.recorded_frames` [m], shape
            (N, n_frames, 3).
    """

    t: np.ndarray
    q: np.ndarray
    com: np.ndarray
    positions: np.ndarray


class Field(ABC):
    """A force field acting on the robot.

    Subclasses implement :meth:`accumulate` and :meth:`potential`; they may override :meth:`margin`
    (distance to a constraint) and :meth:`start` (capture the start state, e.g. the hand's start
    position).

    The engine asks its fields, never their classes, through optional hooks with neutral
    defaults, each called once per plan (not per step): :meth:`check_start` (refuse a start
    posture), :meth:`recorded_frames`, :meth:`sample_series` and :meth:`effector_path` (what
    the plan records for the field), :meth:`plan_metrics` and :attr:`metrics_frame` (its
    ``metrics.json`` keys), :meth:`opposition` and :meth:`limit_label` (its ``limiting``
    labels) and :meth:`contact_frames` (where inverse dynamics puts the contact wrenches). A new
    field is one class: the engine needs no edit.

    Attributes:
        name: Unique name of the field in a composer (used in results and errors).
    """

    name: str = "field"
    needs_com: bool = False
    """Whether the field reads the centre of mass (the state then computes it)."""
    symmetric_stiffness: bool = False
    """Whether the stiffness the field adds is symmetric positive semi-definite (a Gauss-Newton
    ``J^T G J`` with ``G >= 0``, or a positive diagonal): when every field's is, the implicit step
    is solved by Cholesky. Leave False when unsure (the solve is then LU: correct for any K)."""
    generation: int = 0
    """Incremented whenever the field's :meth:`terms` change (a restarted moving target, anchors
    taken at the first start): a compiled program packed from older terms is then stale."""

    def start(self, state: RobotState, t0: float) -> None:  # noqa: B027 - optional hook
        """Capture what the field needs from the start state (default: nothing).

        Args:
            state: The state at the start of the motion.
            t0: Start time of the motion [s].
        """

    @abstractmethod
    def accumulate(
        self, state: RobotState, t: float, tau: np.ndarray, stiffness: np.ndarray | None = None
    ) -> None:
        """Add the field's torque to ``tau`` (nv,) and, when given, its stiffness to ``stiffness``.

        Args:
            state: The current kinematics.
            t: Time [s].
            tau: Torque accumulator [N m or N], shape (nv,), updated in place.
            stiffness: Stiffness accumulator ``K ~ -d tau / dq``, shape (nv, nv), or None.
        """

    @abstractmethod
    def potential(self, state: RobotState, t: float) -> float:
        """Potential energy of the field [J]; ``torque = -gradient`` for conservative fields."""

    def torque(self, state: RobotState, t: float) -> np.ndarray:
        """Generalised force of the field, shape (nv,) [N m or N]."""
        tau = np.zeros(state.model.nv)
        self.accumulate(state, t, tau)
        return tau

    def linearize(self, state: RobotState, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Torque and stiffness ``K ~ -d tau / dq`` (nv, nv)."""
        nv = state.model.nv
        tau, stiffness = np.zeros(nv), np.zeros((nv, nv))
        self.accumulate(state, t, tau, stiffness)
        return tau, stiffness

    def terms(self) -> list[Term] | None:
        """The field as compiled terms (:mod:`pmp_pin.program`), or None to be evaluated in Python.

        Built-in fields return their terms once started; the composer then evaluates them, and the
        implicit solve, in one kernel call per step. A user field keeps the default (None). A field
        whose terms change increments :attr:`generation`.
        """
        return None

    def margin(self, state: RobotState) -> float | None:
        """Signed distance to the field's constraint (negative = violated), or None."""
        return None

    def plan_metrics(self, trajectory: Trajectory, state: RobotState) -> dict:
        """Metrics of a planned motion (``metrics.json`` keys) the field measures (default: none).

        Called once per plan, after it (never in the integration loop). With several effectors
        (``task.effectors``) the metrics of a field with a :attr:`metrics_frame` go under
        ``effectors.<frame>``, the others at the top level.

        Args:
            trajectory: The plan (:class:`~pmp_pin.simulate.Trajectory`); its
                :attr:`~pmp_pin.simulate.Trajectory.series` holds what :meth:`sample_series`
                measured.
            state: The composer's state, at the plan's last sample. Read it, do not update it
                (evaluate other samples on a ``RobotState(state.robot)`` of your own).
        """
        return {}

    @property
    def metrics_frame(self) -> str | None:
        """The effector frame the field's :meth:`plan_metrics` belong to, or None (default).

        With several effectors (``task.effectors``) they go under ``effectors.<frame>``; with None
        they are top-level.
        """
        return None

    def limit_label(self, state: RobotState, t: float, pull: np.ndarray) -> str:
        """What ``limiting`` calls this field when it stops a reach (default: its name).

        Args:
            state: The final state of the reach.
            t: Its time [s].
            pull: The focal field's velocity ``C tau_focal`` there; a field with parts (the
                obstacles) names the part opposing it most.
        """
        return self.name

    def opposition(
        self, state: RobotState, t: float, pull: np.ndarray, tau: np.ndarray
    ) -> dict[str, float]:
        """The power each part of the field takes from a reach's pull, by ``limiting`` label.

        ``limiting`` (:func:`pmp_pin.runner.limiting`) names the label taking the largest share
        of the pull's power. The default is one part: ``{limit_label(...): -pull . tau}``; a field
        of independent parts (the range walls: one per joint) splits its power among them.

        Args:
            state: The final state of the reach.
            t: Its time [s].
            pull: The focal field's velocity ``C tau_focal`` there, shape (nv,) [rad/s or m/s].
            tau: This field's torque there, shape (nv,) [N m or N].

        Returns:
            Label -> power taken from the pull ``-pull . tau`` [W] (positive: it opposes).
        """
        return {self.limit_label(state, t, pull): -float(pull @ tau)}

    def check_start(self, state: RobotState) -> None:  # noqa: B027 - optional hook
        """Refuse a start posture the field cannot recover from (default: accept any).

        Called once before a plan relaxes its start (after :meth:`start`).

        Args:
            state: The state at the start posture.

        Raises:
            TaskError: naming the key to change (e.g. ``robot.posture``).
        """

    def recorded_frames(self) -> tuple[int, ...]:
        """Frame ids whose world position a plan records at every sample (default: none).

        :meth:`sample_series` and :meth:`effector_path` receive them as
        :attr:`Samples.positions`, in this order.
        """
        return ()

    def sample_series(self, samples: Samples) -> dict[str, np.ndarray]:
        """Per-sample series the field measures over a plan (default: none).

        Computed once after the plan from all its samples. They go into
        :attr:`Trajectory.series <pmp_pin.simulate.Trajectory.series>` by name (the first field to
        give a name keeps it): the CoM field gives ``com_margin`` [m], the feet ``foot_drift``
        [m] (which the trajectory also holds as ``com_margin`` and ``foot_drift``). A user field
        should prefix its names with its own.

        Args:
            samples: The plan's samples, with the positions of :meth:`recorded_frames`.

        Returns:
            Name -> array of shape (N,) (or (N, ...)).
        """
        return {}

    def effector_path(self, samples: Samples) -> EffectorPath | None:
        """The path of the effector the field drives, from its recorded frame (default: None).

        A field that drives an effector (the focal field) returns its path and moving target;
        the plan's first one is the trajectory's ``p_ee``, ``p_target``, ``goal`` and ``start``,
        and ``limiting`` is about its pull.

        Args:
            samples: The plan's samples, with the positions of :meth:`recorded_frames`.
        """
        return None

    def contact_frames(self) -> list[str]:
        """Frames the field holds in contact with the ground (default: none).

        Inverse dynamics (:func:`~pmp_pin.dynamics.torque_profile`) puts the floating base's
        contact wrenches on the frames of the first field that names some (the foot anchors).
        """
        return []

    def not_started(self) -> TaskError:
        """The error of a field evaluated before it captured its start state."""
        return TaskError(
            f"field {self.name!r} has not started: call composer.start(q) (or the field's "
            "start(state, t0)) before evaluating it"
        )

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"
