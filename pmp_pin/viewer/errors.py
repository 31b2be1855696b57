"""Errors of the viewer: a run folder that cannot be re-exported, a scene that cannot be built."""

from __future__ import annotations

from ..errors import PmpError


class ViewerError(PmpError):
    """A scene cannot be exported: inconsistent arrays, missing meshcat, unwritable page."""


class RunDirError(ViewerError):
    """A saved run folder is missing, incomplete or unreadable (``pmp-pin view``)."""
