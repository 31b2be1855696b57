"""A robot for PMP: a Pinocchio model, its end-effector, its actuated joints and its start posture.

A :class:`Robot` is built from any URDF file (:meth:`Robot.from_urdf`), from an example-robot-data
model by name (:meth:`Robot.from_example_robot_data`) or from an existing ``pin.Model``
(:meth:`Robot.from_model`). Indexing is robot-agnostic: the floating base, when there is one, is the
model's first joint if it is a free-flyer (detected by joint type, never by name); every other joint
is *actuated* and addressed through ``idx_q`` / ``idx_v``.
"""

from __future__ import annotations

import inspect
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from .errors import ModelError, TaskError, suggestion
from .mesh_paths import MeshRoots, MeshTable, check_meshes

PLANAR7_URDF = Path(__file__).resolve().parent / "data" / "planar7.urdf"
"""The paper's planar body shipped with the package (the same file as the repository's
``urdf/planar7.urdf``, both written by ``tools/generate_planar7.py``)."""

AXES = {"x": 0, "y": 1, "z": 2}
"""World axis letters and their indices."""

FREE_FLYER = "JointModelFreeFlyer"


def parse_axes(axes: str | Sequence[str]) -> tuple[int, ...]:
    """Turn ``"yz"`` or ``["y", "z"]`` into world axis indices ``(1, 2)``.

    Raises:
        ModelError: on an unknown or repeated axis letter.
    """
    if not isinstance(axes, str | Sequence):
        raise ModelError(f"task axes must be letters of x, y, z (e.g. 'yz'), got {axes!r}")
    letters = list(axes)
    if not letters:
        raise ModelError("task axes must name at least one of x, y, z")
    bad = [a for a in letters if not isinstance(a, str) or a not in AXES]
    if bad:
        raise ModelError(f"unknown task axis {bad[0]!r}: use x, y or z")
    if len(set(letters)) != len(letters):
        raise ModelError(f"repeated task axis in {letters}")
    return tuple(AXES[a] for a in letters)


def task_axes(axes: str | Sequence[str] | Sequence[int]) -> tuple[int, ...]:
    """Task axes given as letters (``"yz"``, ``["y", "z"]``) or as world indices (``(1, 2)``).

    Raises:
        ModelError: for an unknown or repeated axis.
    """
    if (
        isinstance(axes, Sequence | np.ndarray)
        and not isinstance(axes, str)
        and len(axes)
        and all(isinstance(a, int | np.integer) and not isinstance(a, bool) for a in axes)
    ):
        idx = tuple(int(a) for a in axes)
        if any(a not in (0, 1, 2) for a in idx) or len(set(idx)) != len(idx):
            raise ModelError(f"task axes must be distinct world axes 0, 1, 2 (x, y, z), got {idx}")
        return idx
    return parse_axes(axes)


def has_free_flyer(model: pin.Model) -> bool:
    """Whether the model's first joint is a free-flyer (the floating base)."""
    return model.njoints > 1 and model.joints[1].shortname() == FREE_FLYER


