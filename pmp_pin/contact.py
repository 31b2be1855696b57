"""Contact wrench cones of flat soles, and the least-squares split of a ground wrench between them.

A foot standing flat on the ground can push with any wrench of its *contact wrench cone*: the sum of
Coulomb friction cones at the points of its sole. For a convex sole it is the sum of the cones at the
sole's corners (Caron, Pham & Nakamura 2015, "Stability of surface contacts for humanoid robots:
closed-form formulae of the contact wrench cone for rectangular support areas"). Each Coulomb cone is
linearised by the pyramid of :data:`FRICTION_FACES` faces *inscribed* in it (its edges on the cone),
so a wrench of the linearised cone is always physically feasible: the pyramid is conservative by at
most ``1 - cos(pi / FRICTION_FACES)`` of ``mu`` (7.6 % for 8 faces). The cone in face form,
``faces @ [f; tau] <= 0`` with the wrench ``[f; tau]`` at the contact frame's origin in its axes,
contains at once the unilateral normal force, friction, the CoP inside the sole polygon and the
bounded yaw torque; it is computed once per foot with Qhull (the facets of the hull of the cone's
edges and its apex) and only rotated to the world per sample.

:class:`WrenchDistributor` shares a total ground wrench between the feet (a small QP per sample,
DAQP, warm-started along the motion; a sample on the last sample's active set is one linear solve
certified by the KKT conditions): the base's Newton-Euler equation holds exactly, each foot's
wrench lies in its cone, and the wrenches are as small as possible (``sum_i |f_i|^2 +
|tau_i|^2 / r_i^2``, ``r_i`` the sole's size).
When no wrench in the cones balances the base, the sample is marked infeasible and keeps the
smallest balancing wrenches (cones ignored), so the torques stay those the planned motion needs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import ModelError
from .hulls import HullError, convex_hull

FRICTION_FACES = 8
"""Faces of the friction pyramid inscribed in each Coulomb cone (``mu cos(pi/8) = 0.92 mu``)."""
SOLE_SIMPLIFY = 3.0e-3
"""[m] a sole corner closer than this to the line through its neighbours is dropped (the cone's
size grows with the corners; dropping a corner only shrinks the sole, so the cone stays inside)."""
DEFAULT_FRICTION = 0.7
"""Coulomb friction coefficient of the ground (``support.friction``)."""


# ---------------------------------------------------------------------------------- geometry
def simplify_polygon(corners: np.ndarray, tolerance: float = SOLE_SIMPLIFY) -> np.ndarray:
    """Drop the corners of a convex polygon that lie within ``tolerance`` of their neighbours' chord.

    Args:
        corners: Convex polygon, counter-clockwise, shape (K, 2) [m].
        tolerance: Largest distance of a dropped corner to the chord [m].

    Returns:
        The corners kept (at least 3), in order; the polygon is inside the original one.
    """
    pts = [np.asarray(c, dtype=float) for c in corners]
    while len(pts) > 3:
        best, where = np.inf, -1
        for i in range(len(pts)):
            a, b, c = pts[i - 1], pts[i], pts[(i + 1) % len(pts)]
            chord = c - a
            dist = abs(chord[0] * (b - a)[1] - chord[1] * (b - a)[0]) / np.linalg.norm(chord)
            if dist < best:
                best, where = dist, i
        if best > tolerance:
            break
        pts.pop(where)
    return np.array(pts)


def friction_pyramid(friction: float, faces: int = FRICTION_FACES) -> np.ndarray:
    """Edges of the pyramid inscribed in the Coulomb cone ``|f_t| <= mu f_n``, shape (faces, 3).

    Each edge ``(mu cos a, mu sin a, 1)`` lies on the cone (normal force 1 [N]).
    """
    if not (np.isfinite(friction) and friction > 0):
        raise ModelError(f"friction coefficient must be > 0, got {friction}")
    angle = 2 * np.pi * np.arange(faces) / faces
    return np.column_stack([friction * np.cos(angle), friction * np.sin(angle), np.ones(faces)])


def cone_faces(corners: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Face form of the contact wrench cone of a flat sole.

    The cone is spanned by the wrenches ``[g; p x g]`` of every friction-cone edge ``g`` (contact
    frame, z normal to the sole) at every corner ``p = (x, y, 0)``; its faces are the facets through
    the apex of the convex hull of the apex and those edges.

    Args:
        corners: Sole polygon in the contact frame's xy plane, shape (K, 2) [m], K >= 3.
        edges: Friction-cone edges, shape (E, 3) (:func:`friction_pyramid`).

    Returns:
        Unit face normals ``A``, shape (M, 6): a wrench ``w = [f; tau]`` (at the contact frame's
        origin, in its axes) is in the cone iff ``A @ w <= 0``.

    Raises:
        ModelError: when the sole has no area (the cone is not 6-dimensional).
    """
    p = np.column_stack([np.asarray(corners, dtype=float), np.zeros(len(corners))])
    g = np.broadcast_to(edges, (len(p), *edges.shape))
    rays = np.concatenate([g, np.cross(p[:, None, :], g)], axis=2).reshape(-1, 6)
    rays /= np.linalg.norm(rays, axis=1)[:, None]
    try:
        hull = convex_hull(np.vstack([np.zeros(6), rays]))
    except HullError as exc:
        raise ModelError("a sole polygon without area has no 6D contact wrench cone") from exc
    normals, offsets = hull.equations[:, :6], hull.equations[:, 6]
    through_apex = np.abs(offsets) < 1e-9
    faces = normals[through_apex] / np.linalg.norm(normals[through_apex], axis=1)[:, None]
    same = faces @ faces.T > 1 - 1e-9  # Qhull may split a face in coplanar facets: keep one
    keep: list[int] = []
    for i in range(len(faces)):
        if not same[i, keep].any():
            keep.append(i)
    return faces[keep]


