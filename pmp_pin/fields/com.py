"""The balance field (eqs. 10-11): keep the CoM's ground projection inside the support.

For a support of half-planes ``n_i . p <= b_i`` (see :mod:`pmp_pin.support`) with distances
``d_i = b_i - n_i . p_com`` the force in the ground plane is

    F_c = -K_com sum_i exp(-d_i / D) n_i,     D = width / k,

which for the planar interval ``[y_min, y_max]`` is the paper's eq. 10 with the sign that pushes the
CoM back toward the middle: ``F_c = -K_com`` at ``y_max`` and ``+K_com`` at ``y_min``. Its potential
is ``U = K_com D sum_i exp(-d_i / D)``. The force acts at a chosen frame (the paper: the centre of the
pelvis, ``tau = J_c^T F_c``, which is not the gradient of U) or at the CoM itself
(``tau = J_com^T F_c = -dU/dq``).

With a ``lookahead`` ``T > 0`` [s] the walls act on the CoM extrapolated at its velocity,
``xi = c + T c_dot`` with ``c_dot = J_com q_dot`` (``state.velocity``). With ``T = sqrt(h / g)``
(:func:`capture_time`; ``h`` the CoM height) ``xi`` is the capture point of the linear inverted
pendulum, the *extrapolated centre of mass* of Hof et al. (2005): a body whose ``xi`` stays inside
its support can stop without stepping. The field then brakes a CoM moving toward an edge about
``T |c_dot|`` before it, over about ``T``, instead of within a few wall lengths ``D`` (which takes
``D / |c_dot|`` and decelerates by up to ``|c_dot|^2 / (4 D)``, the whole body's mass at once). At rest
``xi = c``: the paper's field; ``T = 0`` (default) is the paper's.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .. import terms
from ..checks import number
from ..errors import ModelError, TaskError
from ..robot import Robot
from ..state import RobotState
from ..support import Support
from .base import Field, Samples
from .compiled import TermField
from .registry import ComSpec, default

if TYPE_CHECKING:
    from ..scenario import BuildContext

DEFAULT_GAIN: float = default(ComSpec, "gain")
"""``K_com`` [N] (paper)."""
DEFAULT_SHARPNESS: float = default(ComSpec, "sharpness")
"""``k`` (paper): the wall length is the support's width / k."""


def capture_time(height: float, gravity: float = 9.81) -> float:
    """The linear inverted pendulum's time constant ``sqrt(h / g)`` [s].

    Args:
        height: CoM height above the ground [m] (> 0).
        gravity: [m/s^2].

    Raises:
        ModelError: for a CoM not above the ground.
    """
    if not height > 0:
        raise ModelError(
            f"the CoM must be above the ground for a capture-point lookahead, got {height} m"
        )
    return float(np.sqrt(height / gravity))


