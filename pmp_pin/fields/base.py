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
from typing import TYPE_CHECKING

import numpy as np

from ..errors import TaskError
from ..terms import Term

if TYPE_CHECKING:
    from ..simulate import Trajectory
    from ..state import RobotState


class Field(ABC):
    """A force field acting on the robot.

    Subclasses implement :meth:`accumulate` and :meth:`potential`; they may override :meth:`margin`
    (distance to a constraint) and :meth:`start` (capture the start state, e.g. the hand's start
    position).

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

    def plan_metrics(self, trajectory: Trajectory) -> dict:
        """Metrics of a planned motion (``metrics.json`` keys) the field measures (default: none).

        Args:
            trajectory: The plan (:class:`~pmp_pin.simulate.Trajectory`).
        """
        return {}

    def limit_label(self, state: RobotState, t: float, pull: np.ndarray) -> str:
        """What ``limiting`` calls this field when it stops a reach (default: its name).

        Args:
            state: The final state of the reach.
            t: Its time [s].
            pull: The focal field's velocity ``C tau_focal`` there; a field with parts (the
                obstacles) names the part opposing it most.
        """
        return self.name

    def not_started(self) -> TaskError:
        """The error of a field evaluated before it captured its start state."""
        return TaskError(
            f"field {self.name!r} has not started: call composer.start(q) (or the field's "
            "start(state, t0)) before evaluating it"
        )

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"
