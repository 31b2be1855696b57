"""A robot for PMP: a Pinocchio model, its end-effector, its actuated joints and its start posture.

A :class:`Robot` is built from any URDF file (:meth:`Robot.from_urdf`), from an example-robot-data
model by name (:meth:`Robot.from_example_robot_data`) or from an existing ``pin.Model``
(:meth:`Robot.from_model`); the loaders are :mod:`pmp_pin.robot_loaders`. Indexing is
robot-agnostic: the floating base, when there is one, is the model's first joint if it is a
free-flyer (detected by joint type, never by name); every other joint is *actuated* and addressed
through ``idx_q`` / ``idx_v``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import pinocchio as pin

from . import robot_loaders
from .errors import ModelError, TaskError, first_line
from .mesh_paths import MeshRoots, MeshTable, check_meshes
from .model import frame_id, has_free_flyer, joint_id, joint_of_coordinate
from .robot_loaders import ModelSource


@dataclass
class Robot:
    """A Pinocchio model prepared for PMP.

    Attributes:
        model: The (reduced, possibly loaded) Pinocchio model.
        end_effector: Name of the end-effector frame.
        q0: Start posture, shape (nq,).
        q_reference: The model's reference posture (SRDF or neutral) after locking, shape (nq,).
        task_axes: World axes of the end-effector task, e.g. ``(1, 2)`` for a planar body.
        name: A short name for reports.
        load: Point mass [kg] added at the end-effector (already part of ``model``).
        source: Where the model came from (geometry is built from it on demand).
        notes: Human-readable notes about adjustments made while loading.
    """

    model: pin.Model
    end_effector: str
    q0: np.ndarray
    q_reference: np.ndarray
    task_axes: tuple[int, ...] = (0, 1, 2)
    name: str = "robot"
    load: float = 0.0
    source: ModelSource | None = None
    notes: list[str] = field(default_factory=list)
    _unloaded: Robot | None = field(default=None, init=False, repr=False, compare=False)
    """The same robot without its load (set by :meth:`with_load`)."""

    def __post_init__(self):
        self.ee_frame_id = self.frame_id(self.end_effector)
        try:
            self.q0 = np.array(self.q0, dtype=float)
            self.q_reference = np.array(self.q_reference, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"postures must be arrays of {self.model.nq} numbers: {exc}") from None
        for label, q in (("start posture", self.q0), ("reference posture", self.q_reference)):
            if q.shape != (self.model.nq,):
                raise ModelError(f"{label} has shape {q.shape}, the model has nq = {self.model.nq}")
            bad = np.flatnonzero(~np.isfinite(q))
            if len(bad):
                joint = joint_of_coordinate(self.model, int(bad[0]))
                raise ModelError(
                    f"{label} is not finite at joint {joint!r} (q[{int(bad[0])}] = {q[bad[0]]})"
                )

    # ------------------------------------------------------------------ derived robots
    def with_load(self, mass: float) -> Robot:
        """Return a copy with a point mass [kg] at the end-effector (seen by CoM and RNEA).

        The mass is added to the inertia of the joint that carries the end-effector frame, at the
        frame's origin, with no rotational inertia. The load replaces any earlier load.
        """
        if (
            isinstance(mass, bool)
            or not isinstance(mass, int | float | np.integer | np.floating)
            or not math.isfinite(mass)
            or mass < 0
        ):
            raise ModelError(f"load must be a finite mass >= 0 kg, got {mass!r}")
        base = self.unloaded()
        if mass == 0:
            return base
        model = pin.Model(base.model)
        frame = model.frames[self.ee_frame_id]
        point = pin.Inertia(mass, frame.placement.translation.copy(), np.zeros((3, 3)))
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + point
        loaded = replace(base, model=model, load=float(mass), notes=list(base.notes))
        loaded._unloaded = base
        loaded._share_geometry(base)
        return loaded

    def unloaded(self) -> Robot:
        """The robot without its end-effector load."""
        return self if self._unloaded is None else self._unloaded

    def with_start(self, q0: np.ndarray) -> Robot:
        """Return a copy with another start posture (same model)."""
        try:
            q0 = np.array(q0, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"start posture must be {self.nq} numbers: {exc}") from None
        other = replace(self, q0=q0, notes=list(self.notes))
        if self._unloaded is not None:
            other._unloaded = self._unloaded.with_start(q0)
        other._share_geometry(self)
        return other

    def _share_geometry(self, other: Robot) -> None:
        """Use ``other``'s geometry cache: a load or a start posture does not change geometry."""
        self.__dict__["_geometry"] = other.__dict__.setdefault("_geometry", {})

    # ------------------------------------------------------------------ names and indices
    @property
    def nq(self) -> int:
        """Dimension of the configuration vector."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Dimension of the velocity (tangent) vector."""
        return self.model.nv

    @cached_property
    def floating_base(self) -> bool:
        """Whether the model has a free-flyer root joint."""
        return has_free_flyer(self.model)

    @cached_property
    def actuated_joint_ids(self) -> tuple[int, ...]:
        """Ids of the joints driven by the compliance (all but the floating base)."""
        first = 2 if self.floating_base else 1
        return tuple(range(first, self.model.njoints))

    @cached_property
    def actuated_joint_names(self) -> tuple[str, ...]:
        """Names of the actuated joints, in model order."""
        return tuple(self.model.names[j] for j in self.actuated_joint_ids)

    @cached_property
    def actuated_v_idx(self) -> np.ndarray:
        """Velocity indices of the actuated degrees of freedom, shape (n_actuated,)."""
        idx = [
            self.model.joints[j].idx_v + k
            for j in self.actuated_joint_ids
            for k in range(self.model.joints[j].nv)
        ]
        return np.array(idx, dtype=int)

    @cached_property
    def actuated_dof_names(self) -> tuple[str, ...]:
        """One name per actuated velocity index (joint name, suffixed for multi-dof joints)."""
        names = []
        for j in self.actuated_joint_ids:
            nv = self.model.joints[j].nv
            base = self.model.names[j]
            names += [base] if nv == 1 else [f"{base}[{k}]" for k in range(nv)]
        return tuple(names)

    @cached_property
    def base_v_idx(self) -> np.ndarray:
        """Velocity indices of the floating base (empty for a fixed base)."""
        if not self.floating_base:
            return np.zeros(0, dtype=int)
        j = self.model.joints[1]
        return np.arange(j.idx_v, j.idx_v + j.nv)

    @property
    def n_actuated(self) -> int:
        """Number of actuated degrees of freedom."""
        return len(self.actuated_v_idx)

    def frame_id(self, name: str) -> int:
        """Id of a frame, with close names suggested when it does not exist."""
        return frame_id(self.model, name)

    def joint_id(self, name: str) -> int:
        """Id of a joint, with close names suggested when it does not exist."""
        return joint_id(self.model, name)

    @property
    def frame_names(self) -> list[str]:
        """Names of all frames."""
        return [f.name for f in self.model.frames]

    def total_mass(self) -> float:
        """Total mass [kg], load included."""
        return float(pin.computeTotalMass(self.model))

    # ------------------------------------------------------------------ geometry
    def geometry(self, kind: str = "visual") -> pin.GeometryModel | None:
        """Visual or collision geometry of the (reduced) model, built on first use.

        Args:
            kind: ``"visual"`` or ``"collision"``.

        Returns:
            The geometry model, or None when the robot was not loaded from a URDF.

        Raises:
            MeshPathError: when coal (assimp) cannot read a mesh, naming the link and the mesh.
            ModelError: when Pinocchio cannot build the geometry for another reason.
        """
        if kind not in ("visual", "collision"):
            raise ModelError(f"geometry kind must be 'visual' or 'collision', got {kind!r}")
        cache = self.__dict__.setdefault("_geometry", {})
        if kind in cache:
            return cache[kind]
        src = self.source
        if src is None or src.urdf is None:
            cache[kind] = None
            return None
        gtype = pin.GeometryType.VISUAL if kind == "visual" else pin.GeometryType.COLLISION
        meshes = self.mesh_table()
        assert meshes is not None  # a source with a URDF has one
        try:  # Pinocchio reads the rewritten URDF: only meshes the resolver checked
            geom = pin.buildGeomFromUrdfString(src.full_model, meshes.xml, gtype)
        except (RuntimeError, ValueError, OSError) as exc:
            raise meshes.load_error(kind, str(exc)) or ModelError(
                f"{src.urdf}: cannot load {kind} geometry: {first_line(exc)}"
            ) from exc
        if src.locked_ids:
            _, geom = pin.buildReducedModel(src.full_model, geom, list(src.locked_ids), src.q_full)
        cache[kind] = geom
        return geom

    def mesh_table(self) -> MeshTable | None:
        """The URDF's resolved and checked meshes (None for a model built in code).

        Raises:
            MeshPathError: when a source without a table names a mesh that may not be read.
        """
        src = self.source
        if src is None or src.urdf is None:
            return None
        if src.meshes is None:
            from .urdf_checks import check_urdf

            table = check_meshes(check_urdf(src.urdf), MeshRoots.for_urdf(src.urdf))
            self.source = src = replace(src, meshes=table)
        return src.meshes

    def describe(self) -> str:
        """One-line summary: name, base, dofs, end-effector."""
        base = "floating base" if self.floating_base else "fixed base"
        return (
            f"{self.name}: {base}, nq={self.nq}, nv={self.nv}, {self.n_actuated} actuated dofs, "
            f"end-effector {self.end_effector!r}, mass {self.total_mass():.2f} kg"
        )

    # ------------------------------------------------------------------ construction
    from_model = classmethod(robot_loaders.from_model)
    from_urdf = classmethod(robot_loaders.from_urdf)
    planar7 = classmethod(robot_loaders.planar7)
    from_example_robot_data = classmethod(robot_loaders.from_example_robot_data)


def checked_configuration(robot: Robot, q, name: str = "q") -> np.ndarray:
    """``q`` as a float array of shape (nq,) with finite coordinates and unit quaternions.

    Raises:
        TaskError: naming the joint of the first coordinate that is not finite.
    """
    try:
        q = np.array(q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{name} must be an array of {robot.nq} numbers: {exc}") from None
    if q.shape != (robot.nq,):
        raise TaskError(f"{name} must have shape ({robot.nq},), got {q.shape}")
    bad = np.flatnonzero(~np.isfinite(q))
    if len(bad):
        i = int(bad[0])
        raise TaskError(
            f"{name} is not finite at joint {joint_of_coordinate(robot.model, i)!r} "
            f"({name}[{i}] = {q[i]})",
        )
    if not pin.isNormalized(robot.model, q, 1e-6):
        raise TaskError(
            f"{name} is not a valid configuration: a quaternion of the floating base or of a "
            "continuous joint is not normalised (pin.normalize)",
        )
    return q
