"""Distances between collision geometries, pruned by a broad phase: what the repulsive fields read.

A :class:`DistanceSet` holds geometries in one ``pin.GeometryModel`` (the robot's collision
geometry with each mesh replaced by its convex hull, and obstacles fixed to the world) and a list of
pairs whose distance matters. Per configuration:

1. ``pin.updateGeometryPlacements`` places every geometry (one call);
2. a compiled broad phase bounds each pair's distance from below, without coal: by the bounding
   spheres (``|c_a - c_b| - r_a - r_b``) and by the pair's last exact distance minus how far the
   two geometries can have moved relative to each other since (``d_ref - |dR c_b + dt| - |dR|_F
   r_b``, ``dR``, ``dt`` the change of ``b``'s placement in ``a``'s frame);
3. coal (``pin.computeDistance``: GJK, EPA when they overlap) gives the signed distance, the witness
   points and the normal of the pairs the bound cannot exclude.

A field that acts within an activation distance ``d_on`` only needs the pairs whose bound is below
``d_on``: the others contribute exactly nothing. Convex hulls make each distance a few
microseconds (GJK on the hull instead of coal's BVH traversal of the mesh, far slower on Talos)
and give signed distances when parts overlap; a hull is a conservative approximation of its mesh
(never closer than the mesh). Between two flat faces turning parallel the nearest points jump from
one corner to another: the distance has a kink there (a sphere, strictly convex, has none).

The gradient of a signed distance ``d`` of two convex bodies is ``n^T (J_b(p_b) - J_a(p_a))``:
``n`` the unit normal from ``a`` to ``b``, ``J_x(p)`` the world-aligned translational Jacobian of
the point ``p`` attached to ``x``'s joint (:func:`repulsion`).
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from pathlib import Path

import coal
import numba
import numpy as np
import pinocchio as pin

from .errors import ModelError
from .kernels.fields import frame_jacobian_into
from .robot import Robot

GJK_TOLERANCE = 1.0e-10
"""[m] GJK/EPA tolerance of every distance: the finite-difference tests differentiate them."""

_jit = numba.njit(cache=True, nogil=True)


# ---------------------------------------------------------------------- geometry of the robot
def convex_collision_geometry(robot: Robot) -> pin.GeometryModel:
    """The robot's collision geometry with every mesh replaced by its convex hull (qhull).

    Built once per robot (shared by its loaded copies, like :meth:`Robot.geometry`).

    Raises:
        ModelError: for a robot without collision geometry (a model built in code).
    """
    cache = robot.__dict__.setdefault("_geometry", {})
    if "collision_convex" in cache:
        return cache["collision_convex"]
    geom = robot.geometry("collision")
    if geom is None or geom.ngeoms == 0:
        raise ModelError(
            f"{robot.name}: the model has no collision geometry (load it from a URDF whose links "
            "have <collision> elements)"
        )
    hulls = pin.GeometryModel()
    for obj in geom.geometryObjects:
        obj = obj.copy()
        shape = obj.geometry
        if isinstance(shape, coal.BVHModelBase):
            if shape.num_vertices < 4:
                raise ModelError(f"{robot.name}: collision mesh of {obj.name!r} has no volume")
            shape = shape.clone()  # the cached mesh is left as it is
            shape.buildConvexHull(True, "Qt")
            obj.geometry = shape.convex
        hulls.addGeometryObject(obj)
    cache["collision_convex"] = hulls
    return hulls


def adjacent(model: pin.Model, joint_a: int, joint_b: int) -> bool:
    """Whether two joints carry the same body or a parent and its child."""
    return (
        joint_a == joint_b or model.parents[joint_a] == joint_b or model.parents[joint_b] == joint_a
    )


def self_collision_pairs(
    model: pin.Model, geom: pin.GeometryModel, srdf: str | Path | None = None
) -> list[tuple[int, int]]:
    """Pairs of robot geometries that may collide: all, minus the SRDF's and adjacent links'.

    Args:
        model: The robot's (reduced) model.
        geom: Its collision geometry.
        srdf: An SRDF whose ``disable_collisions`` entries are removed (``pin.removeCollisionPairs``).

    Returns:
        ``(a, b)`` geometry indices, ``a < b``, in Pinocchio's order.

    Raises:
        ModelError: for an SRDF Pinocchio cannot read.
    """
    work = pin.GeometryModel(geom)
    work.addAllCollisionPairs()
    if srdf is not None:
        try:
            pin.removeCollisionPairs(model, work, str(srdf))
        except (RuntimeError, ValueError) as exc:
            first = (str(exc).strip() or type(exc).__name__).splitlines()[0]
            raise ModelError(f"{srdf}: cannot read disabled collisions: {first}") from exc
    out = []
    for pair in work.collisionPairs:
        a, b = sorted((pair.first, pair.second))
        ja, jb = geom.geometryObjects[a].parentJoint, geom.geometryObjects[b].parentJoint
        if not adjacent(model, ja, jb):
            out.append((a, b))
    return out


# ---------------------------------------------------------------------- placements
def placement_view(geom_data: pin.GeometryData) -> np.ndarray | None:
    """A live (G, 12) view of ``geom_data.oMg``: each row a rotation (column-major) and a translation.

    Pinocchio keeps the placements in one contiguous vector of SE3 (9 + 3 doubles each); the view
    lets a compiled kernel read all of them without a Python access per geometry. The addresses
    are checked against Pinocchio's accessors here (None when they differ: the caller then copies
    the placements), the values at the first placement (:func:`same_placements`).
    """
    n = len(geom_data.oMg)
    if n == 0:
        return None
    base = geom_data.oMg[0].rotation.__array_interface__["data"][0]
    for i in range(n):
        rot = geom_data.oMg[i].rotation
        if (
            rot.__array_interface__["data"][0] != base + 96 * i
            or geom_data.oMg[i].translation.__array_interface__["data"][0] != base + 96 * i + 72
            or not rot.flags["F_CONTIGUOUS"]
        ):
            return None
    buffer = (ctypes.c_double * (12 * n)).from_address(base)
    return np.frombuffer(buffer, dtype=np.float64).reshape(n, 12)  # type: ignore[call-overload]


def same_placements(view: np.ndarray, geom_data: pin.GeometryData) -> bool:
    """Whether the rows of ``view`` hold the placements Pinocchio's accessors give."""
    return all(
        np.array_equal(view[i, :9].reshape(3, 3, order="F"), oMg.rotation)
        and np.array_equal(view[i, 9:], oMg.translation)
        for i, oMg in enumerate(geom_data.oMg)
    )


