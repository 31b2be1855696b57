"""Animation frames: the planned motion resampled at a fixed frame rate.

A planner records every millisecond or so; a page animates a few dozen frames per second. Frames
sit at ``k / fps`` seconds after the first sample (plus the last sample's time when it falls between
two frames); configurations are interpolated on the model's manifold (``pin.interpolate``, so a
free-flyer's quaternion stays a unit quaternion) and points linearly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import ViewerError

DEFAULT_FPS = 50.0
"""[1/s] frames per second of motion."""
MAX_FPS = 100.0
"""[1/s] the most frames per second a page holds (pages stay small)."""


@dataclass(frozen=True)
class Frames:
    """Where each animation frame falls between the recorded samples.

    Attributes:
        times: Animation time of each frame [s], from 0, shape (F,).
        index: Sample just before each frame, shape (F,).
        alpha: Fraction of the way to the next sample, in [0, 1], shape (F,).
        fps: Frame rate [1/s].
    """

    times: np.ndarray
    index: np.ndarray
    alpha: np.ndarray
    fps: float

    def __len__(self) -> int:
        return len(self.times)

    @property
    def keys(self) -> np.ndarray:
        """Frame numbers of the frames (meshcat's clip time unit: ``time * fps``)."""
        return self.times * self.fps

    @property
    def duration(self) -> float:
        """Length of the animation [s]."""
        return float(self.times[-1])

    def configurations(self, model: pin.Model, q: np.ndarray) -> np.ndarray:
        """Configurations at the frames, shape (F, nq), from samples ``q`` (N, nq)."""
        last = len(q) - 1
        out = np.empty((len(self), q.shape[1]))
        for f, (i, a) in enumerate(zip(self.index, self.alpha, strict=True)):
            out[f] = q[i] if a == 0.0 or i == last else pin.interpolate(model, q[i], q[i + 1], a)
        return out

    def points(self, x: np.ndarray) -> np.ndarray:
        """Linear interpolation of samples ``x`` (N, ...) at the frames, shape (F, ...)."""
        nxt = np.minimum(self.index + 1, len(x) - 1)
        a = self.alpha.reshape((-1,) + (1,) * (x.ndim - 1))
        return (1.0 - a) * x[self.index] + a * x[nxt]


def animation_frames(t: np.ndarray, fps: float = DEFAULT_FPS) -> Frames:
    """Frames at ``fps`` over the samples ``t``.

    Args:
        t: Sample times [s], shape (N,), increasing.
        fps: Frames per second, in (0, :data:`MAX_FPS`].

    Returns:
        The frames; a single frame when there is a single sample.

    Raises:
        ViewerError: for a frame rate outside (0, MAX_FPS].
    """
    if not (math.isfinite(fps) and 0.0 < fps <= MAX_FPS):
        raise ViewerError(f"fps must be in (0, {MAX_FPS:g}] frames per second, got {fps}")
    t = np.asarray(t, dtype=float)
    duration = float(t[-1] - t[0])
    n = math.floor(duration * fps + 1e-9)
    times = np.arange(n + 1) / fps
    if duration - times[-1] > 1e-9:
        times = np.append(times, duration)
    abs_times = t[0] + times
    index = np.clip(np.searchsorted(t, abs_times, side="right") - 1, 0, len(t) - 1)
    span = np.diff(t, append=t[-1] + 1.0)[index]
    alpha = np.clip((abs_times - t[index]) / span, 0.0, 1.0)
    snap = (alpha > 1.0 - 1e-9) & (index < len(t) - 1)  # a frame on a sample: take the sample
    index[snap] += 1
    alpha[snap] = 0.0
    alpha[alpha < 1e-9] = 0.0
    return Frames(times=times, index=index, alpha=alpha, fps=float(fps))