@dataclass(frozen=True)
class ModelSource:
    """Where a model came from, so its geometry can be built on demand.

    Attributes:
        urdf: Path of the URDF file, or None for a model built in code.
        package_dirs: Directories searched for ``package://`` URIs.
        floating_base: Whether a free-flyer root joint was added when parsing.
        full_model: The model before locking joints.
        q_full: The configuration of ``full_model`` at which joints were locked.
        locked_ids: Ids (in ``full_model``) of the locked joints.
        meshes: The URDF's meshes, resolved and checked (:mod:`pmp_pin.mesh_paths`); geometry is
            built from its rewritten URDF only. None: checked when geometry is first built, with
            no extra allowed folder.
        srdf: The SRDF file given with the URDF (its disabled collision pairs), or None.
    """

    urdf: Path | None
    package_dirs: tuple[str, ...]
    floating_base: bool
    full_model: pin.Model
    q_full: np.ndarray
    locked_ids: tuple[int, ...] = ()
    meshes: MeshTable | None = None
    srdf: Path | None = None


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

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_model(
        cls,
        model: pin.Model,
        end_effector: str,
        *,
        q_reference: np.ndarray | None = None,
        posture: Mapping[str, float] | None = None,
        locked_joints: Iterable[str] = (),
        task_axes: str | Sequence[str] = "xyz",
        name: str = "robot",
        source: ModelSource | None = None,
    ) -> Robot:
        """Prepare an existing model.

        Args:
            model: A Pinocchio model (not modified).
            end_effector: Name of the end-effector frame.
            q_reference: Reference posture (default: ``pin.neutral``).
            posture: Start posture overrides per joint name, [deg] for revolute joints and [m]
                for prismatic ones, applied on top of the reference posture.
            locked_joints: Joints removed from the model, fixed at the start posture.
            task_axes: World axes of the end-effector task.
            name: A short name for reports.
            source: Where the model came from (for geometry).

        Returns:
            The robot.
        """
        if not isinstance(model, pin.Model):
            raise ModelError(f"model must be a pinocchio.Model, got {type(model).__name__}")
        full = pin.Model(model)
        try:
            q_ref = pin.neutral(full) if q_reference is None else np.array(q_reference, float)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"reference posture must be {full.nq} numbers: {exc}") from None
        if q_ref.shape != (full.nq,):
            raise ModelError(f"reference posture has shape {q_ref.shape}, expected ({full.nq},)")
        bad = np.flatnonzero(~np.isfinite(q_ref))
        if len(bad):
            joint = joint_of_coordinate(full, int(bad[0]))
            raise ModelError(f"reference posture is not finite at joint {joint!r}: {q_ref}")
        if not isinstance(posture, Mapping | None):
            raise ModelError(f"posture must map joint names to values, got {posture!r}")
        if isinstance(locked_joints, str):
            raise ModelError(f"locked_joints must be a list of joint names, got {locked_joints!r}")
        q_start = apply_posture(full, q_ref, posture or {})
        notes: list[str] = []
        locked = list(dict.fromkeys(locked_joints))
        locked_ids = [joint_id(full, j, "locked joint") for j in locked]
        if has_free_flyer(full) and 1 in locked_ids:
            raise ModelError(f"cannot lock the floating base {full.names[1]!r}")
        if locked_ids:
            reduced = pin.buildReducedModel(full, locked_ids, q_start)
            keep = [full.getJointId(reduced.names[j]) for j in range(1, reduced.njoints)]
            q0 = _restrict(full, reduced, q_start, keep)
            q_ref_reduced = _restrict(full, reduced, q_ref, keep)
            notes.append(f"locked joints: {', '.join(locked)}")
        else:
            reduced, q0, q_ref_reduced = full, q_start, q_ref
        what = str(source.urdf) if source is not None and source.urdf is not None else name
        first = 2 if has_free_flyer(reduced) else 1
        if reduced.nv - sum(reduced.joints[j].nv for j in range(1, first)) == 0:
            if locked:
                because = f"locking {', '.join(locked)} leaves none"
            elif first == 2:
                because = "only the floating base moves"
            else:
                because = "every joint is fixed"
            raise ModelError(f"{what}: the model has no actuated joints: {because}")
        check_mass(reduced, q0, what)
        if source is None:
            source = ModelSource(None, (), has_free_flyer(full), full, q_start, tuple(locked_ids))
        else:
            source = replace(source, full_model=full, q_full=q_start, locked_ids=tuple(locked_ids))
        return cls(
            model=reduced,
            end_effector=end_effector,
            q0=q0,
            q_reference=q_ref_reduced,
            task_axes=parse_axes(task_axes),
            name=name,
            source=source,
            notes=notes,
        )

    @classmethod
    def from_urdf(
        cls,
        urdf: str | os.PathLike,
        end_effector: str,
        *,
        floating_base: bool = False,
        package_dirs: Iterable[str | os.PathLike] = (),
        allow_mesh_paths: Iterable[str | os.PathLike] = (),
        srdf: str | os.PathLike | None = None,
        reference_posture: str | None = None,
        posture: Mapping[str, float] | None = None,
        locked_joints: Iterable[str] = (),
        task_axes: str | Sequence[str] = "xyz",
        name: str | None = None,
    ) -> Robot:
        """Load a robot from a URDF file.

        Args:
            urdf: Path of the URDF file.
            end_effector: Name of the end-effector frame.
            floating_base: Add a free-flyer root joint (a humanoid standing on its feet).
            package_dirs: Extra directories for ``package://`` URIs; the URDF's folder, its
                parents and example-robot-data's model folder are always searched.
            allow_mesh_paths: Folders (or files) outside the URDF's package tree and
                ``package_dirs`` that its meshes may be read from (see :mod:`pmp_pin.mesh_paths`).
            srdf: Optional SRDF file with reference postures.
            reference_posture: Name of the SRDF posture to start from (default ``half_sitting``
                when the SRDF has it, else the neutral posture).
            posture: Start posture overrides per joint name [deg].
            locked_joints: Joints removed from the model, fixed at the start posture.
            task_axes: World axes of the end-effector task.
            name: A short name for reports (default: the file's stem).

        Returns:
            The robot.

        Raises:
            ModelError: if the file is missing or malformed, or a name is unknown.
            MeshPathError: for a mesh that is missing, unreadable, not a mesh, or outside the
                URDF's package tree, ``package_dirs`` and ``allow_mesh_paths``.
        """
        from .urdf_checks import check_urdf

        if not isinstance(urdf, str | os.PathLike):
            raise ModelError(f"urdf must be a file path, got {urdf!r}")
        if isinstance(package_dirs, str | os.PathLike) or not isinstance(package_dirs, Iterable):
            raise ModelError(f"package_dirs must be a list of folders, got {package_dirs!r}")
        path = Path(urdf).expanduser().resolve()
        root = check_urdf(path)
        roots = MeshRoots.for_urdf(path, package_dirs, allow_mesh_paths)
        meshes = check_meshes(root, roots)
        try:
            if floating_base:
                model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
            else:
                model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"{path}: cannot parse URDF: {_first_line(exc)}") from exc
        dirs = tuple(str(d) for d in roots.search_dirs)
        q_ref = _reference_posture(model, srdf, reference_posture)
        source = ModelSource(
            path,
            dirs,
            floating_base,
            model,
            q_ref,
            meshes=meshes,
            srdf=None if srdf is None else Path(srdf).resolve(),
        )
        return cls.from_model(
            model,
            end_effector,
            q_reference=q_ref,
            posture=posture,
            locked_joints=locked_joints,
            task_axes=task_axes,
            name=name or path.stem,
            source=source,
        )

    @classmethod
    def planar7(
        cls,
        end_effector: str = "hand_tip",
        *,
        posture: Mapping[str, float] | None = None,
        locked_joints: Iterable[str] = (),
    ) -> Robot:
        """The paper's planar 7-joint body (shipped with the package), moving in the y-z plane.

        Args:
            end_effector: Name of the end-effector frame (``hand_tip``, the end of the hand).
            posture: Start posture per joint name [deg] (``ankle`` ... ``wrist``).
            locked_joints: Joints removed from the model, fixed at the start posture.

        Returns:
            The robot, with task axes ``yz``.
        """
        return cls.from_urdf(
            PLANAR7_URDF,
            end_effector,
            posture=posture,
            locked_joints=locked_joints,
            task_axes="yz",
            name="planar7",
        )

    @classmethod
    def from_example_robot_data(
        cls,
        robot_name: str,
        end_effector: str,
        *,
        floating_base: bool | None = None,
        reference_posture: str | None = None,
        posture: Mapping[str, float] | None = None,
        locked_joints: Iterable[str] = (),
        task_axes: str | Sequence[str] = "xyz",
        allow_mesh_paths: Iterable[str | os.PathLike] = (),
    ) -> Robot:
        """Load an example-robot-data model by name (``talos``, ``g1``, ``icub``, ...).

        Args:
            robot_name: A name of ``example_robot_data.robots_loader.ROBOTS``.
            end_effector: Name of the end-effector frame.
            floating_base: Override the loader's choice of a free-flyer root.
            reference_posture: SRDF posture (default: the loader's, e.g. ``half_sitting``).
            posture: Start posture overrides per joint name [deg].
            locked_joints: Joints removed from the model, fixed at the start posture.
            task_axes: World axes of the end-effector task.
            allow_mesh_paths: Extra folders its meshes may be read from (its own meshes, in the
                installed example-robot-data tree, need none).

        Returns:
            The robot.

        Raises:
            ModelError: for an unknown robot name, frame or joint.
        """
        if not isinstance(robot_name, str):
            raise ModelError(f"example-robot-data model name must be a string, got {robot_name!r}")
        loader = example_robot_data_loader(robot_name)
        from example_robot_data.utils import getModelPath

        urdf_rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        if not loader.urdf_filename:
            raise ModelError(f"example-robot-data model {robot_name!r} has no URDF")
        model_path = getModelPath(urdf_rel)
        urdf = Path(model_path) / urdf_rel
        free = loader.free_flyer if floating_base is None else floating_base
        srdf = None
        if loader.srdf_filename:
            srdf = Path(model_path) / loader.path / loader.srdf_subpath / loader.srdf_filename
        posture_name = reference_posture
        if posture_name is None and srdf is not None:
            posture_name = loader.ref_posture
        robot = cls.from_urdf(
            urdf,
            end_effector,
            floating_base=free,
            package_dirs=[os.path.join(model_path, "..", "..")],
            allow_mesh_paths=allow_mesh_paths,
            srdf=srdf,
            reference_posture=posture_name,
            posture=posture,
            locked_joints=locked_joints,
            task_axes=task_axes,
            name=robot_name,
        )
        return robot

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
        return getattr(self, "_unloaded", self)

    def with_start(self, q0: np.ndarray) -> Robot:
        """Return a copy with another start posture (same model)."""
        try:
            q0 = np.array(q0, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"start posture must be {self.nq} numbers: {exc}") from None
        other = replace(self, q0=q0, notes=list(self.notes))
        if hasattr(self, "_unloaded"):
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
                f"{src.urdf}: cannot load {kind} geometry: {_first_line(exc)}"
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


