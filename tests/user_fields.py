"""Fields of a user's own, named from YAML by ``fields.<name>.type`` (tests/test_user_fields.py).

The tests put this folder on ``sys.path`` (pytest does, for the modules beside ``conftest.py``), so
a config names them ``user_fields:Floor``.
"""

from __future__ import annotations

import numpy as np

import pmp_pin as pp


class Floor(pp.Field):
    """A floor under a frame: a spring pushes it up when it is below ``height`` (world z).

    ``U = k (height - z)^2 / 2`` below the floor, 0 above it; ``tau = J_z^T k (height - z)``.

    Args:
        robot: The robot.
        height: The floor's height [m] in the world.
        stiffness: Its spring constant [N/m].
        frame: The frame it holds up (default: the robot's end-effector).
    """

    symmetric_stiffness = True

    def __init__(self, robot, *, height, stiffness=2.0e4, frame=None):
        if not stiffness > 0:
            raise ValueError(f"stiffness must be > 0 N/m, got {stiffness}")
        self.height = float(height)
        self.stiffness = float(stiffness)
        self.frame_id = robot.frame_id(frame) if frame is not None else robot.ee_frame_id

    def _depth(self, state):
        return self.height - float(state.view_translation(self.frame_id)[2])

    def accumulate(self, state, t, tau, stiffness=None):
        depth = self._depth(state)
        if depth <= 0:
            return
        j_z = state.frame_jacobian(self.frame_id)[2]
        tau += self.stiffness * depth * j_z
        if stiffness is not None:
            stiffness += self.stiffness * np.outer(j_z, j_z)

    def potential(self, state, t):
        depth = self._depth(state)
        return 0.5 * self.stiffness * depth**2 if depth > 0 else 0.0


class Broken(pp.Field):
    """A field whose constructor always fails (the error of a bad parameter)."""

    def __init__(self, robot, **params):
        raise RuntimeError("this field cannot be built")

    def accumulate(self, state, t, tau, stiffness=None):  # pragma: no cover - never built
        pass

    def potential(self, state, t):  # pragma: no cover - never built
        return 0.0


NOT_A_FIELD = 3
"""Named by a config as a class: refused."""
