"""The compiled terms: how a built-in field describes itself to the compiled program.

A field that can be compiled returns a list of terms from :meth:`Field.terms
<pmp_pin.fields.base.Field.terms>`: a frame pulled to a moving target (the focal field), walls on
joint coordinates (range of motion), walls on the edges of a support (balance) or a frame held at a
placement (the feet). :class:`~pmp_pin.program.Program` packs them into tables
(:mod:`pmp_pin.kernels.layout`) that :mod:`pmp_pin.kernels.dispatch` evaluates. This module only
names the terms and their parameters: it imports nothing of pmp_pin, so a field, the packer and the
tests can all use it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from .moving_target import MovingTarget, SequenceTarget


class Attract(NamedTuple):
    """A frame pulled along world ``axes`` to a moving target (saturated spring).

    Attributes:
        frame_id: The pulled frame.
        axes: World axes of the task (1 to 3 of 0, 1, 2), int64.
        target: A :class:`~pmp_pin.moving_target.MovingTarget` or a
            :class:`~pmp_pin.moving_target.SequenceTarget` (a sum of minimum-jerk pieces).
        stiffness: ``K_e`` [N/m].
        e_sat2: Squared error where the pull saturates [m^2] (inf: a linear spring).
        max_force: The saturated pull [N] (0 without saturation).
    """

    frame_id: int
    axes: np.ndarray
    target: MovingTarget | SequenceTarget
    stiffness: float
    e_sat2: float
    max_force: float


class Walls(NamedTuple):
    """Exponential walls on joint coordinates (see :func:`~pmp_pin.kernels.fields.joint_wall`).

    Attributes:
        idx_q: Configuration index of each walled joint, int64.
        idx_v: Velocity index of each walled joint, int64.
        mid: Middle of each joint's range [rad or m].
        inv_delta: ``1 / D`` per joint [1/rad or 1/m].
        gain_scale: ``K e^{-k/2}`` [N m].
        stiffness_scale: ``K e^{-k/2} / D`` per joint [N m/rad].
        lookahead: ``T`` [s]: the walls act on ``q + T q_dot`` (0: the paper's walls, on ``q``).
    """

    idx_q: np.ndarray
    idx_v: np.ndarray
    mid: np.ndarray
    inv_delta: np.ndarray
    gain_scale: float
    stiffness_scale: np.ndarray
    lookahead: float = 0.0


class SupportWalls(NamedTuple):
    """Walls on the edges of a support, acting at a frame or (``frame_id`` None) at the CoM.

    Attributes:
        frame_id: The frame the force acts at, or None for the CoM.
        axes: World axes of the ground coordinates (1 to 3), int64.
        normals: Outward unit normals of the edges, shape (E, len(axes)).
        offsets: Edge offsets ``b_i`` [m], shape (E,): inside when ``normals @ p <= offsets``.
        inv_delta: ``1 / D`` [1/m].
        gain: ``K`` [N].
        lookahead: ``T`` [s]: the walls act on the CoM extrapolated by ``T`` at its velocity (0:
            the paper's walls, on the CoM; ``sqrt(h / g)``: on the capture point).
    """

    frame_id: int | None
    axes: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    inv_delta: float
    gain: float
    lookahead: float = 0.0


class Anchor(NamedTuple):
    """A 6D spring holding a frame at a placement.

    Attributes:
        frame_id: The held frame.
        p0: Its anchor position in the world [m], shape (3,).
        rot0: Its anchor rotation to the world, shape (3, 3).
        k_lin: ``K_p`` [N/m].
        k_rot: ``K_r`` [N m/rad].
    """

    frame_id: int
    p0: np.ndarray
    rot0: np.ndarray
    k_lin: float
    k_rot: float


Term = Attract | Walls | SupportWalls | Anchor
"""Any compiled term."""