@_jit
def candidates(placements, centers, radii, pairs, d_ref, rel_ref, reach, world, out, bound):
    """The pairs whose distance may be below ``reach`` [m] (P,): their indices into ``out``.

    ``placements`` (G, 12): world placements (rotation column-major, translation); ``centers``
    (G, 3) and ``radii`` (G,): bounding spheres in each geometry's frame; ``d_ref`` (P,): each
    pair's last exact distance (``-inf`` when none) and ``rel_ref`` (P, 12) the placement of ``b`` in
    ``a``'s frame then; ``world`` (G, 3) is scratch. A pair is excluded when the gap between its
    bounding spheres, or ``d_ref`` minus the largest displacement a point of ``b`` can have made in
    ``a``'s frame since, is at least ``reach``. ``bound[i]`` gets the lower bound of the pair
    ``out[i]``. Returns the number of candidates.
    """
    for g in range(placements.shape[0]):
        p = placements[g]
        for r in range(3):
            world[g, r] = (
                p[9 + r]
                + p[r] * centers[g, 0]
                + p[3 + r] * centers[g, 1]
                + (p[6 + r] * centers[g, 2])
            )
    count = 0
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        gap = reach[k] + radii[a] + radii[b]  # the spheres' gap is at least reach[k] when
        dx = world[a, 0] - world[b, 0]  # their centres are at least this far apart
        dy = world[a, 1] - world[b, 1]
        dz = world[a, 2] - world[b, 2]
        centres = dx * dx + dy * dy + dz * dz
        if gap <= 0.0 or centres >= gap * gap:  # gap <= 0: reach below -(r_a + r_b) (or -inf)
            continue
        lower = np.sqrt(centres) - radii[a] - radii[b]
        if d_ref[k] > -np.inf and d_ref[k] > lower:
            # b in a's frame: R = Ra^T Rb, t = Ra^T (tb - ta), against the reference
            pa, pb = placements[a], placements[b]
            moved = 0.0
            frob = 0.0
            for r in range(3):
                shift = -rel_ref[k, 9 + r]
                for m in range(3):
                    shift += pa[3 * r + m] * (pb[9 + m] - pa[9 + m])
                for c in range(3):
                    rc = -rel_ref[k, 3 * c + r]
                    for m in range(3):
                        rc += pa[3 * r + m] * pb[3 * c + m]
                    frob += rc * rc
                    shift += rc * centers[b, c]
                moved += shift * shift
            cached = d_ref[k] - np.sqrt(moved) - np.sqrt(frob) * radii[b]
            if cached >= reach[k]:
                continue
            if cached > lower:
                lower = cached
        out[count] = k
        bound[count] = lower
        count += 1
    return count


