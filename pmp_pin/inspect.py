"""What a robot model offers a config: its frames by kind, joints, suggested feet and hands.

``pmp-pin inspect ROBOT|URDF|CONFIG`` prints an :class:`Inspection`. The suggestions read the
model's structure, never its names (except to break a tie between equally placed sole frames):

- *chains* are the unbranched paths of the joint tree (from the floating base, or the world, to a
  leaf or a branching joint);
- a *leg* is a leaf chain of a floating-base model whose end reaches within :data:`LEG_BAND` of the
  lowest frame in the reference posture; its *foot* is the link frame of the chain's last joint that
  is most sole-like: z axis up, named like a sole, nearest to the bottom of the link's collision
  geometry;
- an *arm* is any other chain of at least :data:`ARM_MIN_DOFS` degrees of freedom that ends in a leaf
  or in shorter chains (fingers), and is not much shorter than the longest such chain (a neck is);
  its *hand* is found by walking the arm's links down to the first
  that ends or splits (the palm), ignoring leaf frames without collision geometry (tool and marker
  frames such as ``hand_tip``), which are offered first;
- a *humanoid* has a floating base, two legs and two arms.

*Link frames* (Pinocchio's ``BODY`` and ``OP_FRAME``) are the frames a config names
(``robot.end_effector``, ``support.feet``, ``support.com_frame``); ``JOINT`` and ``FIXED_JOINT``
frames sit at joints. Nothing here imports the compiled kernels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin

from .errors import ModelError, PmpError
from .limits import WALL_SHARPNESS
from .model import LINK_FRAME_TYPES, has_free_flyer
from .robot import Robot
from .robot_loaders import example_robot_data_loader, example_robot_data_names

if TYPE_CHECKING:
    from .config import Config

FRAME_KINDS = {
    pin.FrameType.BODY: "body",
    pin.FrameType.OP_FRAME: "op",
    pin.FrameType.JOINT: "joint",
    pin.FrameType.FIXED_JOINT: "fixed",
    pin.FrameType.SENSOR: "sensor",
}
"""Pinocchio's frame types and their names in the report."""

ARM_MIN_DOFS = 4
"""An arm chain has at least this many degrees of freedom (a neck or a finger has fewer)."""

ARM_LENGTH_FRACTION = 0.5
"""An arm is at least this fraction as long, joint to joint, as the longest arm-like chain (Romeo's
4-dof neck is a quarter of its arm)."""

LEG_BAND = 0.05
"""[m] a leg's end reaches this close to the lowest frame of the reference posture."""

AT_LIMIT_WALLS = 3.0
"""A joint this many wall lengths (range / k) or closer to a limit is reported *at a limit*: its
range wall pushes with at least ``exp(-3)`` = 5 % of its gain."""

SOLE_UP = 0.95
"""A sole frame's z axis has at least this vertical component."""

ORIGIN_FRAME_DISTANCE = 0.01
"""[m] a link frame this close to the world origin is named as where the origin is."""

TESTED_HUMANOIDS = ("g1", "icub", "talos")
"""example-robot-data models this repository's tests and ``configs/humanoids`` run."""


@dataclass(frozen=True)
class JointInfo:
    """One actuated joint, in the units a config uses.

    Attributes:
        name: Joint name.
        kind: ``revolute``, ``continuous``, ``prismatic``, or Pinocchio's short name.
        unit: ``deg`` (revolute, continuous), ``m`` (prismatic) or ``""`` (multi-dof).
        lower: Lower limit [unit], None when unlimited.
        upper: Upper limit [unit], None when unlimited.
        effort: Effort limit [N m or N], None when the model gives none.
        reference: Value in the reference posture [unit] (1-dof joints), else None.
        start: Value in the start posture [unit] (1-dof joints), else None.
    """

    name: str
    kind: str
    unit: str
    lower: float | None
    upper: float | None
    effort: float | None
    reference: float | None
    start: float | None


@dataclass(frozen=True)
class AtLimit:
    """A joint at (or within :data:`AT_LIMIT_WALLS` wall lengths of) a limit.

    Attributes:
        joint: Joint name.
        posture: ``reference`` or ``start``.
        side: ``lower`` or ``upper``.
        margin: Distance to that limit [deg or m], negative beyond it.
        walls: The margin in wall lengths.
    """

    joint: str
    posture: str
    side: str
    margin: float
    walls: float


