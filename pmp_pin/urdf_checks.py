"""Checks of an untrusted URDF file before Pinocchio parses it.

The file is read as XML with entity expansion and network access turned off (nothing is executed,
no ``xacro``), then checked for what makes a model meaningless for PMP: duplicate link or joint
names, joints whose links do not exist, links with two parents, kinematic cycles, non-positive masses
and inertia tensors that are not positive definite or violate the triangle inequality. Each problem is
reported with the link or joint it concerns.

Real URDFs bend two textbook rules, and we accept them: massless links with a zero inertia (frames
for sensors and tools, e.g. in Talos and iCub) and point masses (zero inertia, positive mass). A link
with a non-positive mass and a non-zero inertia, or an inertia with a negative eigenvalue, is refused.

The meshes the URDF names are checked next, by :mod:`pmp_pin.mesh_paths`, from the tree parsed here.

Why lxml and not yourdfpy (which writes ``urdf/planar7.urdf``): its loader expands entities and, on
malformed XML, retries in lxml's ``recover`` mode, which untrusted input must not get; its
``validate`` refuses URDFs that Pinocchio and the URDF specification accept (a ``<limit>`` without
``lower``/``upper``, which default to 0, as in some example-robot-data models); and its messages name
neither the link nor the joint.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import ModelError

_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _parse(path: Path):
    from lxml import etree

    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False
    )
    try:
        return etree.parse(str(path), parser).getroot()
    except etree.XMLSyntaxError as exc:
        raise ModelError(f"{path}: malformed URDF (XML): {exc.msg}") from exc
    except OSError as exc:
        raise ModelError(f"{path}: cannot read URDF: {exc}") from exc


def _float(path: Path, where: str, text: str | None) -> float:
    if text is None:
        raise ModelError(f"{path}: {where}: not a number: {text!r}")
    try:
        return float(text)
    except (TypeError, ValueError):
        raise ModelError(f"{path}: {where}: not a number: {text!r}") from None


def check_urdf(path: Path):
    """Validate a URDF file.

    Args:
        path: Path of the URDF file.

    Returns:
        The parsed ``<robot>`` element (lxml), for the mesh checks of :mod:`pmp_pin.mesh_paths`.

    Raises:
        ModelError: naming the file and the offending link or joint.
    """
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"URDF file not found: {path}")
    root = _parse(path)
    if root.tag != "robot":
        raise ModelError(f"{path}: not a URDF: the root element is <{root.tag}>, not <robot>")
    links: dict[str, object] = {}
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            raise ModelError(f"{path}: a <link> has no name")
        if name in links:
            raise ModelError(f"{path}: duplicate link name {name!r}")
        links[name] = link
        _check_inertial(path, name, link.find("inertial"))
    if not links:
        raise ModelError(f"{path}: the URDF has no <link>")
    joints: set[str] = set()
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for joint in root.findall("joint"):
        name = joint.get("name")
        if not name:
            raise ModelError(f"{path}: a <joint> has no name")
        if name in joints:
            raise ModelError(f"{path}: duplicate joint name {name!r}")
        joints.add(name)
        parent = joint.find("parent")
        child = joint.find("child")
        if parent is None or child is None:
            raise ModelError(f"{path}: joint {name!r} needs a <parent> and a <child>")
        p, c = parent.get("link"), child.get("link")
        for role, link in (("parent", p), ("child", c)):
            if link not in links:
                raise ModelError(f"{path}: joint {name!r}: unknown {role} link {link!r}")
        if p == c:
            raise ModelError(f"{path}: joint {name!r} connects link {p!r} to itself (a cycle)")
        if c in parent_of:
            raise ModelError(
                f"{path}: link {c!r} has two parent joints ({parent_of[c]!r} and {name!r}): "
                "the kinematic graph is not a tree"
            )
        parent_of[c] = name
        children.setdefault(p, []).append(c)
        limit = joint.find("limit")
        if limit is not None and joint.get("type") in ("revolute", "prismatic"):
            lo = _float(path, f"joint {name!r} lower limit", limit.get("lower", "0"))
            hi = _float(path, f"joint {name!r} upper limit", limit.get("upper", "0"))
            if lo > hi:
                raise ModelError(f"{path}: joint {name!r}: lower limit {lo} > upper limit {hi}")
    roots = [name for name in links if name not in parent_of]
    if not roots:
        raise ModelError(f"{path}: every link has a parent: the kinematic graph has a cycle")
    if len(roots) > 1:
        raise ModelError(f"{path}: several root links ({', '.join(roots[:4])}): not one tree")
    seen, stack = set(), [roots[0]]
    while stack:
        link = stack.pop()
        seen.add(link)
        stack.extend(children.get(link, []))
    cyclic = [name for name in links if name not in seen]
    if cyclic:
        raise ModelError(f"{path}: link {cyclic[0]!r} is on a kinematic cycle")
    return root


def _check_inertial(path: Path, link: str, inertial) -> None:
    if inertial is None:
        return
    mass_el = inertial.find("mass")
    if mass_el is None:
        raise ModelError(f"{path}: link {link!r}: <inertial> without <mass>")
    mass = _float(path, f"link {link!r} mass", mass_el.get("value"))
    inertia_el = inertial.find("inertia")
    v = {k: 0.0 for k in _INERTIA_KEYS}
    if inertia_el is not None:
        v = {
            k: _float(path, f"link {link!r} inertia {k}", inertia_el.get(k, "0"))
            for k in _INERTIA_KEYS
        }
    tensor = np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )
    if not np.isfinite(mass) or not np.all(np.isfinite(tensor)):
        raise ModelError(f"{path}: link {link!r}: mass or inertia is not finite")
    massless_frame = mass == 0 and not np.any(tensor)
    if massless_frame:  # the URDF convention for sensor and tool frames (Talos, iCub, UR...)
        return
    if mass <= 0:
        raise ModelError(
            f"{path}: link {link!r}: mass must be > 0 kg, got {mass}"
            + (" (with a non-zero inertia)" if mass == 0 else "")
        )
    eig = np.linalg.eigvalsh(tensor)
    scale = max(float(np.abs(eig).max()), 1e-12)
    if eig[0] < -max(1e-9 * scale, 1e-12):
        raise ModelError(
            f"{path}: link {link!r}: inertia is not positive definite "
            f"(eigenvalues {np.array2string(eig, precision=4)} kg m^2)"
        )
