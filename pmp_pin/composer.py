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
from .kernels import implicit_solve, largest_abs
from .program import Program
from .robot import Robot, checked_configuration
from .state import RobotState


class Composer:
    """Sum force fields into a joint torque and map it to a joint velocity.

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
        self.program: Program | None = None
        """The compiled fields (packed at :meth:`start`), or None."""
        self._python_fields = list(self.fields)
        self._scratch: RobotState | None = None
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
        self.compile()

    def compile(self) -> None:
        """Pack the fields that have :meth:`~Field.terms` into one :class:`Program`.

        Called by :meth:`start`; call it again after changing a started field's parameters.
        Until then (or without such fields) every field is evaluated in Python.
        """
        terms = {id(f): f.terms() for f in self.fields}
        compiled = [f for f in self.fields if terms[id(f)] is not None]
        self.program = Program(self.state, compiled) if compiled else None
        self._python_fields = [f for f in self.fields if terms[id(f)] is None]

    def _program(self) -> Program | None:
        program = self.program
        if program is not None and program.stale():  # a field restarted behind our back
            self.compile()
            program = self.program
        if program is not None:
            program.lookahead = program.has_lookahead and self.look_ahead
        return program

    # ------------------------------------------------------------------ evaluation (state updated)
    def torques(self, t: float) -> dict[str, np.ndarray]:
        """Torque of each field at the current state, shape (nv,) each."""
        return {f.name: f.torque(self.state, t) for f in self.fields}

    def torque(self, t: float) -> np.ndarray:
        """Total torque at the current state, shape (nv,) (a new array)."""
        tau = np.zeros(self.robot.nv)
        program = self._program()
        if program is not None:
            program.accumulate(t, tau, None)
        for f in self._python_fields:
            f.accumulate(self.state, t, tau)
        return tau

    def velocity(self, t: float) -> np.ndarray:
        """``q_dot = C tau`` at the current state, shape (nv,) (a new array)."""
        return self.euler_step(t, 1.0)[0]

    def euler_step(self, t: float, dt: float) -> tuple[np.ndarray, float]:
        """The explicit step ``dq = dt q_dot(t)`` at the current state and ``max |dq|``.

        ``q_dot = C tau``; with walls that look ahead (their torque depends on the flow's velocity)
        ``(I + C T K_w) q_dot = C (tau + T K_w v)``, linearised around the last accepted step's
        velocity ``v`` (see :func:`~pmp_pin.kernels.program_run`). Afterwards :attr:`tau` holds the
        torque. With only compiled fields this is one kernel call.
        """
        dq = np.empty(self._nv)
        program = self._program()
        if program is not None and not self._python_fields:
            return dq, program.velocity(
                t,
                dt,
                self.compliance,
                self.symmetric,
                dq,
                self._tau,
                self._stiffness,
                self.work,
            )
        tau = self._tau
        if program is not None and program.lookahead:
            stiffness, corr = self._stiffness, self._corr
            tau.fill(0.0)
            stiffness.fill(0.0)
            corr.fill(0.0)
            program.accumulate_flow(t, None, tau, stiffness, corr)
            for f in self._python_fields:
                f.accumulate(self.state, t, tau)
            implicit_solve(
                stiffness, self.compliance, tau + corr, 1.0, self.work, self.symmetric, dq
            )
            dq *= dt
            return dq, largest_abs(dq)
        tau[:] = self.torque(t)
        np.multiply(dt * self.compliance, tau, out=dq)
        return dq, largest_abs(dq)

    def linearize(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Total torque and stiffness ``K ~ -d tau / dq`` at the current state.

        Returns the composer's own buffers, overwritten by the next call.
        """
        tau, stiffness = self._tau, self._stiffness
        tau.fill(0.0)
        stiffness.fill(0.0)
        program = self._program()
        if program is not None:
            program.accumulate(t, tau, stiffness)
        for f in self._python_fields:
            f.accumulate(self.state, t, tau, stiffness)
        return tau, stiffness

    def implicit_step(self, t: float, dt: float) -> tuple[np.ndarray, float]:
        """Solve ``(I + dt C K) dq = dt C tau`` with torque and stiffness at the current state.

        With walls that look ahead, ``(I + dt C K + C T K_w) dq = dt C (tau + T K_w v)`` (see
        :func:`~pmp_pin.kernels.program_run`).

        The fields are evaluated at time ``t`` (the end of the step). Returns the step ``dq``
        (a new array, shape (nv,)) and ``max |dq|`` (NaN when not finite); afterwards
        :attr:`tau` holds the torque it used. With only compiled fields this is one kernel call.
        """
        dq = np.empty(self._nv)
        program = self._program()
        if program is not None and not self._python_fields:
            largest = program.step(
                t, dt, self.compliance, self.symmetric, dq, self._tau, self._stiffness, self.work
            )
            return dq, largest
        if program is None:
            tau, stiffness = self.linearize(t)
            return dq, implicit_solve(
                stiffness, self.compliance, tau, dt, self.work, self.symmetric, dq
            )
        tau, stiffness, corr = self._tau, self._stiffness, self._corr
        tau.fill(0.0)
        stiffness.fill(0.0)
        corr.fill(0.0)
        program.accumulate_flow(t, dt, tau, stiffness, corr)
        for f in self._python_fields:
            f.accumulate(self.state, t, tau, stiffness)
        largest = implicit_solve(
            stiffness, self.compliance, tau + corr, dt, self.work, self.symmetric, dq
        )
        return dq, largest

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

    def potential(self, t: float) -> float:
        """Sum of the field potentials at the current state [J]."""
        return float(sum(f.potential(self.state, t) for f in self.fields))

    # ------------------------------------------------------------------ convenience
    def velocity_at(self, q: np.ndarray, t: float) -> np.ndarray:
        """Update the state to ``q`` and return ``C tau(q, t)``."""
        self.state.update(q)
        return self.velocity(t)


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
