"""Generate ``urdf/planar7.urdf`` from ``urdf/planar7_tables.yaml`` with yourdfpy.

The same bytes go to ``pmp_pin/data/planar7.urdf``, the copy shipped in the package
(``pmp_pin.Robot.planar7()``); configs and tests keep using ``urdf/planar7.urdf``.

Usage::

    python tools/generate_planar7.py            # rewrite both files
    python tools/generate_planar7.py --check    # exit 1 if either is not up to date

The links are thin boxes along +y; the transverse inertia (about y) is set to a small fraction of the
given one so the inertia tensor stays physically valid (triangle inequality) while the planar dynamics
only see I_xx.

Each link's collision geometry is a chain of spheres along it (radius: half the link's width, at
most that radius apart, from joint to joint), as motion planners model arms (cuRobo's collision
spheres): a sphere is strictly convex, so its distance to an obstacle or to another sphere is
continuously differentiable and the repulsive fields' torques are continuous. A box per link would
make them jump where a flat face turns parallel to an obstacle's (the nearest corner switches).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import yaml
import yourdfpy
from lxml import etree

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "urdf" / "planar7_tables.yaml"
URDF = ROOT / "urdf" / "planar7.urdf"
PACKAGED = ROOT / "pmp_pin" / "data" / "planar7.urdf"
AXIAL_INERTIA_FRACTION = 1e-3  # I_yy / I_xx of a slender link

COLORS = {
    "foot": (0.35, 0.35, 0.35, 1.0),
    "leg": (0.20, 0.45, 0.75, 1.0),
    "thigh": (0.20, 0.55, 0.80, 1.0),
    "pelvis": (0.85, 0.55, 0.20, 1.0),
    "trunk": (0.90, 0.65, 0.25, 1.0),
    "arm": (0.25, 0.65, 0.35, 1.0),
    "forearm": (0.30, 0.72, 0.40, 1.0),
    "hand": (0.75, 0.30, 0.30, 1.0),
}


def _origin(xyz=(0.0, 0.0, 0.0)) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, 3] = xyz
    return transform


def _material(name: str) -> yourdfpy.Material:
    return yourdfpy.Material(
        name=f"{name}_color", color=yourdfpy.Color(rgba=np.array(COLORS[name]))
    )


def _sphere_chain(
    name: str, length: float, radius: float, along: np.ndarray
) -> list[yourdfpy.Collision]:
    """Spheres of ``radius`` [m] from 0 to ``length`` [m] along ``along``, at most ``radius`` apart."""
    count = math.ceil(length / radius) + 1
    sphere = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=radius))
    return [
        yourdfpy.Collision(
            name=f"{name}_collision_{i}",
            origin=_origin(round(length * i / (count - 1), 12) * along),
            geometry=sphere,
        )
        for i in range(count)
    ]


def build_robot(tables: dict) -> yourdfpy.Robot:
    """Build the yourdfpy description of the planar body from the tables.

    Args:
        tables: The parsed content of ``planar7_tables.yaml``.

    Returns:
        The robot description (links, joints, materials).
    """
    axis = np.array(tables["joint_axis"], dtype=float)
    along = np.array(tables["link_axis"], dtype=float)
    foot = tables["foot"]
    y_min, y_max = foot["support"]
    length = y_max - y_min
    assert math.isclose(length, foot["length"]), "support interval must be the foot length"
    foot_box = yourdfpy.Geometry(box=yourdfpy.Box(size=np.array([0.12, length, foot["height"]])))
    foot_origin = _origin((0.0, 0.5 * (y_min + y_max), -0.5 * foot["height"]))
    links = [
        yourdfpy.Link(
            name="foot",
            visuals=[
                yourdfpy.Visual(
                    name="foot_visual",
                    origin=foot_origin,
                    geometry=foot_box,
                    material=_material("foot"),
                )
            ],
            collisions=[
                yourdfpy.Collision(name="foot_collision", origin=foot_origin, geometry=foot_box)
            ],
        )
    ]
    joints = []
    parent, parent_length = "foot", 0.0
    for row in tables["links"]:
        name, length, mass, inertia = row["name"], row["length"], row["mass"], row["inertia"]
        half = 0.5 * length * along
        i_axial = round(AXIAL_INERTIA_FRACTION * inertia, 12)
        inertia_tensor = np.diag([inertia, i_axial, inertia])
        width = row["width"]
        box = yourdfpy.Geometry(box=yourdfpy.Box(size=np.array([width, length, width])))
        links.append(
            yourdfpy.Link(
                name=name,
                inertial=yourdfpy.Inertial(origin=_origin(half), mass=mass, inertia=inertia_tensor),
                visuals=[
                    yourdfpy.Visual(
                        name=f"{name}_visual",
                        origin=_origin(half),
                        geometry=box,
                        material=_material(name),
                    )
                ],
                collisions=_sphere_chain(name, length, 0.5 * width, along),
            )
        )
        lo, hi = (math.radians(v) for v in row["rom_deg"])
        joints.append(
            yourdfpy.Joint(
                name=row["joint"],
                type="revolute",
                parent=parent,
                child=name,
                origin=_origin(parent_length * along),
                axis=axis,
                limit=yourdfpy.Limit(
                    effort=tables["joint_effort"],
                    velocity=tables["joint_velocity"],
                    lower=lo,
                    upper=hi,
                ),
            )
        )
        parent, parent_length = name, length
    lengths = {row["name"]: row["length"] for row in tables["links"]}
    for frame in tables["frames"]:
        links.append(yourdfpy.Link(name=frame["name"]))
        joints.append(
            yourdfpy.Joint(
                name=f"{frame['name']}_joint",
                type="fixed",
                parent=frame["link"],
                child=frame["name"],
                origin=_origin(frame["at"] * lengths[frame["link"]] * along),
            )
        )
    return yourdfpy.Robot(name=tables["name"], links=links, joints=joints)


def generate(tables_path: Path = TABLES) -> str:
    """Return the URDF text generated from a tables file.

    Args:
        tables_path: Path to the YAML tables.

    Returns:
        The URDF as a string, validated by yourdfpy.
    """
    tables = yaml.safe_load(tables_path.read_text())
    urdf = yourdfpy.URDF(robot=build_robot(tables), load_meshes=False, build_scene_graph=False)
    if not urdf.validate():
        raise RuntimeError(f"yourdfpy rejected the generated URDF: {urdf.errors}")
    header = (
        "<?xml version='1.0' encoding='utf-8'?>\n"
        "<!-- Generated by tools/generate_planar7.py from urdf/planar7_tables.yaml: do not edit. -->\n"
    )
    # yourdfpy's write_xml_string() drops keyword arguments; pretty-print its tree with lxml.
    body = etree.tostring(urdf.write_xml(), pretty_print=True).decode()
    return header + body.rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if the URDF is out of date")
    parser.add_argument("--out", type=Path, nargs="+", default=[URDF, PACKAGED])
    args = parser.parse_args(argv)
    text = generate()
    if args.check:
        stale = [p for p in args.out if not (p.exists() and p.read_text() == text)]
        print("up to date" if not stale else " ".join(f"{p} is out of date" for p in stale))
        return 0 if not stale else 1
    for path in args.out:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