@dataclass(frozen=True)
class Foot:
    """A suggested foot.

    Attributes:
        frame: The most sole-like link frame on the leg's last link.
        joint: The leg's last joint.
        z: Height of ``frame`` in the start posture [m].
        sole_z: Lowest point of the link's collision geometry [m], None without geometry.
        others: The other link frames of that link, most sole-like first.
    """

    frame: str
    joint: str
    z: float
    sole_z: float | None
    others: tuple[str, ...]


@dataclass(frozen=True)
class Hand:
    """A suggested hand.

    Attributes:
        frames: Candidate end-effector frames, best first: the palm's tool frames, then the palm.
        joint: The arm's last joint.
        side: ``left`` / ``right`` (floating base, by the palm's world y), else None.
    """

    frames: tuple[str, ...]
    joint: str
    side: str | None


@dataclass
class Inspection:
    """What ``pmp-pin inspect`` reports about one robot.

    Attributes:
        name: Robot name.
        source: Where it came from (model name, URDF path or config file).
        floating_base: Whether the model has a free-flyer root.
        nq: Configuration size.
        nv: Velocity size.
        mass: Total mass [kg].
        reference_posture: Name of the reference posture (SRDF entry or ``neutral``), if known.
        end_effector: The configured end-effector (a config only), else None.
        locked_joints: Joints locked by the config.
        frames: Frame names by kind (``body``, ``op``, ``joint``, ``fixed``, ``sensor``).
        joints: The actuated joints.
        at_limit: Joints at a limit in the reference and start postures.
        feet: Suggested feet (floating base only).
        hands: Suggested hands.
        humanoid: Floating base, two legs, two arms.
        origin_frame: A link frame at the world origin (within 1 cm) in the start posture.
        notes: Anything that limited the analysis (missing geometry).
    """

    name: str
    source: str
    floating_base: bool
    nq: int
    nv: int
    mass: float
    reference_posture: str | None
    end_effector: str | None
    locked_joints: list[str]
    frames: dict[str, list[str]]
    joints: list[JointInfo]
    at_limit: list[AtLimit]
    feet: list[Foot]
    hands: list[Hand]
    humanoid: bool
    origin_frame: str | None
    notes: list[str] = field(default_factory=list)

    @property
    def link_frames(self) -> list[str]:
        """Body and op frames: the frames a config names."""
        return self.frames["body"] + self.frames["op"]

    @property
    def feet_z(self) -> float | None:
        """Mean height of the suggested feet frames in the start posture [m]."""
        return float(np.mean([f.z for f in self.feet])) if self.feet else None

    @property
    def sole_z(self) -> float | None:
        """Lowest point of the suggested feet's collision geometry [m]."""
        values = [f.sole_z for f in self.feet if f.sole_z is not None]
        return float(min(values)) if values else None

    def to_dict(self) -> dict:
        """The report as plain JSON types (``feet`` and ``hands`` are frame names, best first)."""
        return {
            "name": self.name,
            "source": self.source,
            "floating_base": self.floating_base,
            "humanoid": self.humanoid,
            "nq": self.nq,
            "nv": self.nv,
            "mass_kg": self.mass,
            "reference_posture": self.reference_posture,
            "end_effector": self.end_effector,
            "locked_joints": list(self.locked_joints),
            "frames": {kind: list(names) for kind, names in self.frames.items()},
            "link_frames": self.link_frames,
            "joints": [vars(j) for j in self.joints],
            "at_limit": [vars(a) for a in self.at_limit],
            "feet": [f.frame for f in self.feet],
            "hands": [h.frames[0] for h in self.hands],
            "feet_detail": [{**vars(f), "others": list(f.others)} for f in self.feet],
            "hands_detail": [{**vars(h), "frames": list(h.frames)} for h in self.hands],
            "ground": {
                "feet_z_m": self.feet_z,
                "sole_z_m": self.sole_z,
                "origin_frame": self.origin_frame,
            },
            "notes": list(self.notes),
        }

    def text(self) -> str:
        """The report for a terminal."""
        base = "floating base" if self.floating_base else "fixed base"
        kind = ", humanoid" if self.humanoid else ""
        lines = [
            f"{self.name} ({self.source}): {base}{kind}, nq={self.nq}, nv={self.nv}, "
            f"{len(self.joints)} actuated joints, mass {self.mass:.2f} kg",
            f"reference posture: {self.reference_posture or 'given in code'}",
        ]
        if self.end_effector:
            lines.append(f"end-effector: {self.end_effector}")
        if self.locked_joints:
            lines.append(f"locked joints: {', '.join(self.locked_joints)}")
        n_frames = sum(len(v) for v in self.frames.values())
        lines += ["", f"frames ({n_frames}); link frames (body, op) are what a config names:"]
        for kind_name, names in self.frames.items():
            if names:
                lines.append(f"  {kind_name} ({len(names)}): {', '.join(names)}")
        lines += ["", _joint_table(self.joints)]
        if self.at_limit:
            lines += [
                "",
                f"at a limit (within {AT_LIMIT_WALLS:g} range-wall lengths): lock the joint "
                "(robot.locked_joints) or move it (robot.posture)",
            ]
            for a in self.at_limit:
                unit = _unit_of(self.joints, a.joint)
                where = "from" if a.margin >= 0 else "beyond"
                lines.append(
                    f"  {a.joint}: {a.posture} posture, {abs(a.margin):.3g} {unit} {where} its "
                    f"{a.side} limit ({a.walls:.2f} wall lengths)"
                )
        lines.append("")
        if self.feet:
            lines.append("suggested feet (support.feet): " + ", ".join(f.frame for f in self.feet))
            for f in self.feet:
                others = f" (same link: {', '.join(f.others)})" if f.others else ""
                lines.append(f"  {f.frame}: on {f.joint}, z = {f.z:+.3f} m{others}")
        elif self.floating_base:
            lines.append("suggested feet: none found (no leaf chain reaches the lowest frame)")
        else:
            lines.append("suggested feet: none (fixed base: the model is held by the world)")
        if self.hands:
            lines.append(
                "suggested hands (robot.end_effector): "
                + ", ".join(h.frames[0] for h in self.hands)
            )
            for h in self.hands:
                side = f"{h.side} " if h.side else ""
                lines.append(f"  {side}arm ending at {h.joint}: {', '.join(h.frames)}")
        else:
            lines.append(f"suggested hands: none (no chain of >= {ARM_MIN_DOFS} dofs)")
        lines.append(_origin_line(self))
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


