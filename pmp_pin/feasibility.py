"""Dynamic feasibility of a planned motion: balance (ZMP), friction, normal force, actuator effort.

The kinematic plan keeps the CoM's ground projection inside the support; these metrics say whether
a robot could actually perform it, from the inverse dynamics of the plan
(:func:`pmp_pin.dynamics.torque_profile`):

``zmp_min_margin_m``
    Smallest signed distance [m] of the ZMP (the whole-body centre of pressure) to the support
    boundary, over the samples where the ground pushes up (negative: the feet would tip). The ZMP
    is the point of the ground plane ``z = h`` where the ground wrench ``[F; M]`` (moments about
    the world origin) has no horizontal moment: ``x = (h F_x - M_y) / F_z``,
    ``y = (M_x + h F_y) / F_z``. ``h`` is the sole plane's height (the contact frames' mean height;
    for a fixed-base body, the bottom of its root link's collision geometry, else 0). The support
    is the convex hull of the soles (floating base, without ``support.margin``), or for a planar
    fixed-base body the interval ``support.com_interval`` (its foot) along its support axis.
``friction_max_ratio``
    Largest ``|F_t| / F_n`` of the total ground reaction (horizontal over vertical force).
``friction_max_ratio_feet``
    ``{foot frame: largest |f_t| / f_n}`` of each foot's wrench after the distribution in the
    contact wrench cones (:mod:`pmp_pin.contact`), in the foot's contact frame, over the samples
    where that distribution exists (None if none); an unloaded foot counts 0. For a fixed-base
    body, its root link with the total reaction.
``normal_force_min_n``
    Smallest vertical ground reaction ``F_z`` [N] (``normal_force_min_n_feet``: per foot, over the
    same samples as ``friction_max_ratio_feet``).
``effort_max_ratio``, ``effort_limiting_joint``
    Largest ``|tau_i| / tau_max,i`` over the actuated dofs with a URDF effort limit
    (``model.effortLimit``: finite and > 0; others are skipped), and the dof where it occurs.
``contact_infeasible_samples``
    Floating base: samples where no wrench in the feet's cones balances the base.
``dynamically_feasible``, ``dynamic_violations``
    Feasible when ``F_z > 0``, the ZMP margin >= 0, ``friction_max_ratio <= support.friction``,
    the cones balance every sample and ``effort_max_ratio <= 1``; otherwise the causes, in the
    order ``normal_force``, ``zmp``, ``friction``, ``contact``, ``effort:<dof>`` (``contact`` only
    when the totals pass but the split in the cones does not).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .dynamics import TorqueProfile
from .support import Support

DYNAMICS_KEYS = (
    "zmp_min_margin_m",
    "zmp_min_margin_time_s",
    "friction_max_ratio",
    "friction_max_ratio_time_s",
    "friction_max_ratio_feet",
    "normal_force_min_n",
    "normal_force_min_n_feet",
    "effort_max_ratio",
    "effort_max_ratio_time_s",
    "effort_limiting_joint",
    "contact_infeasible_samples",
    "dynamically_feasible",
    "dynamic_violations",
)
"""The metrics of :meth:`Dynamics.metrics` (also under ``initial_dynamics`` after adaptation)."""
CAUSES = ("normal_force", "zmp", "friction", "contact", "effort")
"""Order of the causes in ``dynamic_violations`` (the first names ``limiting``)."""


def zmp_on_ground(wrench: np.ndarray, height: np.ndarray | float) -> np.ndarray:
    """Points of the plane ``z = height`` where ground wrenches have no horizontal moment.

    Args:
        wrench: ``[F; M]`` [N, N m], moments about the world origin, shape (N, 6).
        height: The plane's height [m], scalar or shape (N,).

    Returns:
        ``(x, y, z)`` [m], shape (N, 3): ``x = (h F_x - M_y) / F_z``, ``y = (M_x + h F_y) / F_z``
        (non-finite where ``F_z = 0``).
    """
    w = np.atleast_2d(np.asarray(wrench, dtype=float))
    h = np.broadcast_to(np.asarray(height, dtype=float), (len(w),))
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (h * w[:, 0] - w[:, 4]) / w[:, 2]
        y = (w[:, 3] + h * w[:, 1]) / w[:, 2]
    return np.column_stack([x, y, h])


def _nanmax(x: np.ndarray) -> tuple[float | None, int]:
    """Largest finite value and its index (None, -1 when there is none)."""
    x = np.asarray(x, dtype=float)
    ok = np.isfinite(x)
    if not ok.any():
        return None, -1
    i = int(np.flatnonzero(ok)[np.argmax(x[ok])])
    return float(x[i]), i


@dataclass
class Dynamics:
    """Per-sample feasibility of a plan, and its metrics.

    Attributes:
        t: Sample times [s], shape (N,).
        friction: The ground's friction coefficient ``mu``.
        support: The ZMP's support region (None: no support known).
        ground_height: Height of the sole plane [m], shape (N,).
        normal_force: Vertical ground reaction ``F_z`` [N], shape (N,), or None (no ground).
        friction_ratio: ``|F_t| / F_n`` of the total reaction, shape (N,) (NaN where F_n <= 0).
        zmp: ZMP in the support's ground coordinates [m], shape (N, dim) (NaN where F_n <= 0).
        zmp_margin: Signed distance of the ZMP to the support boundary [m], shape (N,).
        feet_normal_force: Per foot frame, its normal force [N], shape (N,).
        feet_friction_ratio: Per foot frame, its ``|f_t| / f_n``, shape (N,).
        contact_feasible: Whether the feet's cones balance each sample, shape (N,), or None.
        effort_ratio: ``|tau_i| / tau_max,i`` of the limited dofs, shape (N, L), or None.
        effort_names: Names of those dofs.
        no_support: A floating base that nothing holds (no feet).
    """

    t: np.ndarray
    friction: float
    support: Support | None = None
    ground_height: np.ndarray | None = None
    normal_force: np.ndarray | None = None
    friction_ratio: np.ndarray | None = None
    zmp: np.ndarray | None = None
    zmp_margin: np.ndarray | None = None
    feet_normal_force: dict[str, np.ndarray] = field(default_factory=dict)
    feet_friction_ratio: dict[str, np.ndarray] = field(default_factory=dict)
    contact_feasible: np.ndarray | None = None
    effort_ratio: np.ndarray | None = None
    effort_names: tuple[str, ...] = ()
    no_support: bool = False

    def metrics(self) -> dict:
        """The metrics of the run contract (see the module docstring), JSON-ready."""
        t0 = float(self.t[0])
        out: dict = dict.fromkeys(DYNAMICS_KEYS)
        out["friction_max_ratio_feet"] = {}
        out["normal_force_min_n_feet"] = {}
        if self.zmp_margin is not None:
            low, i = _nanmax(-self.zmp_margin)
            if low is not None:
                out["zmp_min_margin_m"] = -low
                out["zmp_min_margin_time_s"] = float(self.t[i]) - t0
        if self.normal_force is not None and self.friction_ratio is not None:
            out["normal_force_min_n"] = float(self.normal_force.min())
            top, i = _nanmax(self.friction_ratio)
            if top is not None:
                out["friction_max_ratio"] = top
                out["friction_max_ratio_time_s"] = float(self.t[i]) - t0
        for name, ratio in self.feet_friction_ratio.items():
            out["friction_max_ratio_feet"][name] = _nanmax(ratio)[0]
        for name, force in self.feet_normal_force.items():
            low, _ = _nanmax(-force)
            out["normal_force_min_n_feet"][name] = None if low is None else -low
        if self.contact_feasible is not None:
            out["contact_infeasible_samples"] = int(np.count_nonzero(~self.contact_feasible))
        if self.effort_ratio is not None:
            per_dof = self.effort_ratio.max(axis=0)
            j = int(np.argmax(per_dof))
            out["effort_max_ratio"] = float(per_dof[j])
            out["effort_limiting_joint"] = self.effort_names[j]
            out["effort_max_ratio_time_s"] = (
                float(self.t[int(np.argmax(self.effort_ratio[:, j]))]) - t0
            )
        violations = self.violations(out)
        out["dynamic_violations"] = violations
        out["dynamically_feasible"] = not violations
        return out

    def violations(self, m: dict) -> list[str]:
        """The causes of infeasibility found in metrics ``m``, in the order of :data:`CAUSES`."""
        found = []
        if self.no_support:
            found.append("contact")
        if m["normal_force_min_n"] is not None and m["normal_force_min_n"] <= 0:
            found.append("normal_force")
        if m["zmp_min_margin_m"] is not None and m["zmp_min_margin_m"] < 0:
            found.append("zmp")
        if m["friction_max_ratio"] is not None and m["friction_max_ratio"] > self.friction:
            found.append("friction")
        if m["contact_infeasible_samples"] and not found:
            found.append("contact")
        if m["effort_max_ratio"] is not None and m["effort_max_ratio"] > 1:
            found.append(f"effort:{m['effort_limiting_joint']}")
        return found


def zmp_support(scenario, torques: TorqueProfile) -> Support | None:
    """The ZMP's support region: the foot interval (planar) or the soles' hull.

    The hull is that of the feet's sole outlines (before the QP's simplification) placed at the
    plan's first sample, on the ground (world xy). Unlike the CoM field's support,
    ``support.margin`` is not taken off: this is the physical foot.
    """
    spec = scenario.config.spec.support
    if spec is None:
        return None
    if spec.com_interval is not None:
        lo, hi = spec.com_interval
        return Support.interval(scenario.robot.task_axes[0], lo, hi)
    if torques.contacts is None:
        return None
    points = []
    for i, s in enumerate(torques.surfaces):
        local = np.column_stack([s.outline, np.zeros(len(s.outline))])
        rotation, origin = torques.contacts.rotation[0, i], torques.contacts.origin[0, i]
        points.append((local @ rotation.T + origin)[:, :2])
    return _polygon(np.ascontiguousarray(np.vstack(points).round(9)).tobytes())


@functools.lru_cache(maxsize=64)
def _polygon(points: bytes) -> Support:
    """The convex hull of ground points given as float64 bytes.

    Cached: the held feet give the same hull in every plan of a scenario.
    """
    return Support.polygon(np.frombuffer(points).reshape(-1, 2), axes=(0, 1))


def _fixed_sole_height(scenario) -> float:
    """Height of a fixed-base body's sole plane [m] (its root contact surface, else 0)."""
    if not scenario.surfaces:
        return 0.0
    from .state import RobotState

    surface = scenario.surfaces[0]
    state = RobotState(scenario.robot, with_com=False)
    oMc = state.frame_placement(surface.frame_id) * surface.foot_M_contact
    return float(oMc.translation[2])


