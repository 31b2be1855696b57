"""The field composer: ``tau = sum of fields``, ``q_dot = C tau`` (eq. 6).

The composer owns the robot state (one kinematics pass per configuration), the list of fields and the
compliance. Adding a field never touches this module: any :class:`~pmp_pin.fields.base.Field` is
summed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import ModelError, TaskError, suggestion
from .fields.base import Field
from .kernels.linalg import implicit_solve, largest_abs
from .program import Program
from .robot import Robot, checked_configuration
from .state import RobotState


class Composer:
    """Sum force fields into a joint torque and map it to a joint velocity.

    Evaluated at its :attr:`state` (update it first): :meth:`linearize` gives the torque and its
    stiffness, :meth:`euler_step` and :meth:`implicit_step` one step of the flow each, and
    :meth:`accept` records the step taken. The built-in fields are evaluated as one compiled
    program (:mod:`pmp_pin.program`, internal: packed at :meth:`start`), the others in Python.

    Args:
        robot: The robot.
        fields: The fields (unique names).
        compliance: Diagonal of ``C``, shape (nv,) (see :func:`pmp_pin.compliance_vector`).
    """

    def __init__(self, robot: Robot, fields: Sequence[Field], compliance: np.ndarray):
        if not isinstance(robot, Robot):
            raise ModelError(f"robot must be a pmp_pin.Robot, got {type(robot).__name__}")
        if isinstance(fields, Field) or not isinstance(fields, Sequence | tuple | list):
            raise ModelError(f"fields must be a list of pmp_pin.Field, got {fields!r}")
        fields = list(fields)
        bad = [f for f in fields if not isinstance(f, Field)]
        if bad:
            raise ModelError(f"fields must be pmp_pin.Field objects, got {bad[0]!r}")
        names = [f.name for f in fields]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ModelError(f"field names must be unique, repeated: {', '.join(dup)}")
        compliance = checked_compliance(robot, compliance)
        self.robot = robot
        self.fields = list(fields)
        self.compliance = compliance
        self.state = RobotState(robot, with_com=any(f.needs_com for f in fields))
        self._nv = robot.nv
        self._tau = np.zeros(robot.nv)
        self._stiffness = np.zeros((robot.nv, robot.nv))
        self._corr = np.zeros(robot.nv)
        self.symmetric = all(f.symmetric_stiffness for f in self.fields)
        """Whether every field's stiffness is symmetric (the implicit step then uses Cholesky)."""
        self.work = np.zeros((robot.nv, robot.nv))
        """Scratch (nv, nv) for the implicit solve (overwritten by each step)."""
        self.look_ahead = True
        """Whether walls with a lookahead act on the extrapolated state (False: on the present one,
        as at rest; the relaxation before the Go signal, which only seeks the equilibrium)."""
        self._scratch: RobotState | None = None
        self._program = Program(self.state, [])
        self._python_fields = list(self.fields)

    def field(self, name: str) -> Field:
        """The field called ``name``."""
        for f in self.fields:
            if f.name == name:
                return f
        names = [f.name for f in self.fields]
        raise ModelError(f"no field {name!r}{suggestion(str(name), names)}; fields: {names}")

    def with_compliance(self, compliance: np.ndarray) -> Composer:
        """Change the compliance in place and return ``self``."""
        self.compliance = checked_compliance(self.robot, compliance)
        return self

    def start(self, q: np.ndarray, t0: float = 0.0) -> None:
        """Let every field capture the start state at ``q``, then pack the compilable ones.

        The flow's velocity is reset to zero (the motion starts at rest).

        Raises:
            TaskError: for a ``q`` of another shape or with a coordinate that is not finite.
        """
        q = checked_configuration(self.robot, q)
        if isinstance(t0, bool) or not isinstance(t0, int | float | np.integer | np.floating):
            raise TaskError(f"t0 must be a number [s], got {t0!r}")
        self.state.update(q)
        self.state.velocity[:] = 0.0
        for f in self.fields:
            f.start(self.state, t0)
        self._pack()

    def _pack(self) -> Program:
        """Pack the fields that have :meth:`~Field.terms` into the program; the others stay Python.

        Until the first :meth:`start` every field is evaluated in Python.
        """
        terms = {id(f): f.terms() for f in self.fields}
        self._program = Program(self.state, [f for f in self.fields if terms[id(f)] is not None])
        self._python_fields = [f for f in self.fields if terms[id(f)] is None]
        return self._program

    def _current(self) -> Program:
        """The program, packed again when a field's terms changed behind the composer's back."""
        program = self._program
        if program.stale():
            program = self._pack()
        program.lookahead = program.has_lookahead and self.look_ahead
        return program

    # ------------------------------------------------------------------ evaluation (state updated)
    def linearize(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Total torque and stiffness ``K ~ -d tau / dq`` at the current state.

        Returns the composer's own buffers, overwritten by the next call.
        """
        tau, stiffness = self._tau, self._stiffness
        tau.fill(0.0)
        stiffness.fill(0.0)
        self._current().add_linearization(t, tau, stiffness)
        for f in self._python_fields:
            f.accumulate(self.state, t, tau, stiffness)
        return tau, stiffness

    def euler_step(self, t: float, dt: float) -> tuple[np.ndarray, float]:
        """The explicit step ``dq = dt q_dot(t)`` at the current state and ``max |dq|``.

        ``q_dot = C tau``; with walls that look ahead (their torque depends on the flow's velocity)
        ``(I + C T K_w) q_dot = C (tau + T K_w v)``, linearised around the last accepted step's
        velocity ``v`` (see :func:`~pmp_pin.kernels.dispatch.program_step`). Returns a new array;
        afterwards :attr:`tau` holds the torque. ``euler_step(t, 1.0)[0]`` is the velocity.
        """
        return self._step(t, dt, implicit=False)

    def implicit_step(self, t: float, dt: float) -> tuple[np.ndarray, float]:
        """Solve ``(I + dt C K) dq = dt C tau`` with torque and stiffness at the current state.

        With walls that look ahead, ``(I + dt C K + C T K_w) dq = dt C (tau + T K_w v)`` (see
        :func:`~pmp_pin.kernels.dispatch.program_step`).

        The fields are evaluated at time ``t`` (the end of the step). Returns the step ``dq``
        (a new array, shape (nv,)) and ``max |dq|`` (NaN when not finite); afterwards
        :attr:`tau` holds the torque it used.
        """
        return self._step(t, dt, implicit=True)

    def _step(self, t: float, dt: float, *, implicit: bool) -> tuple[np.ndarray, float]:
        """One step of either kind: in one kernel call when every field is compiled."""
        dq = np.empty(self._nv)
        program = self._current()
        if not self._python_fields:
            largest = program.step(
                t,
                dt,
                implicit,
                self.compliance,
                self.symmetric,
                dq,
                self._tau,
                self._stiffness,
                self.work,
            )
            return dq, largest
        return dq, self._python_step(program, t, dt, implicit, dq)

    def _python_step(
        self, program: Program, t: float, dt: float, implicit: bool, dq: np.ndarray
    ) -> float:
        """:meth:`euler_step` or :meth:`implicit_step` with Python fields: ``dq`` written.

        The program's terms first, then the Python fields, into the composer's buffers; the step
        is solved here (as :func:`~pmp_pin.kernels.dispatch.program_step` does in the kernel).
        """
        tau, stiffness, corr = self._tau, self._stiffness, self._corr
        tau.fill(0.0)
        if not (implicit or program.lookahead):  # explicit, no wall looks ahead: dq = dt C tau
            program.add_torque(t, tau)
            for f in self._python_fields:
                f.accumulate(self.state, t, tau)
            np.multiply(dt * self.compliance, tau, out=dq)
            return largest_abs(dq)
        stiffness.fill(0.0)
        corr.fill(0.0)
        program.add_flow(t, dt if implicit else None, tau, stiffness, corr)
        for f in self._python_fields:
            f.accumulate(self.state, t, tau, stiffness if implicit else None)
        rhs = tau + corr
        if implicit:
            return implicit_solve(
                stiffness, self.compliance, rhs, dt, self.work, self.symmetric, dq
            )
        implicit_solve(stiffness, self.compliance, rhs, 1.0, self.work, self.symmetric, dq)
        dq *= dt
        return largest_abs(dq)

    def accept(self, dq: np.ndarray, dt: float) -> None:
        """Record the step ``dq`` of ``dt`` [s] the integrator took: the flow's velocity ``dq / dt``.

        Walls that look ahead are evaluated at positions extrapolated with it (and the next step is
        linearised around it); call it once per accepted step, before moving the state.
        """
        np.multiply(dq, 1.0 / dt, out=self.state.velocity)

    @property
    def scratch_state(self) -> RobotState:
        """A second state of the robot (no CoM), apart from the fields' one: inverse dynamics."""
        if self._scratch is None:
            self._scratch = RobotState(self.robot, with_com=False)
        return self._scratch

    @property
    def tau(self) -> np.ndarray:
        """Total torque of the last linearize, implicit or Euler step (a buffer)."""
        return self._tau


def checked_compliance(robot: Robot, compliance, name: str = "compliance") -> np.ndarray:
    """``compliance`` as a float array of shape (nv,), finite and >= 0.

    Raises:
        ModelError: for another shape, a non-number, a negative or non-finite value.
    """
    try:
        c = np.array(compliance, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{name} must be {robot.nv} numbers (one per dof): {exc}") from None
    if c.shape != (robot.nv,):
        raise ModelError(
            f"{name} must have shape ({robot.nv},) (one value per velocity dof), got {c.shape}"
        )
    if not np.all(np.isfinite(c)) or np.any(c < 0):
        raise ModelError(f"{name} values must be finite and >= 0, got {c}")
    return c
