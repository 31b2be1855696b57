"""Checks of the public API's arguments: numbers, vectors and name lists, refused with a PmpError.

The YAML layer validates a config before the engine sees it; code that calls the engine directly
gets the same care from these helpers: a bad argument raises a :class:`~pmp_pin.errors.PmpError`
subclass naming the argument, its unit and the value, never a bare ``ValueError`` or ``TypeError``
from deep inside NumPy or Pinocchio.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .errors import ModelError, PmpError

_REAL = (int, float, np.integer, np.floating)


def number(
    name: str,
    value: object,
    unit: str = "",
    *,
    error: type[PmpError] = ModelError,
    positive: bool = False,
    minimum: float | None = None,
) -> float:
    """``value`` as a finite float.

    Args:
        name: What the message calls it.
        value: The argument.
        unit: Its unit, for the message (``s``, ``N/m``).
        error: The error class raised.
        positive: Require ``value > 0``.
        minimum: Require ``value >= minimum``.

    Raises:
        PmpError: (``error``) for a boolean, a non-number, a non-finite or out-of-range value.
    """
    unit_text = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, _REAL):
        raise error(f"{name} must be a number{unit_text and f' [{unit}]'}, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise error(f"{name} must be a finite number{unit_text and f' [{unit}]'}, got {out}")
    if positive and not out > 0:
        raise error(f"{name} must be > 0{unit_text}, got {out:g}")
    if minimum is not None and out < minimum:
        raise error(f"{name} must be >= {minimum:g}{unit_text}, got {out:g}")
    return out


def vector(
    name: str, value: object, size: int | None = None, *, error: type[PmpError] = ModelError
) -> np.ndarray:
    """``value`` as a finite 1-D float array (of ``size`` entries when given), a copy.

    Raises:
        PmpError: (``error``) for a non-numeric value, another shape, or a non-finite entry.
    """
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} must be a list of numbers, got {value!r} ({exc})") from None
    wanted = (size,) if size is not None else None
    if out.ndim != 1 or (wanted is not None and out.shape != wanted):
        expected = f"{size} numbers" if size is not None else "a flat list of numbers"
        raise error(f"{name} must be {expected}, got shape {out.shape}")
    if not np.all(np.isfinite(out)):
        raise error(f"{name} must be finite, got {out}")
    return out


def names(name: str, value: object, *, error: type[PmpError] = ModelError) -> list[str]:
    """``value`` as a list of names (a single string is refused: ``"elbow"`` is not a list).

    Raises:
        PmpError: (``error``) for a string, a non-iterable or a non-string item.
    """
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise error(f"{name} must be a list of names, got {value!r}")
    out = list(value)
    bad = [v for v in out if not isinstance(v, str)]
    if bad:
        raise error(f"{name} must be a list of names, got {bad[0]!r} in it")
    return out
