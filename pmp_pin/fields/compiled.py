"""A field described by compiled terms: the built-in fields' base class.

:meth:`TermField.terms` is such a field's one description (:mod:`pmp_pin.terms`): the composer packs
the terms of all of them into its :class:`~pmp_pin.program.Program`, and a field evaluated alone
(:meth:`TermField.accumulate`) packs a program of its own terms, so both give the same numbers.
"""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from ..program import Program
from ..state import RobotState
from ..terms import Term
from .base import Field


class TermField(Field):
    """A field described by compiled terms: :meth:`terms` is its one description.

    :meth:`accumulate` evaluates the field's own one-field :class:`~pmp_pin.program.Program`
    (packed for the state it is given, again when that changes or the field's terms changed: its
    :attr:`~pmp_pin.fields.base.Field.generation`); the composer packs the terms of all such fields
    into one program instead.
    """

    _program: Program | None = None

    @abstractmethod
    def terms(self) -> list[Term]:
        """The field as compiled terms (the field must have started)."""

    def accumulate(
        self, state: RobotState, t: float, tau: np.ndarray, stiffness: np.ndarray | None = None
    ) -> None:
        """Add the terms' torque (and stiffness, when given) at the state's configuration."""
        program = self._program
        if program is None or program.state is not state or program.stale():
            program = self._program = Program(state, [self])
        if stiffness is None:
            program.add_torque(t, tau)
        else:
            program.add_linearization(t, tau, stiffness)