def dynamics_profile(scenario, torques: TorqueProfile) -> Dynamics:
    """Feasibility of a plan from its inverse dynamics.

    Args:
        scenario: The scenario (robot, support, friction, the root's contact surface).
        torques: The plan's torques (with its ground wrench and contact split).

    Returns:
        The per-sample series and metrics.
    """
    robot = scenario.robot
    t = torques.t
    dyn = Dynamics(t=t, friction=float(scenario.friction))
    limit = np.asarray(robot.model.effortLimit)[robot.actuated_v_idx]
    limited = np.isfinite(limit) & (limit > 0)
    if np.any(limited):
        dyn.effort_ratio = np.abs(torques.tau[:, limited]) / limit[limited]
        dyn.effort_names = tuple(np.array(torques.names)[limited])
    has_ground = (robot.floating_base and bool(torques.surfaces)) or (
        not robot.floating_base and scenario.config.spec.support is not None
    )
    if robot.floating_base and not torques.surfaces:
        dyn.no_support = True
    if not has_ground or torques.ground_wrench is None:
        return dyn
    wrench = torques.ground_wrench
    force = wrench[:, :3]
    f_n = force[:, 2]
    up = f_n > 0
    if torques.contacts is not None:
        height = torques.contacts.origin[..., 2].mean(axis=1)
    else:
        height = np.full(len(t), _fixed_sole_height(scenario))
    dyn.ground_height = height
    dyn.normal_force = f_n
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.hypot(force[:, 0], force[:, 1]) / f_n
    zmp = zmp_on_ground(wrench, height)
    dyn.friction_ratio = np.where(up, ratio, np.nan)
    support = zmp_support(scenario, torques)
    dyn.support = support
    if support is not None:
        ground = np.where(up[:, None], zmp[:, list(support.axes)], np.nan)
        dyn.zmp = ground
        margin = np.full(len(t), np.nan)
        margin[up] = support.signed_distance(ground[up])
        dyn.zmp_margin = margin
    if torques.contacts is not None:
        w = torques.contacts.wrench_contact
        dyn.contact_feasible = torques.contacts.feasible
        scale = 1e-9 * max(float(np.abs(f_n).max()), 1.0)
        ok = torques.contacts.feasible
        for i, s in enumerate(torques.surfaces):  # over the samples with a split in the cones
            fn, ft = w[:, i, 2], np.hypot(w[:, i, 0], w[:, i, 1])
            dyn.feet_normal_force[s.frame] = np.where(ok, fn, np.nan)
            with np.errstate(divide="ignore", invalid="ignore"):  # an unloaded foot counts 0
                ratio = np.where(fn > scale, ft / fn, 0.0)
            dyn.feet_friction_ratio[s.frame] = np.where(ok, ratio, np.nan)
    elif scenario.surfaces:  # a fixed base on its root link: the foot carries everything
        name = scenario.surfaces[0].frame
        dyn.feet_normal_force[name] = f_n
        dyn.feet_friction_ratio[name] = np.where(up, ratio, 0.0)
    return dyn