@_jit
def remember(placements, pairs, ks, distances, d_ref, rel_ref):
    """Keep the exact distances of the pairs ``ks`` and the relative placements they hold at."""
    for i in range(ks.shape[0]):
        k = ks[i]
        a, b = pairs[k, 0], pairs[k, 1]
        pa, pb = placements[a], placements[b]
        d_ref[k] = distances[i]
        for r in range(3):
            acc = 0.0
            for m in range(3):
                acc += pa[3 * r + m] * (pb[9 + m] - pa[9 + m])
            rel_ref[k, 9 + r] = acc
            for c in range(3):
                acc = 0.0
                for m in range(3):
                    acc += pa[3 * r + m] * pb[3 * c + m]
                rel_ref[k, 3 * c + r] = acc


# ---------------------------------------------------------------------- the barrier
@_jit
def barrier(d, d_on, gain):
    """The repulsive barrier at distance ``d`` [m]: ``(U [J], f [N], k [N/m])``.

    ``f = G (1 - d / d_on)^3`` below the activation distance ``d_on``, zero above: ``f``, ``f'`` and
    ``f''`` vanish at ``d_on`` (the force engages C2-smoothly); ``f(0) = G``, and it keeps growing
    through contact (``8 G`` at ``d = -d_on``). ``U = G d_on (1 - d / d_on)^4 / 4`` (``f = -dU/dd``)
    and ``k = -df/dd = 3 G (1 - d / d_on)^2 / d_on``.
    """
    if d >= d_on or d_on <= 0.0:
        return 0.0, 0.0, 0.0
    s = 1.0 - d / d_on
    s2 = s * s
    return 0.25 * gain * d_on * s2 * s2, gain * s2 * s, 3.0 * gain * s2 / d_on


@_jit
def repulsion(
    joint_jacobians,
    cols,
    col_ptr,
    pairs,
    ks,
    distances,
    p_a,
    p_b,
    normals,
    d_on,
    gain,
    tau,
    stiff,
    with_stiffness,
    jac,
):
    """Add every pair's repulsion ``f(d) g`` to ``tau`` and ``k(d) g g^T`` to ``stiff``.

    ``g = n^T (J_b(p_b) - J_a(p_a))`` (nv,) is the gradient of the pair's distance: the force
    ``f n`` pushes ``b`` away at ``p_b`` and ``-f n`` pushes ``a`` at ``p_a``. ``cols[col_ptr[i]:
    col_ptr[i + 1]]`` are the velocity indices moving geometry ``i`` (none for an obstacle);
    ``jac`` (6, nv) is scratch, zero on entry and on return. Returns the potential [J].
    """
    nv = tau.shape[0]
    g = np.zeros(nv)
    energy = 0.0
    for i in range(ks.shape[0]):
        k = ks[i]
        u, f, kk = barrier(distances[i], d_on[k], gain)
        if f == 0.0:
            continue
        energy += u
        for c in range(nv):
            g[c] = 0.0
        for side in range(2):
            geo = pairs[k, side]
            lo, hi = col_ptr[geo], col_ptr[geo + 1]
            if lo == hi:
                continue
            sub = cols[lo:hi]
            point = p_b[i] if side == 1 else p_a[i]
            sign = 1.0 if side == 1 else -1.0
            frame_jacobian_into(joint_jacobians, sub, point, jac)
            for m in range(hi - lo):
                c = sub[m]
                g[c] += sign * (
                    normals[i, 0] * jac[0, c]
                    + normals[i, 1] * jac[1, c]
                    + normals[i, 2] * jac[2, c]
                )
                for r in range(6):
                    jac[r, c] = 0.0
        for c in range(nv):
            tau[c] += f * g[c]
        if with_stiffness:
            for a in range(nv):
                if g[a] != 0.0:
                    ka = kk * g[a]
                    for b in range(nv):
                        stiff[a, b] += ka * g[b]
    return energy


