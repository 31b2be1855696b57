"""Which files a URDF may make us read: one resolver for every mesh Pinocchio, coal and the viewer open.

A URDF names its meshes (``<link><visual|collision><geometry><mesh filename=...>``); Pinocchio hands
them to coal (assimp), and the viewer embeds them, comments included, in ``scene.html``. An untrusted
URDF must not turn that into a way of reading other files (``/etc/passwd``, an ``.obj`` next to
someone's notes). So every mesh is resolved here, *before* Pinocchio builds any geometry, and
Pinocchio is then given a copy of the URDF whose mesh filenames are the resolved absolute paths: it
never sees a path this module has not checked.

Resolution:

- ``package://NAME/rest`` is looked up as ``DIR/NAME/rest`` in the package dirs, in Pinocchio's order:
  ``robot.package_dirs``, the URDF's folder and its three parents, ``ROS_PACKAGE_PATH``,
  example-robot-data's ``share`` folder; the first file that exists is the one;
- ``file://path`` and plain paths: relative to the URDF's folder (absolute ones as they are);
- any other URI scheme (``http://``, ``model://``...) is refused.

Confinement: the resolved path, with every symlink and ``..`` resolved, must lie inside one of

- the URDF's *package tree*: its own folder, or its parent when that parent holds a ``package.xml``
  (the ROS layout ``pkg/package.xml``, ``pkg/urdf/robot.urdf``, ``package://pkg/meshes/...``);
- a folder of ``robot.package_dirs`` or of ``ROS_PACKAGE_PATH`` (declared by the user);
- example-robot-data's installed models (``share/example-robot-data``: public, read-only data);
- a folder (or file) listed in ``robot.allow_mesh_paths``.

A mesh must also be a regular file with a mesh suffix (:data:`MESH_SUFFIXES`), at most
:data:`MAX_MESH_BYTES`, readable, and look like its format (an STL is ``solid`` text or a binary STL of
its size, a COLLADA file has a ``<COLLADA`` root, ...). The files a mesh pulls in are confined the
same way: an OBJ's ``mtllib`` (assimp opens it) and a COLLADA file's ``library_images`` textures
(meshcat embeds them in the page as data URLs); a texture must exist and be an image. So are the
URDF's material ``<texture filename>`` (Pinocchio keeps them as ``meshTexturePath``).

Nothing is stripped: a URDF with one mesh that breaks a rule is refused as a whole
(:class:`~pmp_pin.errors.MeshPathError`, naming the URDF, the link, the mesh filename and why).
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .errors import MeshPathError

MESH_SUFFIXES = (".stl", ".obj", ".dae", ".ply")
"""Mesh formats a URDF may name (case-insensitive): what coal (assimp) and the viewer both read."""

TEXTURE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tga", ".tif", ".tiff", ".webp")
"""Image formats a COLLADA mesh may use as a texture (case-insensitive)."""

MAX_MESH_BYTES = 64 * 2**20
"""[bytes] largest mesh or texture file read (the largest of example-robot-data is 29 MB)."""

COLLADA_NS = "{http://www.collada.org/2005/11/COLLADASchema}"
"""Namespace of COLLADA 1.4, the only one whose ``library_images`` meshcat reads."""

_SCHEME = re.compile(r"^([a-zA-Z][a-zA-Z0-9+.-]*)://")
_MTLLIB = re.compile(rb"^[ \t]*mtllib[ \t]+([^\r\n]*?)[ \t]*\r?$", re.MULTILINE)
_SNIFF_BYTES = 64 * 1024


@dataclass(frozen=True)
class MeshRoots:
    """Where one URDF's meshes are looked up and where they may lie.

    Attributes:
        urdf: The URDF file (absolute, symlinks resolved).
        search_dirs: Folders ``package://NAME/...`` is looked up in, in order.
        roots: Folders (or files) a resolved mesh must lie inside, symlinks resolved.
    """

    urdf: Path
    search_dirs: tuple[Path, ...]
    roots: tuple[Path, ...]
    _folders: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def for_urdf(
        cls,
        urdf: str | os.PathLike,
        package_dirs: Iterable[str | os.PathLike] = (),
        allow_mesh_paths: Iterable[str | os.PathLike] = (),
    ) -> MeshRoots:
        """The search folders and the allowed roots of a URDF.

        Args:
            urdf: The URDF file.
            package_dirs: Extra folders holding packages (``robot.package_dirs``).
            allow_mesh_paths: Folders or files meshes may also be read from
                (``robot.allow_mesh_paths``).

        Raises:
            MeshPathError: for an entry of ``allow_mesh_paths`` that does not exist.
        """
        urdf = Path(os.path.realpath(Path(urdf).expanduser()))
        explicit = [Path(os.path.realpath(Path(d).expanduser())) for d in package_dirs]
        ros = [
            Path(os.path.realpath(p))
            for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)
            if p
        ]
        share = example_robot_data_share()
        search = [*explicit, *list(urdf.parents)[:4], *ros, *([share] if share else [])]
        allowed = []
        for entry in allow_mesh_paths:
            path = Path(os.path.realpath(Path(entry).expanduser()))
            if not path.exists():
                raise MeshPathError(f"allowed mesh path not found: {entry}")
            allowed.append(path)
        own = [urdf.parent]
        if (urdf.parent.parent / "package.xml").is_file():
            own.append(urdf.parent.parent)
        erd = [share / "example-robot-data"] if share else []
        roots = [*own, *explicit, *ros, *erd, *allowed]
        return cls(urdf, tuple(dict.fromkeys(search)), tuple(dict.fromkeys(roots)))

    def allows(self, path: Path) -> bool:
        """Whether a resolved path (symlinks resolved) lies inside one of the roots."""
        text = str(path)
        return any(text == str(r) or text.startswith(os.path.join(r, "")) for r in self.roots)

    def realpath(self, path: str | os.PathLike) -> Path:
        """``os.path.realpath``, each folder resolved once per URDF (meshes share a few folders)."""
        folder, name = os.path.split(os.fspath(path))  # no lexical '..' folding: symlinks first
        if name in ("", ".", "..") or os.path.islink(path):
            return Path(os.path.realpath(path))
        if folder not in self._folders:
            self._folders[folder] = os.path.realpath(folder)
        return Path(self._folders[folder], name)


@dataclass(frozen=True)
class MeshFile:
    """One mesh of a URDF and the file it resolved to.

    Attributes:
        link: The link whose geometry names the mesh.
        kind: ``"visual"`` or ``"collision"``.
        filename: The filename as the URDF writes it.
        path: The file read (absolute, symlinks resolved).
    """

    link: str
    kind: str
    filename: str
    path: Path


@dataclass(frozen=True)
class MeshTable:
    """The checked meshes of a URDF and the URDF Pinocchio builds geometry from.

    Attributes:
        urdf: The URDF file.
        meshes: Every mesh of every link's visual and collision geometry.
        files: Every file approved: the meshes and what they pull in (textures, materials), as
            absolute paths with symlinks resolved.
        xml: The URDF with each mesh filename replaced by its resolved path (give this to
            ``pin.buildGeomFromUrdfString``, never the original file).
    """

    urdf: Path
    meshes: tuple[MeshFile, ...]
    files: frozenset[str]
    xml: str

    def approves(self, path: str | os.PathLike) -> bool:
        """Whether ``path`` is a file this table approved (after resolving symlinks)."""
        return os.path.realpath(path) in self.files

    def load_error(self, kind: str, text: str) -> MeshPathError | None:
        """The error of a mesh that coal (assimp) could not load, from its exception text.

        Coal's text starts with its own source file and function; the reason is on the lines
        after ``message:``. Returns None when the text names none of this URDF's meshes.
        """
        mesh = next((m for m in self.meshes if m.kind == kind and str(m.path) in text), None)
        if mesh is None:
            return None
        reason = text.split("message:", 1)[-1]
        lines = [
            line.strip()
            for line in reason.splitlines()
            if line.strip() and not line.strip().startswith(("Hint:", "Could not load resource"))
        ]
        return MeshPathError(
            f"{self.urdf}: link {mesh.link!r}: {kind} mesh {mesh.filename!r}: coal (assimp) cannot "
            f"load {mesh.path}: {'; '.join(lines) or 'no reason given'}"
        )


def example_robot_data_share() -> Path | None:
    """example-robot-data's ``share`` folder (holding ``example-robot-data/robots``), or None."""
    try:
        from example_robot_data.utils import getModelPath

        return Path(os.path.realpath(Path(getModelPath("")).parent.parent))
    except (ImportError, OSError):  # pragma: no cover - example-robot-data is a dependency
        return None