# ---------------------------------------------------------------------- loading
class Loaded(NamedTuple):
    """A robot to inspect and where it came from.

    Attributes:
        robot: The robot.
        source: Model name, URDF path or config file.
        reference_posture: Name of its reference posture, if known.
        config: The config it was read from, or None.
    """

    robot: Robot
    source: str
    reference_posture: str | None
    config: Config | None


def load(target: str | Path, *, floating_base: bool = False) -> Loaded:
    """The robot named by ``target``: an example-robot-data name, a URDF file or a YAML config.

    A config's robot is loaded as a run loads it (locked joints, start posture); a bare model
    starts at its reference posture, with the world frame standing in for the end-effector.

    Args:
        target: Model name, ``.urdf`` path, or ``.yaml`` / ``.yml`` config path.
        floating_base: Add a free-flyer root to a URDF (example-robot-data models and configs
            say themselves).

    Raises:
        PmpError: for an unknown model name (close names suggested) or a missing file.
    """
    text = str(target)
    path = Path(text).expanduser()
    if path.suffix.lower() in (".yaml", ".yml"):
        from .config import load_config
        from .loading import load_robot  # the run's own loader (errors name robot.* keys)

        config = load_config(path)
        try:
            robot = load_robot(config)
        except PmpError as exc:
            raise exc.at(file=config.file_label) from None
        return Loaded(robot, config.file_label, _posture_name(config), config)
    if path.suffix.lower() in (".urdf", ".xml") or path.exists() or "/" in text:
        if not path.is_file():
            raise ModelError(f"{text}: no such URDF file")
        robot = Robot.from_urdf(path, "universe", floating_base=floating_base)
        return Loaded(robot, str(path), "neutral", None)
    loader = example_robot_data_loader(text)
    robot = Robot.from_example_robot_data(text, "universe")
    posture = loader.ref_posture if loader.srdf_filename else "neutral"
    return Loaded(robot, f"example-robot-data {text}", posture, None)