# ---------------------------------------------------------------------- the set of pairs
class DistanceSet:
    """Pairs of geometries of one geometry model, their distances and a broad phase.

    Args:
        model: The robot's model (geometries on joint 0 are fixed in the world).
        geom: The geometry model (not modified: a copy gets the pairs).
        pairs: ``(a, b)`` geometry indices.
        names: A label per geometry (the link or obstacle it belongs to), for reports.
    """

    def __init__(
        self,
        model: pin.Model,
        geom: pin.GeometryModel,
        pairs: Sequence[tuple[int, int]],
        names: Sequence[str] | None = None,
    ):
        self.model = model
        self.geom = pin.GeometryModel(geom)
        self.geom.removeAllCollisionPairs()
        for a, b in pairs:
            self.geom.addCollisionPair(pin.CollisionPair(int(a), int(b)))
        self.data = pin.GeometryData(self.geom)
        for request in self.data.distanceRequests:
            request.gjk_tolerance = GJK_TOLERANCE
            request.epa_tolerance = GJK_TOLERANCE
        n = self.geom.ngeoms
        self.pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        self.names = (
            list(names) if names is not None else [o.name for o in self.geom.geometryObjects]
        )
        self.centers = np.zeros((n, 3))
        self.radii = np.zeros(n)
        for i, obj in enumerate(self.geom.geometryObjects):
            obj.geometry.computeLocalAABB()
            self.centers[i] = obj.geometry.aabb_center
            self.radii[i] = obj.geometry.aabb_radius
        columns = [
            support_columns_of_joint(model, obj.parentJoint) for obj in self.geom.geometryObjects
        ]
        self.cols = np.concatenate([np.zeros(0, np.int64), *columns]).astype(np.int64)
        self.col_ptr = np.cumsum([0, *(len(c) for c in columns)]).astype(np.int64)
        self.d_ref = np.full(len(self.pairs), -np.inf)
        self.rel_ref = np.zeros((len(self.pairs), 12))
        self._world = np.zeros((n, 3))
        self._found = np.zeros(len(self.pairs), dtype=np.int64)
        self._bound = np.zeros(len(self.pairs))
        self._d = np.zeros(len(self.pairs))
        self._p_a = np.zeros((len(self.pairs), 3))
        self._p_b = np.zeros((len(self.pairs), 3))
        self._normal = np.zeros((len(self.pairs), 3))
        self._view = placement_view(self.data)
        self._checked = False
        self._copy = np.zeros((n, 12)) if self._view is None else None
        self._jac = np.zeros((6, model.nv))
        self.evaluations = 0
        """Exact (coal) distances computed so far (the broad phase's work left to coal)."""

    @property
    def n_pairs(self) -> int:
        """Number of pairs."""
        return len(self.pairs)

    def place(self, data: pin.Data) -> None:
        """Place every geometry from the joint placements of ``data`` (a state's kinematics)."""
        pin.updateGeometryPlacements(self.model, data, self.geom, self.data)
        if self._view is not None and not self._checked:  # the first placement: the values too
            self._checked = True
            if not same_placements(self._view, self.data):  # pragma: no cover - another layout
                self._view, self._copy = None, np.zeros((self.geom.ngeoms, 12))
        if self._copy is not None:  # pragma: no cover - a Pinocchio with another layout
            for i, oMg in enumerate(self.data.oMg):
                self._copy[i, :9] = oMg.rotation.ravel(order="F")
                self._copy[i, 9:] = oMg.translation

    @property
    def placements(self) -> np.ndarray:
        """World placements of the geometries, (G, 12) (rotation column-major, translation)."""
        placements = self._view if self._view is not None else self._copy
        assert placements is not None  # one of the two is kept
        return placements

    def candidates(self, reach: np.ndarray) -> np.ndarray:
        """The pairs whose distance may be below ``reach`` (P,) [m] at the last placement.

        Every pair closer than its ``reach`` is among them (a superset: see :func:`candidates`).
        Returns their indices (a view of a buffer, valid until the next call).
        """
        count = candidates(
            self.placements,
            self.centers,
            self.radii,
            self.pairs,
            self.d_ref,
            self.rel_ref,
            reach,
            self._world,
            self._found,
            self._bound,
        )
        return self._found[:count]

    @property
    def bounds(self) -> np.ndarray:
        """The lower bounds [m] of the last :meth:`candidates`, in their order (a buffer)."""
        return self._bound

    def distances(self, ks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Exact signed distances of the pairs ``ks`` at the last placement (coal).

        Returns:
            ``d`` [m] (m,), witness points on ``a`` and on ``b`` [m] (m, 3), unit normals from
            ``a`` to ``b`` (m, 3): views of buffers, valid until the next call. The cache of the
            broad phase is updated.
        """
        m = len(ks)
        d, p_a, p_b, normal = self._d[:m], self._p_a[:m], self._p_b[:m], self._normal[:m]
        geom, data = self.geom, self.data
        for i in range(m):
            res = pin.computeDistance(geom, data, int(ks[i]))
            d[i] = res.min_distance
            p_a[i] = res.getNearestPoint1()
            p_b[i] = res.getNearestPoint2()
            normal[i] = res.normal
        if m:
            remember(self.placements, self.pairs, ks, d, self.d_ref, self.rel_ref)
        self.evaluations += m
        return d, p_a, p_b, normal

    def closest(self, mask: np.ndarray, first_reach: float) -> tuple[float, int]:
        """The smallest distance over the pairs where ``mask`` and its pair, at the last placement.

        Among the pairs that may be closer than ``first_reach`` [m] (when none may be, the reach is
        quadrupled until one is), the one of smallest lower bound is evaluated, then every pair
        whose bound is below its distance. Returns ``(inf, -1)`` when ``mask`` selects no pair.
        """
        if not mask.any():
            return np.inf, -1
        reach = max(float(first_reach), 1e-3)
        while True:
            ks = self.candidates(np.where(mask, reach, -np.inf))
            if len(ks) or not np.isfinite(reach):
                break
            reach = 4.0 * reach if reach < 1e3 else np.inf
        bounds = self.bounds[: len(ks)]
        first = int(np.argmin(bounds))  # the likeliest closest pair, then those that may beat it
        best = float(self.distances(ks[first : first + 1])[0][0])
        where = int(ks[first])
        rest = ks[bounds < best]
        rest = rest[rest != where]
        if len(rest):
            d = self.distances(rest)[0]
            i = int(np.argmin(d))
            if d[i] < best:
                best, where = float(d[i]), int(rest[i])
        return best, where


def support_columns_of_joint(model: pin.Model, joint_id: int) -> np.ndarray:
    """Velocity indices of the joints from the root to ``joint_id`` (none for the universe)."""
    cols: list[int] = []
    for j in model.supports[joint_id]:
        if j != 0:
            joint = model.joints[j]
            cols.extend(range(joint.idx_v, joint.idx_v + joint.nv))
    return np.array(sorted(cols), dtype=np.int64)