def check_meshes(urdf_root, roots: MeshRoots) -> MeshTable:
    """Resolve and check every mesh of a parsed URDF.

    Args:
        urdf_root: The ``<robot>`` element (lxml) of the URDF.
        roots: Where its meshes are looked up and may lie.

    Returns:
        The table of resolved meshes, with the rewritten URDF.

    Raises:
        MeshPathError: for the first mesh that is missing, unreadable, not a mesh or outside the
            roots, naming the URDF, the link and the mesh filename.
    """
    from lxml import etree

    root = etree.fromstring(etree.tostring(urdf_root))  # a copy: the caller's tree is not changed
    meshes: list[MeshFile] = []
    files: set[str] = set()
    for link in root.findall("link"):
        name = link.get("name")
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                for mesh in element.iterfind("geometry/mesh"):
                    filename = mesh.get("filename")
                    where = f"{roots.urdf}: link {name!r}: {kind} mesh {filename!r}"
                    if not filename:
                        raise MeshPathError(
                            f"{roots.urdf}: link {name!r}: {kind} mesh has no filename"
                        )
                    try:
                        path = resolve_mesh(filename, roots)
                        files.add(str(path))
                        files.update(str(p) for p in _pulled_in(path, roots))
                    except MeshPathError as exc:
                        raise MeshPathError(f"{where}: {exc.message}") from None
                    mesh.set("filename", str(path))
                    meshes.append(MeshFile(name, kind, filename, path))
    for texture in root.iter("texture"):  # Pinocchio keeps them as meshTexturePath
        filename = texture.get("filename")
        if filename:
            try:
                path = _locate(filename, roots)
                _check_texture(path)
            except MeshPathError as exc:
                link = next(texture.iterancestors("link"), None)
                at = "" if link is None else f"link {link.get('name')!r}: "
                raise MeshPathError(
                    f"{roots.urdf}: {at}material texture {filename!r}: {exc.message}"
                ) from None
            texture.set("filename", str(path))
            files.add(str(path))
    xml = etree.tostring(root, encoding="unicode")
    return MeshTable(roots.urdf, tuple(meshes), frozenset(files), xml)