class ComField(TermField):
    """Repel the CoM's ground projection from the edges of the support.

    Args:
        robot: The robot.
        support: The support region, or a function giving it from the start state (a humanoid's
            feet polygon).
        gain: ``K_com`` [N].
        sharpness: ``k`` (> 0).
        frame: Frame where the force acts (default: the CoM itself).
        lookahead: ``T`` [s] (>= 0): the walls act on ``c + T c_dot`` (0: on the CoM, the paper;
            :func:`capture_time`: on the capture point).
        name: Field name.
    """

    needs_com = True

    def __init__(
        self,
        robot: Robot,
        support: Support | Callable[[RobotState], Support],
        *,
        gain: float = DEFAULT_GAIN,
        sharpness: float = DEFAULT_SHARPNESS,
        frame: str | None = None,
        lookahead: float = 0.0,
        name: str = "com",
    ):
        if not (isinstance(support, Support) or callable(support)):
            raise ModelError(
                f"support must be a pmp_pin.Support (or a function of the start state giving "
                f"one), got {support!r}"
            )
        self.lookahead = number("com lookahead", lookahead, "s", minimum=0.0)
        self.name = name
        self.gain = number("com gain", gain, "N", positive=True)
        self.sharpness = number("com sharpness", sharpness, positive=True)
        self.frame = frame
        self.frame_id = None if frame is None else robot.frame_id(frame)
        # At the CoM the stiffness is J_com^T H J_com (symmetric); at a frame J_c^T H J_com is not.
        self.symmetric_stiffness = frame is None
        self._support_source = None if isinstance(support, Support) else support
        self.support: Support | None = support if isinstance(support, Support) else None
        if self.support is not None:
            self._set_support(self.support)

    def _set_support(self, support: Support) -> None:
        self.support = support
        self.delta = support.width / self.sharpness
        self._inv_delta = 1.0 / self.delta
        axes = list(support.axes)
        contiguous = axes == list(range(axes[0], axes[0] + len(axes)))
        self._rows = slice(axes[0], axes[-1] + 1) if contiguous else np.array(axes)
        self._axes = np.array(axes, dtype=np.int64)
        self._normals = np.ascontiguousarray(support.normals, dtype=float)
        self._offsets = np.ascontiguousarray(support.offsets, dtype=float)
        self._interval = None
        if support.dim == 1:
            lo, hi = float(support.vertices[0, 0]), float(support.vertices[1, 0])
            self._interval = (lo, hi, support.axes[0])

    def start(self, state: RobotState, t0: float) -> None:
        """Build the support from the first start state when it was given as a function."""
        if self.support is None and self._support_source is not None:
            support = self._support_source(state)
            if not isinstance(support, Support):
                raise ModelError(f"the support function gave {support!r}, not a pmp_pin.Support")
            self._set_support(support)
            self.generation += 1

    # ------------------------------------------------------------------ field
    def ground_com(self, state: RobotState) -> np.ndarray:
        """CoM in ground coordinates [m]."""
        return state.view_com()[self._rows].copy()

    def ground_point(self, state: RobotState) -> np.ndarray:
        """The point the walls act on, in ground coordinates [m].

        The CoM extrapolated by the lookahead at the flow's velocity (the capture point), or the
        CoM itself without one.
        """
        ground = state.view_com()[self._rows]
        if self.lookahead:
            ground = ground + self.lookahead * (
                state.view_com_jacobian()[self._rows] @ state.velocity
            )
        return ground

    def _weights(self, state: RobotState) -> np.ndarray:
        ground = self.ground_point(state)
        return np.exp((ground @ self._normals.T - self._offsets) * self._inv_delta)

    def force(self, state: RobotState) -> np.ndarray:
        """``F_c`` [N] in ground coordinates, pointing into the support (from :meth:`ground_point`)."""
        return -self.gain * (self._weights(state) @ self._known().normals)

    def _known(self) -> Support:
        """The support (given, or built at the first start)."""
        if self.support is None:
            raise self.not_started()
        return self.support

    def terms(self) -> list[terms.Term]:
        """The support's walls, at the frame or at the CoM (the support must be known)."""
        self._known()
        return [
            terms.SupportWalls(
                self.frame_id,
                self._axes,
                self._normals,
                self._offsets,
                self._inv_delta,
                self.gain,
                self.lookahead,
            )
        ]

    def potential(self, state: RobotState, t: float) -> float:
        """``K_com D sum_i exp(-d_i / D)`` [J] (``d_i`` of :meth:`ground_point`)."""
        return float(self.gain * self.delta * self._weights(state).sum())

    def margin(self, state: RobotState) -> float:
        """Signed distance of the CoM's ground projection to the support boundary [m]."""
        return float(self.margins(state.view_com()[None])[0])

    def margins(self, com: np.ndarray) -> np.ndarray:
        """:meth:`margin` for many CoM positions [m].

        Args:
            com: World CoM positions, shape (N, 3).

        Returns:
            Signed distances to the support boundary, shape (N,).
        """
        com = np.asarray(com, dtype=float)
        if self._interval is not None:
            lo, hi, axis = self._interval
            y = com[:, axis]
            return np.minimum(y - lo, hi - y)
        return np.asarray(self._known().signed_distance(com[:, self._axes]), dtype=float)

    # ------------------------------------------------------------------ plan hooks (Field)
    def check_start(self, state: RobotState) -> None:
        """Refuse a start posture whose CoM's ground projection lies outside the support."""
        if self.support is None:
            return
        margin = self.margin(state)
        if margin < 0:
            com = self.ground_com(state)
            raise TaskError(
                f"start posture has its CoM outside the support: CoM at "
                f"{np.array2string(com, precision=3)} m, support {self.support.describe()} "
                f"({-1000 * margin:.1f} mm outside); change robot.posture",
                key="robot.posture",
            )

    def sample_series(self, samples: Samples) -> dict[str, np.ndarray]:
        """``com_margin``: :meth:`margins` of the sampled CoM [m], shape (N,)."""
        return {"com_margin": self.margins(samples.com)}

    def limit_label(self, state: RobotState, t: float, pull: np.ndarray) -> str:
        """``com`` (the run contract's label of the balance walls)."""
        return "com"


def from_spec(spec: ComSpec, ctx: BuildContext) -> list[Field]:
    """``fields.com``: the balance walls of ``support:`` (none without a support).

    The field is the role ``com`` of the context.
    """
    sup = ctx.config.spec.support
    if sup is None:
        return []
    support = ctx.support
    lookahead = ctx.lookahead(spec.lookahead, "fields.com.lookahead")
    with ctx.at("fields.com"):
        made: list[Field] = [
            ComField(
                ctx.robot,
                support,
                gain=spec.gain,
                sharpness=spec.sharpness,
                frame=sup.com_frame,
                lookahead=lookahead,
            )
        ]
    ctx.roles["com"] = made
    return made