@dataclass(frozen=True)
class ContactSurface:
    """A flat sole resting on the ground, with its contact wrench cone.

    Attributes:
        frame: The foot frame.
        frame_id: Its id.
        foot_M_contact: The contact frame in the foot frame: origin at the sole's centroid in the
            sole plane, z along the ground normal (up), x along the foot's x projected on the sole.
        corners: Sole polygon (simplified, see :data:`SOLE_SIMPLIFY`) in the contact frame's xy plane,
            counter-clockwise, shape (K, 2) [m].
        outline: The sole polygon before simplification, same frame, shape (K0, 2) [m].
        faces: The cone's face normals, shape (M, 6) (:func:`cone_faces`).
        friction: Coulomb friction coefficient ``mu``.
        radius: RMS distance of the corners to the origin [m] (the torque scale of the QP).
    """

    frame: str
    frame_id: int
    foot_M_contact: pin.SE3
    corners: np.ndarray
    outline: np.ndarray
    faces: np.ndarray
    friction: float
    radius: float

    def contains(self, wrench: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
        """Whether contact-frame wrenches (..., 6) are in the cone (up to ``tolerance`` x |w|)."""
        w = np.asarray(wrench, dtype=float)
        scale = np.linalg.norm(w, axis=-1)
        return np.all(w @ self.faces.T <= tolerance * scale[..., None], axis=-1)


_FACES_CACHE: dict[tuple, np.ndarray] = {}


def contact_surface(
    robot,
    frame: str,
    outline: np.ndarray,
    friction: float = DEFAULT_FRICTION,
    up_in_foot: np.ndarray | None = None,
    *,
    pyramid_faces: int = FRICTION_FACES,
    simplify: float = SOLE_SIMPLIFY,
) -> ContactSurface:
    """The contact surface of a foot from its sole outline.

    Args:
        robot: The robot.
        frame: The foot frame.
        outline: Sole points in the foot frame: (K, 3) (from :func:`pmp_pin.soles.sole_outline`) or
            (K, 2) in the frame's xy plane (``support.foot_polygon``) [m].
        friction: Coulomb friction coefficient ``mu`` (> 0).
        up_in_foot: The ground's normal (world up) in the foot frame (default: the foot's z axis
            for a 2D outline, the world z at the robot's start posture for a 3D one).
        pyramid_faces: Faces of each corner's friction pyramid.
        simplify: Tolerance of the sole's simplification [m] (:func:`simplify_polygon`).

    Raises:
        ModelError: for a friction coefficient <= 0 or a sole without area.
    """
    fid = robot.frame_id(frame)
    pts = np.asarray(outline, dtype=float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
        normal = np.array([0.0, 0.0, 1.0]) if up_in_foot is None else np.asarray(up_in_foot)
    elif up_in_foot is None:
        from .state import RobotState

        normal = RobotState(robot, with_com=False).frame_rotation(fid)[2]  # world z in the foot
    else:
        normal = np.asarray(up_in_foot, dtype=float)
    z = normal / np.linalg.norm(normal)
    x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    if np.linalg.norm(x) < 1e-6:
        x = np.array([0.0, 1.0, 0.0]) - z[1] * z
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])  # contact axes in the foot frame
    local = pts @ rotation  # sole points in contact axes
    height = float(local[:, 2].mean())
    try:
        hull = convex_hull(local[:, :2])
    except HullError as exc:
        raise ModelError(f"foot {frame!r}: its sole has no area") from exc
    ring = local[hull.vertices, :2]
    center = ring.mean(axis=0)
    ring = ring - center
    origin = rotation @ np.array([center[0], center[1], height])
    corners = simplify_polygon(ring, simplify)
    key = (corners.round(12).tobytes(), float(friction), pyramid_faces)
    faces = _FACES_CACHE.get(key)
    if faces is None:
        faces = cone_faces(corners, friction_pyramid(friction, pyramid_faces))
        _FACES_CACHE[key] = faces
    return ContactSurface(
        frame=frame,
        frame_id=fid,
        foot_M_contact=pin.SE3(rotation, origin),
        corners=corners,
        outline=ring,
        faces=faces,
        friction=float(friction),
        radius=float(np.sqrt(np.mean(np.sum(corners**2, axis=1)))),
    )