def resolve_mesh(filename: str, roots: MeshRoots) -> Path:
    """The file a URDF mesh filename names, checked against the roots and its format.

    Args:
        filename: ``package://NAME/...``, ``file://...``, or a path (relative to the URDF's folder).
        roots: Where meshes are looked up and may lie.

    Returns:
        The file (absolute, symlinks resolved).

    Raises:
        MeshPathError: saying why the file may not be read (the message names no URDF or link).
    """
    path = _locate(filename, roots)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        formats = ", ".join(s[1:] for s in MESH_SUFFIXES)
        raise MeshPathError(f"{path}: {suffix or 'no suffix'!r} is not a mesh format ({formats})")
    _check_regular_file(path, "mesh")
    problem = _format_problem(path, suffix)
    if problem:
        raise MeshPathError(f"{path}: {problem}")
    return path


def _locate(filename: str, roots: MeshRoots) -> Path:
    """The path a URDF filename names, symlinks resolved, inside the roots (not opened)."""
    scheme = _SCHEME.match(filename)
    hint = ""
    if scheme and scheme.group(1) == "package":
        candidate = _find_in_packages(filename[len("package://") :], roots)
        parent = roots.urdf.parent.parent
        if filename[len("package://") :].lstrip("/").startswith(f"{parent.name}/"):
            hint = f" (or a package.xml in {parent} makes it the URDF's package)"
    elif scheme and scheme.group(1) == "file":
        candidate = roots.urdf.parent / filename[len("file://") :]
    elif scheme:
        raise MeshPathError(
            f"unsupported URI scheme '{scheme.group(1)}://' (use package://, file:// or a path)"
        )
    else:
        candidate = roots.urdf.parent / filename
    path = roots.realpath(candidate)
    _check_confined(path, roots, "", hint)
    return path


def _find_in_packages(rest: str, roots: MeshRoots) -> Path:
    """``DIR/NAME/rest`` in the first search folder where it exists (Pinocchio's lookup)."""
    rest = rest.lstrip("/")  # package:///example-robot-data/... (Talos' full model) is accepted
    package = rest.split("/", 1)[0]
    if not package:
        raise MeshPathError("package:// URI without a package name")
    for folder in roots.search_dirs:
        if (folder / rest).exists():
            return folder / rest
    found = [folder / package for folder in roots.search_dirs if (folder / package).is_dir()]
    if found:
        raise MeshPathError(f"not found: {found[0] / rest.split('/', 1)[-1]}")
    raise MeshPathError(
        f"package {package!r} not found (looked in robot.package_dirs, the URDF's folder and its "
        "parents, ROS_PACKAGE_PATH and example-robot-data)"
    )


def _check_confined(path: Path, roots: MeshRoots, what: str, hint: str = "") -> None:
    """Refuse a resolved path outside the roots (``hint`` ends the message)."""
    if roots.allows(path):
        return
    raise MeshPathError(
        f"{what}{path} is outside the URDF's package tree ({roots.urdf.parent}) and "
        f"robot.package_dirs; list its folder in robot.allow_mesh_paths to read it{hint}"
    )


