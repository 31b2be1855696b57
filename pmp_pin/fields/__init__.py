"""Force fields: each maps the robot state to a joint torque of shape (nv,) and a potential.

The classes are imported on first use (PEP 562), so the config schema can read
:mod:`pmp_pin.fields.registry` without loading the fields' compiled kernels.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

_PUBLIC = {
    "ComField": ".com",
    "Field": ".base",
    "FocalField": ".focal",
    "FootAnchorField": ".feet",
    "GazeField": ".gaze",
    "RomField": ".rom",
}
"""Each public name and the module it comes from."""

__all__ = ["ComField", "Field", "FocalField", "FootAnchorField", "GazeField", "RomField"]


def __getattr__(name: str):
    """Import a public name on first use."""
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_PUBLIC})


if TYPE_CHECKING:  # the same names, for type checkers and editors
    from .base import Field
    from .com import ComField
    from .feet import FootAnchorField
    from .focal import FocalField
    from .gaze import GazeField
    from .rom import RomField
