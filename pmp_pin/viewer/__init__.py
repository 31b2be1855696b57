"""Offline, animated Meshcat scenes of a planned motion: one self-contained HTML file.

No server, no port, no network: the viewer's commands are recorded through a window object
(:mod:`~pmp_pin.viewer.recorder`) and replayed by a page that inlines meshcat's bundled viewer
(:mod:`~pmp_pin.viewer.page`). The layout is the pipeline:

- :mod:`~pmp_pin.viewer.data` -- the arrays of a motion (from a run or a run folder);
- :mod:`~pmp_pin.viewer.frames` -- resampling to animation frames (at most 100 per second);
- :mod:`~pmp_pin.viewer.robot_nodes` -- the robot's visuals, posed unscaled with a separate scale
  (mirrored meshes stay mirrored);
- :mod:`~pmp_pin.viewer.overlays` -- target, paths, CoM ground projection, support;
- :mod:`~pmp_pin.viewer.scene` -- all of it as recorded commands with one looping animation;
- :mod:`~pmp_pin.viewer.page` -- the HTML page;
- :mod:`~pmp_pin.viewer.export` -- :func:`export_scene`, :func:`export_run_dir`, :func:`export`.
"""

from .data import SceneData
from .errors import RunDirError, ViewerError
from .export import ExportReport, export, export_run_dir, export_scene
from .frames import DEFAULT_FPS, MAX_FPS
from .scene import Scene, build_scene

__all__ = [
    "DEFAULT_FPS",
    "MAX_FPS",
    "ExportReport",
    "RunDirError",
    "Scene",
    "SceneData",
    "ViewerError",
    "build_scene",
    "export",
    "export_run_dir",
    "export_scene",
]
