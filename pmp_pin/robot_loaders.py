"""Where a :class:`~pmp_pin.robot.Robot` comes from: a URDF file, example-robot-data, a model.

Each loader checks what it reads (an untrusted URDF by :mod:`pmp_pin.urdf_checks`, its meshes by
:mod:`pmp_pin.mesh_paths`), builds the Pinocchio model, applies the reference and start postures,
locks joints and records the model's :class:`ModelSource` (geometry is built from it on demand).
They are the :class:`~pmp_pin.robot.Robot` class methods of the same names.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .errors import ModelError, first_line, suggestion
from .mesh_paths import MeshRoots, MeshTable, check_meshes
from .model import (
    apply_posture,
    check_mass,
    has_free_flyer,
    joint_id,
    joint_of_coordinate,
    parse_axes,
)

if TYPE_CHECKING:
    from .robot import Robot

PLANAR7_URDF = Path(__file__).resolve().parent / "data" / "planar7.urdf"
"""The paper's planar body shipped with the package (the same file as the repository's
``urdf/planar7.urdf``, both written by ``tools/generate_planar7.py``)."""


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


def from_model(
    cls: type[Robot],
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
        cls: The class to build (:class:`~pmp_pin.robot.Robot` or a subclass).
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


def from_urdf(
    cls: type[Robot],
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
        cls: The class to build (:class:`~pmp_pin.robot.Robot` or a subclass).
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
        raise ModelError(f"{path}: cannot parse URDF: {first_line(exc)}") from exc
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
    return from_model(
        cls,
        model,
        end_effector,
        q_reference=q_ref,
        posture=posture,
        locked_joints=locked_joints,
        task_axes=task_axes,
        name=name or path.stem,
        source=source,
    )


def planar7(
    cls: type[Robot],
    end_effector: str = "hand_tip",
    *,
    posture: Mapping[str, float] | None = None,
    locked_joints: Iterable[str] = (),
) -> Robot:
    """The paper's planar 7-joint body (shipped with the package), moving in the y-z plane.

    Args:
        cls: The class to build (:class:`~pmp_pin.robot.Robot` or a subclass).
        end_effector: Name of the end-effector frame (``hand_tip``, the end of the hand).
        posture: Start posture per joint name [deg] (``ankle`` ... ``wrist``).
        locked_joints: Joints removed from the model, fixed at the start posture.

    Returns:
        The robot, with task axes ``yz``.
    """
    return from_urdf(
        cls,
        PLANAR7_URDF,
        end_effector,
        posture=posture,
        locked_joints=locked_joints,
        task_axes="yz",
        name="planar7",
    )


def from_example_robot_data(
    cls: type[Robot],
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
        cls: The class to build (:class:`~pmp_pin.robot.Robot` or a subclass).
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
    robot = from_urdf(
        cls,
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


def example_robot_data_names() -> list[str]:
    """Names of the models example-robot-data can load."""
    from example_robot_data.robots_loader import ROBOTS

    return sorted(ROBOTS)


def example_robot_data_loader(name: str):
    """The example-robot-data loader class for ``name``.

    Raises:
        ModelError: for an unknown name, suggesting close ones.
    """
    from example_robot_data.robots_loader import ROBOTS, RobotLoader

    if name not in ROBOTS:
        raise ModelError(f"unknown example-robot-data model {name!r}{suggestion(name, ROBOTS)}")
    loader = ROBOTS[name]
    if loader.__init__ is not RobotLoader.__init__:  # it builds the model in code, not from files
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
        raise ModelError(f"{srdf}: cannot read reference postures: {first_line(exc)}") from exc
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