def _posture_name(config: Config) -> str:
    """The name of a config's reference posture (the rule of :meth:`Robot.from_urdf`)."""
    spec = config.spec.robot
    if spec.reference_posture:
        return spec.reference_posture
    if spec.example_robot_data is not None:
        loader = example_robot_data_loader(spec.example_robot_data)
        return loader.ref_posture if loader.srdf_filename else "neutral"
    return "the SRDF's half_sitting, if it has one" if spec.srdf else "neutral"


# ---------------------------------------------------------------------- analysis
def inspect_robot(
    robot: Robot,
    *,
    source: str = "",
    reference_posture: str | None = None,
    sharpness: float = WALL_SHARPNESS,
    end_effector: str | None = None,
    locked_joints: tuple[str, ...] = (),
) -> Inspection:
    """Report on ``robot``: frames, joints, joints at a limit, suggested feet and hands.

    Args:
        robot: The robot (its start posture ``q0`` places the feet and the origin).
        source: Label of where the robot came from.
        reference_posture: Name of its reference posture, for the report.
        sharpness: ``k`` of the range walls that defines "at a limit".
        end_effector: The configured end-effector, for the report.
        locked_joints: Joints the config locked, for the report.

    Returns:
        The inspection.
    """
    model = robot.model
    notes: list[str] = []
    geometry = None
    if robot.source is not None and robot.source.urdf is not None:
        try:
            geometry = robot.geometry("collision")
        except ModelError as exc:
            notes.append(f"no collision geometry ({exc}): feet and hands from frames only")
    chains = _chains(model)
    data_ref = _placements(model, robot.q_reference)
    data = _placements(model, robot.q0)
    legs = _legs(model, chains, data_ref) if has_free_flyer(model) else []
    arms = _arms(model, chains, legs)
    lowest = _lowest_geometry(model, data, geometry)
    with_geometry = set()
    if geometry is not None:
        with_geometry = {model.frames[obj.parentFrame].name for obj in geometry.geometryObjects}
    feet = [_foot(model, data, chain[-1], lowest.get(chain[-1])) for chain in legs]
    # The link tree of the model before locking: Pinocchio leaves a locked joint's frame as its
    # own parent.
    full = robot.source.full_model if robot.source is not None else model
    tree = _link_tree(full)
    hands = [_hand(model, data, chain, tree, with_geometry) for chain in arms]
    hands.sort(key=lambda h: {"left": 0, "right": 1}.get(h.side or "", 2))
    frames: dict[str, list[str]] = {kind: [] for kind in FRAME_KINDS.values()}
    for f in model.frames:
        frames.setdefault(FRAME_KINDS.get(f.type, "other"), []).append(f.name)
    joints = [_joint_info(robot, j) for j in robot.actuated_joint_ids]
    at_limit = _at_limit(robot, robot.q_reference, "reference", sharpness)
    if not np.array_equal(robot.q0, robot.q_reference):
        at_limit += _at_limit(robot, robot.q0, "start", sharpness)
    return Inspection(
        name=robot.name,
        source=source or robot.name,
        floating_base=robot.floating_base,
        nq=robot.nq,
        nv=robot.nv,
        mass=robot.total_mass(),
        reference_posture=reference_posture,
        end_effector=end_effector,
        locked_joints=list(locked_joints),
        frames=frames,
        joints=joints,
        at_limit=at_limit,
        feet=feet,
        hands=hands,
        humanoid=robot.floating_base and len(legs) == 2 and len(arms) == 2,
        origin_frame=_origin_frame(model, data),
        notes=notes,
    )


def inspect_target(target: str | Path, *, floating_base: bool = False) -> Inspection:
    """:func:`load` then :func:`inspect_robot` (with a config's own range-wall sharpness)."""
    robot, source, posture, config = load(target, floating_base=floating_base)
    if config is None:
        return inspect_robot(robot, source=source, reference_posture=posture)
    spec = config.spec
    return inspect_robot(
        robot,
        source=source,
        reference_posture=posture,
        sharpness=spec.fields.rom.sharpness,
        end_effector=robot.end_effector,
        locked_joints=tuple(spec.robot.locked_joints),
    )