# ---------------------------------------------------------------------- helpers
def frame_id(model: pin.Model, name: str) -> int:
    """Id of the frame ``name`` in ``model``.

    Raises:
        ModelError: naming the frame and suggesting close link frames.
    """
    if not isinstance(name, str) or not model.existFrame(name):
        hint = suggestion(str(name), link_frame_names(model))
        raise ModelError(f"unknown frame {name!r}{hint}; pmp-pin inspect lists the frames")
    return model.getFrameId(name)


LINK_FRAME_TYPES = (pin.FrameType.BODY, pin.FrameType.OP_FRAME)
"""Frames of links (and operational frames): what an end-effector, a foot or a CoM frame names."""


def link_frame_names(model: pin.Model) -> list[str]:
    """Names of the link frames (``BODY``, ``OP_FRAME``), or of every frame if there are none.

    Suggestions for a frame name offer these: a joint's frame (``JOINT``, ``FIXED_JOINT``) sits
    at the joint, not on the body a config means.
    """
    names = [f.name for f in model.frames if f.type in LINK_FRAME_TYPES]
    return names or [f.name for f in model.frames]


def joint_id(model: pin.Model, name: str, what: str = "joint") -> int:
    """Id of the joint ``name`` in ``model``.

    Raises:
        ModelError: naming the joint and suggesting close names.
    """
    if not isinstance(name, str) or not model.existJointName(name) or name == "universe":
        names = list(model.names)[1:]
        raise ModelError(f"unknown {what} {name!r}{suggestion(str(name), names)}")
    return model.getJointId(name)