def _check_regular_file(path: Path, what: str) -> os.stat_result:
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise MeshPathError(f"{what} not found: {path}") from None
    except OSError as exc:
        raise MeshPathError(f"cannot read {what} {path}: {exc.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise MeshPathError(f"{what} {path} is not a regular file")
    if info.st_size > MAX_MESH_BYTES:
        raise MeshPathError(
            f"{what} {path} has {_size(info.st_size)}, more than the "
            f"{_size(MAX_MESH_BYTES)} a mesh file may have"
        )
    if info.st_size == 0:
        raise MeshPathError(f"{what} {path} is empty")
    return info


def _size(n: int) -> str:
    return f"{n} bytes" if n < 2**20 else f"{n / 2**20:.1f} MiB"


# Facts about a file's content that do not depend on the roots, by (path, size, mtime).
_FACTS: dict[tuple[str, int, int], tuple[str | None, tuple[tuple[str, Path], ...]]] = {}


def _file_facts(path: Path, suffix: str) -> tuple[str | None, tuple[tuple[str, Path], ...]]:
    """(what is wrong with the format or None, the files the mesh pulls in), cached."""
    info = os.stat(path)
    key = (str(path), info.st_size, info.st_mtime_ns)
    if key not in _FACTS:
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise MeshPathError(f"cannot read {path}: {exc.strerror}") from None
        problem = _sniff(data, suffix)
        refs = () if problem else _references(path, data, suffix)
        _FACTS[key] = (problem, refs)
    return _FACTS[key]


def _format_problem(path: Path, suffix: str) -> str | None:
    return _file_facts(path, suffix)[0]


def _pulled_in(path: Path, roots: MeshRoots) -> list[Path]:
    """Check the files a mesh makes coal or the viewer read (materials, textures)."""
    out = []
    for kind, ref in _file_facts(path, path.suffix.lower())[1]:
        real = roots.realpath(ref)
        _check_confined(real, roots, f"its {kind} ")
        if kind == "texture":
            _check_texture(real, "its texture")
        out.append(real)
    return out


def _check_texture(path: Path, what: str = "texture") -> None:
    if path.suffix.lower() not in TEXTURE_SUFFIXES:
        raise MeshPathError(f"{what} {path} is not an image")
    _check_regular_file(path, what)


def _sniff(data: bytes, suffix: str) -> str | None:
    """What is wrong with a mesh file's content for its suffix, or None."""
    head = data[:_SNIFF_BYTES]
    if suffix == ".stl":
        if len(data) >= 84:
            triangles = int.from_bytes(data[80:84], "little")
            if triangles and len(data) >= 84 + 50 * triangles:
                return None
        if head.lstrip().startswith(b"solid"):
            return None
        return "not an STL file (neither 'solid' text nor a binary STL of its size)"
    if suffix == ".obj":
        return "not an OBJ file (binary content)" if b"\0" in head else None
    if suffix == ".dae":
        return None if b"<COLLADA" in head else "not a COLLADA file (no <COLLADA> element)"
    if suffix == ".ply":
        return None if head.startswith(b"ply") else "not a PLY file (no 'ply' header)"
    return None  # pragma: no cover - only MESH_SUFFIXES get here


def _references(path: Path, data: bytes, suffix: str) -> tuple[tuple[str, Path], ...]:
    """Files a mesh names: an OBJ's ``mtllib`` (assimp opens them), a COLLADA file's textures."""
    folder = path.parent
    if suffix == ".obj":
        refs = []
        for match in _MTLLIB.finditer(data):
            line = match.group(1).decode("utf-8", "replace")
            for name in dict.fromkeys([line, *line.split()]):
                refs.append(("material", folder / name))
        return tuple(refs)
    if suffix == ".dae" and b"library_images" in data:
        return tuple(("texture", p) for p in _collada_textures(path, data))
    return ()


def _collada_textures(path: Path, data: bytes) -> list[Path]:
    """The images meshcat's ``DaeMeshGeometry`` reads: ``init_from`` of ``library_images``."""
    from lxml import etree

    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=True
    )
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        raise MeshPathError(f"{path}: malformed COLLADA (XML): {exc.msg}") from None
    library = root.find(f"{COLLADA_NS}library_images")
    if library is None or len(library) == 0:
        return []
    out = []
    for element in library.iter():
        if isinstance(element.tag, str) and "init_from" in element.tag:
            text = element.text
            if not text:
                raise MeshPathError(f"{path}: an image of library_images has an empty init_from")
            image = Path(text)
            out.append(image if image.is_absolute() else path.parent / image)
    return out