def humanoid_names() -> dict[str, bool | None]:
    """Whether each example-robot-data model is a humanoid (None: cannot be loaded as a URDF)."""
    out: dict[str, bool | None] = {}
    for name in example_robot_data_names():
        try:
            robot = Robot.from_example_robot_data(name, "universe")
        except (PmpError, RuntimeError, ValueError, OSError):  # assembled in code, or refused
            out[name] = None
            continue
        model = robot.model
        if not has_free_flyer(model):
            out[name] = False
            continue
        chains = _chains(model)
        legs = _legs(model, chains, _placements(model, robot.q_reference))
        out[name] = len(legs) == 2 and len(_arms(model, chains, legs)) == 2
    return out


def catalogue() -> str:
    """``pmp-pin robots``: one model a line, humanoids and the ones tested here marked."""
    kinds = humanoid_names()
    width = max(len(n) for n in kinds)
    lines = []
    for name, humanoid in kinds.items():
        marks = []
        if humanoid:
            marks.append("humanoid")
        if name in TESTED_HUMANOIDS:
            marks.append("tested here (configs/humanoids)")
        if humanoid is None:
            marks.append("not classified (assembled in code, or its URDF is refused)")
        lines.append(f"{name:<{width}}  {', '.join(marks)}".rstrip())
    return "\n".join(lines)


# ---------------------------------------------------------------------- helpers
def _placements(model: pin.Model, q: np.ndarray) -> pin.Data:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data


def _chains(model: pin.Model) -> list[list[int]]:
    """The unbranched joint paths, each from its first joint to a leaf or a branching joint."""
    children: list[list[int]] = [[] for _ in range(model.njoints)]
    for j in range(1, model.njoints):
        children[model.parents[j]].append(j)
    root = 1 if has_free_flyer(model) else 0
    chains = []
    for j in range(root + 1, model.njoints):
        parent = model.parents[j]
        if parent != root and len(children[parent]) == 1:
            continue  # inside a chain
        chain = [j]
        while len(children[chain[-1]]) == 1:
            chain.append(children[chain[-1]][0])
        chains.append(chain)
    return chains


def _dofs(model: pin.Model, chain: list[int]) -> int:
    return sum(model.joints[j].nv for j in chain)


def _is_leaf(model: pin.Model, joint: int) -> bool:
    return all(model.parents[j] != joint for j in range(joint + 1, model.njoints))


def _legs(model: pin.Model, chains: list[list[int]], data: pin.Data) -> list[list[int]]:
    """Leaf chains whose last joint's frames reach the lowest frame (reference posture)."""
    height = np.array([data.oMf[i].translation[2] for i in range(model.nframes)])
    on_robot = [i for i, f in enumerate(model.frames) if f.parentJoint > 0]
    if not on_robot:
        return []
    lowest = height[on_robot].min()
    legs = []
    for chain in chains:
        if not _is_leaf(model, chain[-1]) or _dofs(model, chain) < 2:
            continue
        ends = [i for i in on_robot if model.frames[i].parentJoint == chain[-1]]
        if ends and height[ends].min() <= lowest + LEG_BAND:
            legs.append(chain)
    return legs


def _length(model: pin.Model, chain: list[int]) -> float:
    """Length of a chain from its first joint to its last [m] (posture-independent)."""
    return float(sum(np.linalg.norm(model.jointPlacements[j].translation) for j in chain[1:]))


def _arms(model: pin.Model, chains: list[list[int]], legs: list[list[int]]) -> list[list[int]]:
    """Chains of >= ARM_MIN_DOFS dofs, not legs, ending in a leaf or in shorter chains (fingers).

    Of these, the ones at least :data:`ARM_LENGTH_FRACTION` as long as the longest (a neck is
    shorter).
    """
    starts = {chain[0]: chain for chain in chains}
    found = []
    for chain in chains:
        if chain in legs or _dofs(model, chain) < ARM_MIN_DOFS:
            continue
        after = [starts[j] for j in range(1, model.njoints) if model.parents[j] == chain[-1]]
        if all(_dofs(model, c) < ARM_MIN_DOFS for c in after):
            found.append(chain)
    lengths = [_length(model, c) for c in found]
    longest = max(lengths, default=0.0)
    return [c for c, n in zip(found, lengths, strict=True) if n >= ARM_LENGTH_FRACTION * longest]


