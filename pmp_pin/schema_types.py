"""The building blocks of the config schema: strict sections, checked numbers, documented keys.

Every section of a config is a :class:`Spec` (a frozen pydantic model refusing unknown keys), and
every key is declared once with :func:`option`: its default, what it means and its unit, which the
error messages (:mod:`pmp_pin.config_messages`) and the generated ``docs/config.md``
(``tools/make_config_doc.py``) read from the model. This module imports nothing of pmp_pin's
engine, so the schema loads without numpy, Pinocchio or the compiled kernels.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field


class AtKey(ValueError):
    """A model validator's error about one of the model's keys (``key``), not the whole section."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key


def show(value: Any) -> str:
    """``repr(value)``, cut to 60 characters, for messages."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def yaml_scalar(value: Any) -> str:
    """A value as YAML writes it (``true``, ``null``) for messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return show(value)


def _not_bool(value: Any) -> Any:
    """Refuse YAML booleans where a number is expected (pydantic would read ``true`` as 1)."""
    if isinstance(value, bool):
        raise ValueError(f"must be a number, got {yaml_scalar(value)}")
    return value


Number = BeforeValidator(_not_bool)
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False), Number]
NonNegativeFloat = Annotated[float, Field(ge=0, allow_inf_nan=False), Number]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False), Number]
Axis = Literal["x", "y", "z"]


class Spec(BaseModel):
    """A config section: unknown keys, NaN and infinities are refused; the values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def option(
    default: Any, meaning: str = "", *, unit: str = "", kind: str = "", shown: str = ""
) -> Any:
    """A config key: its default, written once, with what the docs and messages say of it.

    Args:
        default: The default value (``...`` for a required key).
        meaning: What the key does (Markdown), the ``meaning`` column of ``docs/config.md``.
        unit: Its unit (``N/m``, ``s``), in the docs and in the messages of out-of-range values.
        kind: Its type in words (``number > 0``) when the annotation's reading is not the best.
        shown: Its default in words (``unset: auto for a floating base``) when the value is not.
    """
    extra: dict[str, Any] = {
        k: v for k, v in (("unit", unit), ("kind", kind), ("shown", shown)) if v
    }
    return Field(default, description=meaning or None, json_schema_extra=extra or None)


def _lookahead(value: Any) -> Any:
    """A lookahead is a number or ``auto``: say so for any other string."""
    if isinstance(value, str) and value != "auto":
        raise ValueError(f"must be a number of seconds >= 0 or 'auto', got {yaml_scalar(value)}")
    return value


Lookahead = Annotated[NonNegativeFloat | Literal["auto"] | None, BeforeValidator(_lookahead)]
"""A wall's lookahead [s]: a number, ``auto`` (the capture-point time ``sqrt(h / g)``) or unset
(``auto`` for a robot held by its feet, 0 otherwise: see :func:`pmp_pin.scenario.wall_lookahead`)."""