# ---------------------------------------------------------------------------------- distribution
@dataclass
class ContactSolution:
    """Ground wrenches of the feet along a motion.

    Attributes:
        wrench_contact: Per sample and foot, the wrench ``[f; tau]`` at the contact frame's origin in
            its axes [N, N m], shape (N, n_feet, 6).
        wrench_world: The same at the foot frame's origin, world axes, shape (N, n_feet, 6) (what
            the foot's world-aligned Jacobian maps to joint torques).
        origin: Contact frames' origins in the world [m], shape (N, n_feet, 3).
        rotation: Contact frames' axes in the world, shape (N, n_feet, 3, 3).
        feasible: Whether the wrenches lie in the cones, shape (N,). They always balance the
            ground wrench; where no wrench in the cones does, they are the closed-form split
            (the smallest balancing wrenches, cones ignored) and the sample is infeasible.
    """

    wrench_contact: np.ndarray
    wrench_world: np.ndarray
    origin: np.ndarray
    rotation: np.ndarray
    feasible: np.ndarray


@dataclass
class ContactGeometry:
    """The feet's contact frames along a motion, and what the distribution derives from them.

    Attributes:
        foot_position: Foot frames' origins [m], shape (N, n, 3).
        rotation: Contact frames' axes in the world, shape (N, n, 3, 3).
        origin: Contact frames' origins [m], shape (N, n, 3).
        center: The fixed point moments are taken about [m], shape (3,).
        mapping: ``X`` per sample, shape (N, 6, 6n).
        scaled: ``X D^-1``, shape (N, 6, 6n).
        gram: ``X D^-1 X^T``, shape (N, 6, 6).
        hull: The corners' hull at the first sample, in the first contact frame (Qhull
            equations ``n . p + d <= 0``), shape (E, 3).
        hull_widen: How much the hull test is widened [m] (drift, corners' height x mu).
    """

    foot_position: np.ndarray
    rotation: np.ndarray
    origin: np.ndarray
    center: np.ndarray
    mapping: np.ndarray
    scaled: np.ndarray
    gram: np.ndarray
    hull: np.ndarray
    hull_widen: float


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis (3), broadcast (``np.cross`` costs ~0.1 ms a call)."""
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices of vectors (..., 3) -> (..., 3, 3)."""
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