def _lowest_geometry(model: pin.Model, data: pin.Data, geometry) -> dict[int, float]:
    """Lowest world z of the collision geometry on each joint [m] (posture of ``data``)."""
    from .soles import geometry_points

    if geometry is None:
        return {}
    out: dict[int, float] = {}
    for obj in geometry.geometryObjects:
        try:
            points = geometry_points(obj.geometry) * np.asarray(obj.meshScale, dtype=float)
        except ModelError:
            continue
        oMg = data.oMi[obj.parentJoint] * obj.placement
        z = float((points @ oMg.rotation.T + oMg.translation)[:, 2].min())
        out[obj.parentJoint] = min(out.get(obj.parentJoint, math.inf), z)
    return out


def _foot(model: pin.Model, data: pin.Data, joint: int, sole_z: float | None) -> Foot:
    frames = [
        i
        for i, f in enumerate(model.frames)
        if f.parentJoint == joint and f.type in LINK_FRAME_TYPES
    ]
    heights = {i: float(data.oMf[i].translation[2]) for i in frames}
    plane = sole_z if sole_z is not None else min(heights.values())

    def rank(i: int) -> tuple:
        up = data.oMf[i].rotation[2, 2] >= SOLE_UP
        sole_named = "sole" in model.frames[i].name.lower()
        return (not up, not sole_named, abs(heights[i] - plane), i)

    ordered = sorted(frames, key=rank)
    best = ordered[0]
    return Foot(
        frame=model.frames[best].name,
        joint=model.names[joint],
        z=heights[best],
        sole_z=sole_z,
        others=tuple(model.frames[i].name for i in ordered[1:]),
    )


def _link_tree(model: pin.Model) -> dict[str, list[str]]:
    """Child link frames of each link frame (and of ``universe``), by name."""
    children: dict[str, list[str]] = {model.frames[0].name: []}
    for f in model.frames:
        if f.type in LINK_FRAME_TYPES:
            children.setdefault(f.name, [])
    for i, f in enumerate(model.frames):
        if i and f.type in LINK_FRAME_TYPES:
            children[model.frames[_parent_link(model, i)].name].append(f.name)
    return children


def _parent_link(model: pin.Model, frame: int) -> int:
    """The nearest link frame above ``frame`` (0, the world, at the top)."""
    parent = model.frames[frame].parentFrame
    while parent != 0 and model.frames[parent].type not in LINK_FRAME_TYPES:
        parent = model.frames[parent].parentFrame
    return parent


def _hand(
    model: pin.Model,
    data: pin.Data,
    chain: list[int],
    tree: dict[str, list[str]],
    with_geometry: set[str],
) -> Hand:
    """Walk the arm's links down to the palm: the first link that ends or splits."""
    current = next(
        f.name
        for f in model.frames
        if f.parentJoint == chain[0] and f.type in LINK_FRAME_TYPES and f.name in tree
    )
    while True:
        real = [k for k in tree[current] if tree[k] or k in with_geometry]
        if len(real) != 1:
            break
        current = real[0]
    tools = [k for k in tree[current] if not tree[k] and k not in with_geometry]
    palm = model.getFrameId(current)
    side = None
    if has_free_flyer(model):
        side = "left" if data.oMf[palm].translation[1] > 0 else "right"
    return Hand(
        frames=(*tools, current),
        joint=model.names[model.frames[palm].parentJoint],
        side=side,
    )


def _origin_frame(model: pin.Model, data: pin.Data) -> str | None:
    for i, f in enumerate(model.frames):
        near = np.linalg.norm(data.oMf[i].translation) <= ORIGIN_FRAME_DISTANCE
        if i > 0 and f.type in LINK_FRAME_TYPES and near:
            return f.name
    return None