def joint_of_coordinate(model: pin.Model, i: int) -> str:
    """Name of the joint whose configuration coordinates include index ``i`` (``?`` if none)."""
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.idx_q <= i < joint.idx_q + joint.nq:
            return model.names[j]
    return "?"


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


def check_mass(model: pin.Model, q: np.ndarray, what: str = "the model") -> None:
    """Refuse a model without mass or whose centre of mass is not finite at ``q``.

    Raises:
        ModelError: naming ``what`` (the URDF file, when there is one).
    """
    mass = float(pin.computeTotalMass(model))  # of the links that move (not the fixed root's)
    if not (math.isfinite(mass) and mass > 0):
        raise ModelError(
            f"{what}: the links that move weigh {mass:g} kg in all (massless links): PMP needs a "
            "centre of mass and inverse dynamics needs masses; give the links <inertial> masses"
        )
    com = pin.centerOfMass(model, model.createData(), q, False)
    if not np.all(np.isfinite(com)):
        raise ModelError(f"{what}: the centre of mass is not finite ({com}) at the start posture")


def apply_posture(model: pin.Model, q: np.ndarray, posture: Mapping[str, float]) -> np.ndarray:
    """Return ``q`` with joints set from ``posture``.

    Args:
        model: The model.
        q: Configuration to start from, shape (nq,).
        posture: Value per joint name: [deg] for revolute and continuous joints, [m] for
            prismatic ones.

    Returns:
        A new configuration.

    Raises:
        ModelError: for an unknown joint or a joint with more than one degree of freedom.
    """
    q = np.array(q, dtype=float)
    for name, value in posture.items():
        jid = joint_id(model, name, "posture joint")
        joint = model.joints[jid]
        kind = joint.shortname()
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise ModelError(f"posture of joint {name!r} must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ModelError(f"posture of joint {name!r} is not finite: {value}")
        if joint.nv != 1:
            raise ModelError(
                f"posture of joint {name!r}: {kind} has {joint.nv} dofs; set it in code"
            )
        if is_prismatic(joint):
            q[joint.idx_q] = value
        elif joint.nq == 2:  # continuous joint: (cos, sin)
            q[joint.idx_q : joint.idx_q + 2] = (
                math.cos(math.radians(value)),
                math.sin(math.radians(value)),
            )
        else:
            q[joint.idx_q] = math.radians(value)
    return q


def is_prismatic(joint) -> bool:
    """Whether a Pinocchio joint model translates (``PX``/``PY``/``PZ``, prismatic unaligned)."""
    short = joint.shortname()
    return "Prismatic" in short or short in ("JointModelPX", "JointModelPY", "JointModelPZ")


def joint_value_text(joint, value: float) -> str:
    """A 1-dof joint coordinate in the unit a config gives it: ``"-12.5 deg"`` or ``"0.1200 m"``.

    Args:
        joint: The Pinocchio joint model.
        value: The coordinate [rad or m].
    """
    if is_prismatic(joint):
        return f"{value:.4f} m"
    return f"{math.degrees(value):.1f} deg"


def posture_degrees(robot: Robot, q: np.ndarray) -> dict[str, float]:
    """The actuated 1-dof joints of ``q`` in degrees (revolute) or metres (prismatic)."""
    out = {}
    for j in robot.actuated_joint_ids:
        joint = robot.model.joints[j]
        if joint.nv != 1:
            continue
        if is_prismatic(joint):
            out[robot.model.names[j]] = float(q[joint.idx_q])
        elif joint.nq == 2:
            out[robot.model.names[j]] = math.degrees(math.atan2(q[joint.idx_q + 1], q[joint.idx_q]))
        else:
            out[robot.model.names[j]] = math.degrees(q[joint.idx_q])
    return out


def example_robot_data_names() -> list[str]:
    """Names of the models example-robot-data can load."""
    from example_robot_data.robots_loader import ROBOTS

    return sorted(ROBOTS)


def example_robot_data_loader(name: str):
    """The example-robot-data loader class for ``name``.

    Raises:
        ModelError: for an unknown name, suggesting close ones.
    """
    from example_robot_data.robots_loader import ROBOTS

    if name not in ROBOTS:
        raise ModelError(f"unknown example-robot-data model {name!r}{suggestion(name, ROBOTS)}")
    loader = ROBOTS[name]
    for klass in inspect.getmro(loader):
        if klass.__name__ == "RobotLoader":
            break
        if "__init__" in vars(klass):
            raise ModelError(
                f"example-robot-data model {name!r} is assembled in code by its loader; "
                "load its URDF with robot.urdf instead"
            )
    return loader


def _restrict(full: pin.Model, reduced: pin.Model, q: np.ndarray, keep: list[int]) -> np.ndarray:
    out = np.zeros(reduced.nq)
    for j_red, j_full in enumerate(keep, start=1):
        a, b = reduced.joints[j_red], full.joints[j_full]
        out[a.idx_q : a.idx_q + a.nq] = q[b.idx_q : b.idx_q + b.nq]
    return out


def _reference_posture(
    model: pin.Model, srdf: str | os.PathLike | None, name: str | None
) -> np.ndarray:
    if srdf is None:
        if name not in (None, "neutral"):
            raise ModelError(f"reference posture {name!r} needs an SRDF file (robot.srdf)")
        return pin.neutral(model)
    srdf = Path(srdf)
    if not srdf.is_file():
        raise ModelError(f"SRDF file not found: {srdf}")
    try:
        pin.loadReferenceConfigurations(model, str(srdf), False)
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"{srdf}: cannot read reference postures: {_first_line(exc)}") from exc
    available = [entry.key() for entry in model.referenceConfigurations]
    wanted = name or ("half_sitting" if "half_sitting" in available else None)
    if wanted in (None, "neutral"):
        return pin.neutral(model)
    if wanted not in available:
        raise ModelError(
            f"{srdf}: no reference posture {wanted!r}{suggestion(wanted, available)}"
            + ("" if available else " (the SRDF has none)")
        )
    return pin.normalize(model, model.referenceConfigurations[wanted].copy())


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]
