"""Record meshcat commands without a server: a window object that keeps packed commands.

``meshcat.Visualizer(window=...)`` starts no process and opens no port when it is given a window;
every ``vis[path].set_object / set_transform / set_property / set_animation`` call (and Pinocchio's
``MeshcatVisualizer``, which only uses those and ``window.send``) ends in ``window.send(command)``.
:class:`RecordingWindow` keeps each command lowered and msgpack-packed, exactly the bytes the
viewer's JavaScript ``handle_command_bytearray`` expects.
"""

from __future__ import annotations

import re
import warnings
from types import ModuleType

from .errors import ViewerError


def import_meshcat() -> ModuleType:
    """Import meshcat with its zmq DeprecationWarning silenced.

    Raises:
        ViewerError: when meshcat is not installed (it is in the ``viz`` extra).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        try:
            import meshcat
            import meshcat.animation
            import meshcat.geometry
        except ImportError as exc:
            raise ViewerError(
                f"the viewer needs meshcat ({exc}); install it with pip install pmp-pin[viz]"
            ) from exc
    return meshcat


DEPRECATED_MESH = "_meshfile"
"""meshcat's Python still names a mesh geometry ``_meshfile``, which its JavaScript converts to
``_meshfile_geometry`` with a console warning per mesh (47 for Talos): recorded as the new name."""
MESH_GEOMETRY = "_meshfile_geometry"

UUID = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")
"""A three.js object id (meshcat draws a random one per object)."""


class RecordingWindow:
    """A meshcat window that records commands instead of sending them to a server.

    meshcat gives every object a random uuid; the window renames them ``0...01``, ``0...02``, ... in
    the order it meets them, so the same scene always records the same bytes. A mesh geometry goes
    under its current type name (:data:`MESH_GEOMETRY`), not the deprecated one.

    Attributes:
        commands: The packed commands, in the order they were sent.
        entries: ``(type, path)`` of each command, e.g. ``("set_object", "/meshcat/...")``.
    """

    def __init__(self):
        self.commands: list[bytes] = []
        self.entries: list[tuple[str, str]] = []
        self._uuids: dict[str, str] = {}

    def send(self, command) -> None:
        """Keep ``command`` lowered and msgpack-packed."""
        import umsgpack

        data = self._rename(command.lower())
        self.commands.append(umsgpack.packb(data))
        self.entries.append((str(data.get("type", "")), str(data.get("path", ""))))

    def _rename(self, value):
        if isinstance(value, str):
            if len(value) == 36 and UUID.fullmatch(value):
                if value not in self._uuids:
                    self._uuids[value] = f"00000000-0000-4000-8000-{len(self._uuids) + 1:012x}"
                return self._uuids[value]
            return value
        if isinstance(value, dict):
            out = {k: self._rename(v) for k, v in value.items()}
            if out.get("type") == DEPRECATED_MESH:  # what the viewer would convert it to
                out["type"] = MESH_GEOMETRY
            return out
        if isinstance(value, list | tuple):
            return [self._rename(v) for v in value]
        return value

    def visualizer(self):
        """A ``meshcat.Visualizer`` at ``/meshcat`` that records into this window."""
        meshcat = import_meshcat()
        return meshcat.Visualizer(window=self)

    @property
    def nbytes(self) -> int:
        """Total size of the packed commands [bytes]."""
        return sum(len(c) for c in self.commands)

    def __len__(self) -> int:
        return len(self.commands)