def _kind(joint) -> tuple[str, str]:
    """The kind of a joint and the unit a config gives its value in."""
    short = joint.shortname()
    if joint.nv != 1:
        return short.replace("JointModel", "").lower(), ""
    if "Prismatic" in short or short[-2:] in ("PX", "PY", "PZ"):
        return "prismatic", "m"
    if joint.nq == 2:
        return "continuous", "deg"
    return "revolute", "deg"


def _value(joint, q: np.ndarray, unit: str) -> float | None:
    if unit == "m":
        return float(q[joint.idx_q])
    if unit == "deg" and joint.nq == 2:
        return math.degrees(math.atan2(q[joint.idx_q + 1], q[joint.idx_q]))
    if unit == "deg":
        return math.degrees(q[joint.idx_q])
    return None


def _in_unit(value: float, unit: str) -> float | None:
    if not math.isfinite(value):
        return None
    return math.degrees(value) if unit == "deg" else float(value)


def _joint_info(robot: Robot, j: int) -> JointInfo:
    model = robot.model
    joint = model.joints[j]
    kind, unit = _kind(joint)
    limited = joint.nq == 1 and joint.nv == 1
    lower = _in_unit(model.lowerPositionLimit[joint.idx_q], unit) if limited else None
    upper = _in_unit(model.upperPositionLimit[joint.idx_q], unit) if limited else None
    effort = None
    if joint.nv == 1:
        value = float(model.effortLimit[joint.idx_v])
        effort = value if math.isfinite(value) and value > 0 else None
    return JointInfo(
        name=model.names[j],
        kind=kind,
        unit=unit,
        lower=lower,
        upper=upper,
        effort=effort,
        reference=_value(joint, robot.q_reference, unit),
        start=_value(joint, robot.q0, unit),
    )


def _at_limit(robot: Robot, q: np.ndarray, posture: str, sharpness: float) -> list[AtLimit]:
    model = robot.model
    out = []
    for j in robot.actuated_joint_ids:
        joint = model.joints[j]
        if joint.nq != 1 or joint.nv != 1:
            continue
        lower = model.lowerPositionLimit[joint.idx_q]
        upper = model.upperPositionLimit[joint.idx_q]
        if not (math.isfinite(lower) and math.isfinite(upper)):
            continue
        wall = (upper - lower) / sharpness
        value = q[joint.idx_q]
        side, margin = (
            ("lower", value - lower)
            if value - lower <= upper - value
            else (
                "upper",
                upper - value,
            )
        )
        if margin <= AT_LIMIT_WALLS * wall:
            unit = _kind(joint)[1]
            out.append(
                AtLimit(
                    joint=model.names[j],
                    posture=posture,
                    side=side,
                    margin=float(math.degrees(margin) if unit == "deg" else margin),
                    walls=float(margin / wall) if wall > 0 else 0.0,
                )
            )
    return out


def _unit_of(joints: list[JointInfo], name: str) -> str:
    return next((j.unit for j in joints if j.name == name), "")


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _joint_table(joints: list[JointInfo]) -> str:
    width = max([len(j.name) for j in joints] + [5])
    head = (
        f"joints ({len(joints)} actuated; deg for revolute, m for prismatic; effort in N m or N):"
    )
    rows = [
        head,
        f"  {'joint':<{width}}  {'kind':<10} {'lower':>8} {'upper':>8} {'effort':>8} "
        f"{'reference':>9} {'start':>8}",
    ]
    for j in joints:
        digits = 3 if j.unit == "m" else 1
        rows.append(
            f"  {j.name:<{width}}  {j.kind:<10} {_fmt(j.lower, digits):>8} "
            f"{_fmt(j.upper, digits):>8} {_fmt(j.effort):>8} {_fmt(j.reference, digits):>9} "
            f"{_fmt(j.start, digits):>8}"
        )
    return "\n".join(rows)


def _origin_line(report: Inspection) -> str:
    where = f"at frame {report.origin_frame!r}" if report.origin_frame else "not at a link frame"
    if report.feet_z is None:
        return f"world origin: {where}"
    text = f"world origin: {where}; the feet frames are at z = {report.feet_z:+.3f} m"
    if report.sole_z is not None:
        text += f", their collision geometry reaches down to z = {report.sole_z:+.3f} m"
    return text + " (an absolute task.target is in this frame)"