class WrenchDistributor:
    """Least-squares distribution of ground wrenches over the feet's contact wrench cones.

    For a sample with feet contact frames ``(R_i, c_i)`` and the total ground wrench ``W = [F; M]``
    (moments about a fixed point ``p`` between the feet), the unknowns are the contact-frame
    wrenches ``w_i``::

        min  sum_i w_i^T D_i w_i          D_i = diag(1, 1, 1, 1/r_i^2, 1/r_i^2, 1/r_i^2)
        s.t. sum_i X_i w_i = W            X_i = [R_i, 0; [c_i - p]x R_i, R_i]
             A_i w_i <= 0                 (each foot's cone)

    The closed-form solution without the cones is tried first (all samples at once). Where it
    leaves a cone, the active set of the last solved sample is tried next: the optimum on that
    set is one small linear solve, accepted only when it meets the QP's KKT conditions (every face
    satisfied, every active face's multiplier >= 0, the balance exact), which certifies it as the
    QP's exact optimum (:mod:`pmp_pin.kernels.contact`). DAQP runs only where the active set
    changes. The cones are constant in the contact frames and ``X`` changes only as much as the
    held feet drift, so DAQP keeps the ``X`` of a reference sample (its workspace carries over
    and only the bounds change); its active set, certified again with the sample's own ``X``,
    gives that sample's exact optimum too. Where even that fails (a degenerate vertex), DAQP
    iterates ``X_ref w = W - (X - X_ref) w_prev`` until ``w`` stops changing: the balance is then
    exact and the regularisation optimal up to the drift since the reference.

    When the QP is infeasible (or the total wrench already fails the necessary conditions of
    :meth:`may_balance`), the sample is marked infeasible and keeps the closed-form split: the
    torques then are those the planned motion needs if the ground could push that way, and the
    base equation still holds (``tau = rnea - sum_i J_i^T w_i`` has zero base rows everywhere).

    Args:
        surfaces: The feet in contact.
    """

    REFINEMENTS = 8
    """Most fixed-point iterations before the reference sample is renewed."""
    TOLERANCE = 1.0e-9
    """Relative tolerance of the cones for the closed-form solution."""
    BALANCE = 1.0e-10
    """Relative tolerance of the balance (the fixed-point iteration)."""

    def __init__(self, surfaces: Sequence[ContactSurface]):
        if not surfaces:
            raise ModelError("a wrench distribution needs at least one contact surface")
        self.surfaces = tuple(surfaces)
        n = len(self.surfaces)
        self.n_vars = 6 * n
        weights = []
        for s in self.surfaces:
            weights += [1.0] * 3 + [1.0 / s.radius**2] * 3
        self.weights = np.array(weights)
        self.inv_weights = 1.0 / self.weights
        m = sum(len(s.faces) for s in self.surfaces)
        cones = np.zeros((m, self.n_vars))
        row = 0
        for i, s in enumerate(self.surfaces):
            cones[row : row + len(s.faces), 6 * i : 6 * i + 6] = s.faces
            row += len(s.faces)
        self.cones = cones
        self.cones_stacked = np.ascontiguousarray(np.vstack([s.faces for s in self.surfaces]))
        self.cone_start = np.cumsum([0] + [len(s.faces) for s in self.surfaces]).astype(np.int64)
        self.face_foot = np.repeat(
            np.arange(n, dtype=np.int64), [len(s.faces) for s in self.surfaces]
        )
        self.friction = min(s.friction for s in self.surfaces)
        self._qp: Any = None  # daqp.Model, set up by _model
        self._reference: np.ndarray | None = None
        self._active: np.ndarray | None = None  # the last certified active set (face rows)
        self.counts = dict.fromkeys(
            ("samples", "closed_form", "screened_out", "active_set", "qp"), 0
        )
        """How :meth:`distribute` solved its samples so far: ``samples`` in all; ``closed_form`` in
        the cones without them; ``screened_out`` infeasible by :meth:`may_balance`; ``active_set``
        certified on the last sample's active set; ``qp`` solved by DAQP."""

    # -------------------------------------------------------------- frames along a motion
    def geometry(self, foot_rotation: np.ndarray, foot_position: np.ndarray) -> ContactGeometry:
        """What the distribution of any ground wrench along a motion shares.

        Args:
            foot_rotation: Foot frames' rotations, shape (N, n_feet, 3, 3).
            foot_position: Foot frames' positions [m], shape (N, n_feet, 3).
        """
        count, n = foot_position.shape[:2]
        rot = np.stack([s.foot_M_contact.rotation for s in self.surfaces])
        off = np.stack([s.foot_M_contact.translation for s in self.surfaces])
        rotation = np.einsum("kiab,ibc->kiac", foot_rotation, rot)
        origin = foot_position + np.einsum("kiab,ib->kia", foot_rotation, off)
        center = origin[0].mean(axis=0)  # one reference point for the whole motion
        blocks = np.zeros((count, n, 6, 6))
        blocks[:, :, :3, :3] = rotation
        blocks[:, :, 3:, 3:] = rotation
        blocks[:, :, 3:, :3] = _skew(origin - center) @ rotation
        mapping = blocks.transpose(0, 2, 1, 3).reshape(count, 6, 6 * n)
        scaled = mapping / self.weights
        # the corners' hull at the first sample, in the first contact frame (see may_balance)
        ground_r, ground_p = rotation[0, 0], origin[0, 0]
        corners = []
        for i, s in enumerate(self.surfaces):
            c3 = np.column_stack([s.corners, np.zeros(len(s.corners))])
            corners.append((c3 @ rotation[0, i].T + origin[0, i] - ground_p) @ ground_r)
        pts = np.vstack(corners)
        # rounded: the held feet give the same corners, and so the same (cached) hull, in every plan
        hull = convex_hull(pts[:, :2].round(9)).equations
        drift = float(np.linalg.norm(origin - origin[:1], axis=2).max())
        return ContactGeometry(
            foot_position=foot_position,
            rotation=rotation,
            origin=origin,
            center=center,
            mapping=mapping,
            scaled=scaled,
            gram=scaled @ mapping.transpose(0, 2, 1),
            hull=hull,
            hull_widen=drift + self.friction * float(np.ptp(pts[:, 2])),
        )

    def distribute(self, wrench: np.ndarray, geometry: ContactGeometry) -> ContactSolution:
        """Share ground wrenches between the feet.

        Args:
            wrench: Total ground wrench ``[F; M]`` per sample, moments about the world origin,
                world axes [N, N m], shape (N, 6).
            geometry: The motion's contact frames (:meth:`geometry`).

        Returns:
            The feet's wrenches and their feasibility per sample.
        """
        g = geometry
        wrench = np.asarray(wrench, dtype=float)
        count, n = len(wrench), len(self.surfaces)
        rhs = wrench.copy()
        rhs[:, 3:] -= _cross(g.center, wrench[:, :3])
        # closed form without the cones: w = D^-1 X^T (X D^-1 X^T)^-1 W
        dual = np.linalg.solve(g.gram, rhs[..., None])[..., 0]
        solution = np.einsum("krv,kr->kv", g.scaled, dual)
        feasible = np.ones(count, dtype=bool)
        leaves = self._outside(solution.reshape(count, n, 6))
        tally = self.counts
        tally["samples"] += count
        tally["closed_form"] += count - int(leaves.sum())
        if np.any(leaves):
            hopeless = ~self.may_balance(wrench, g)
            feasible[leaves & hopeless] = False
            tally["screened_out"] += int((leaves & hopeless).sum())
            samples = np.flatnonzero(leaves & ~hopeless).astype(np.int64)
            j = 0
            while j < len(samples):
                if self._active is not None:  # the last active set, certified sample by sample
                    done = self._sweep(g.mapping, rhs, samples, j, self._active, solution)
                    tally["active_set"] += done - j
                    if done > j:
                        self._last = solution[samples[done - 1]].copy()
                    j = done
                    if j == len(samples):
                        break
                k = samples[j]
                if self._reference is None:
                    self._model(g.mapping[k])
                w = self._solve(g.mapping[k], rhs[k])
                tally["qp"] += 1
                if w is None:
                    feasible[k] = False
                else:
                    solution[k] = w
                j += 1
        w_contact = solution.reshape(count, n, 6)
        f_world = np.einsum("kiab,kib->kia", g.rotation, w_contact[..., :3])
        t_world = np.einsum("kiab,kib->kia", g.rotation, w_contact[..., 3:])
        t_world += _cross(g.origin - g.foot_position, f_world)
        return ContactSolution(
            wrench_contact=w_contact,
            wrench_world=np.concatenate([f_world, t_world], axis=2),
            origin=g.origin,
            rotation=g.rotation,
            feasible=feasible,
        )

    def _outside(self, wrench_contact: np.ndarray) -> np.ndarray:
        """Whether contact-frame wrenches (N, n_feet, 6) leave a cone (by ``TOLERANCE`` x |w|)."""
        from .kernels.samples import outside_cones

        return outside_cones(
            np.ascontiguousarray(wrench_contact),
            self.cones_stacked,
            self.cone_start,
            self.TOLERANCE,
        )

    def may_balance(
        self, wrench: np.ndarray, geometry: ContactGeometry, slack: float = 2e-3
    ) -> np.ndarray:
        """Necessary conditions for the feet's cones to supply ground wrenches, per sample.

        The total force must push into the ground within friction (a sum of forces in cones
        with one normal stays in that cone), and its centre of pressure must lie in the convex
        hull of all the corners (a sum of pressures at the corners). The hull is taken at the
        first sample in the plane of the first contact frame, so the test is widened by the
        feet's drift since then, by the corners' spread in height (times ``mu``) and by
        ``slack`` [m]: it never rejects a feasible sample, and the QP decides the rest.

        Args:
            wrench: Ground wrenches about the world origin [N, N m], shape (N, 6).
            geometry: The motion's contact frames.
            slack: Extra width of the hull test [m].

        Returns:
            False where no distribution can exist, shape (N,).
        """
        ground_r, ground_p = geometry.rotation[0, 0], geometry.origin[0, 0]
        force = wrench[:, :3] @ ground_r  # ground axes
        moment = (wrench[:, 3:] - _cross(ground_p, wrench[:, :3])) @ ground_r
        f_n = force[:, 2]
        f_t = np.hypot(force[:, 0], force[:, 1])
        eq = geometry.hull  # n . p + d <= 0 inside
        with np.errstate(divide="ignore", invalid="ignore"):
            cop = np.column_stack([-moment[:, 1], moment[:, 0]]) / f_n[:, None]
            outside = (cop @ eq[:, :2].T + eq[:, 2]).max(axis=1) > slack + geometry.hull_widen
        ok = (f_n > 0) & (f_t <= self.friction * f_n * (1 + 1e-6))
        return ok & ~(outside & (f_n > 0))

    # -------------------------------------------------------------- one sample
    def _model(self, mapping: np.ndarray) -> None:
        """Set the QP's workspace up around a reference ``X``."""
        import daqp

        nv, m = self.n_vars, len(self.cones)
        self._reference = mapping.copy()
        a = np.vstack([self.cones, mapping])
        self._upper = np.zeros(m + 6)
        self._lower = np.concatenate([np.full(m, -1e30), np.zeros(6)])
        sense = np.concatenate([np.zeros(m, dtype=np.int32), np.full(6, 5, dtype=np.int32)])
        self._qp = daqp.Model()
        self._qp.setup(np.diag(self.weights), np.zeros(nv), a, self._upper, self._lower, sense)
        self._last = np.zeros(nv)

    def _sweep(
        self,
        mapping: np.ndarray,
        rhs: np.ndarray,
        samples: np.ndarray,
        first: int,
        active: np.ndarray,
        out: np.ndarray,
    ) -> int:
        """Samples ``samples[first:]`` solved on ``active`` until one fails its KKT conditions.

        Returns the index in ``samples`` of that sample (``len(samples)`` if none fails); the
        solved samples' wrenches are written in ``out`` (:func:`~pmp_pin.kernels.contact.
        active_set_sweep`).
        """
        from .kernels.contact import active_set_sweep

        return int(
            active_set_sweep(
                mapping,
                rhs,
                samples,
                first,
                self.cones_stacked,
                self.face_foot,
                self.cone_start,
                self.inv_weights,
                active,
                self.TOLERANCE,
                self.BALANCE,
                out,
            )
        )

    def _solve(self, mapping: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
        """The QP of one sample: the wrenches, or None when no wrench in the cones balances.

        DAQP solves it with the reference ``X`` (only the bounds change); its active set, solved
        again with the sample's own ``X`` and certified by the KKT conditions, gives the exact
        optimum in one solve. Where that fails (the drift changed the active set, or a degenerate
        vertex), the fixed-point iteration of the class docstring converges instead.
        """
        m = len(self.cones)
        upper, lower = self._upper, self._lower
        tol = self.BALANCE * (1.0 + float(np.abs(rhs).max()))
        w = self._last  # the previous sample's answer: the closest start of the iteration
        for attempt in range(2):
            delta = mapping - self._reference
            for step in range(self.REFINEMENTS):
                b = rhs - delta @ w
                upper[m:] = b
                lower[m:] = b
                self._qp.update(bupper=upper, blower=lower)
                x, _, flag, info = self._qp.solve()
                if flag != 1:
                    return None
                x = np.asarray(x)
                if attempt == 0 and step == 0:
                    active = np.flatnonzero(np.asarray(info["lam"])[:m]).astype(np.int64)
                    out = np.empty((1, self.n_vars))
                    if self._sweep(mapping[None], rhs[None], np.zeros(1, np.int64), 0, active, out):
                        self._active = active
                        self._last = out[0]
                        return out[0]
                gap = float(np.abs(delta @ (x - w)).max())  # = |W - X x|: the balance error
                w = x
                if gap <= tol:
                    self._last = w
                    return w
            if attempt == 0:  # the feet moved too far from the reference: take this sample
                self._model(mapping)
        self._last = w
        return w
