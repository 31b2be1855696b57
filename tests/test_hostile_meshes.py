"""A URDF may only read meshes inside its own package tree (issue 12, item 5).

Each hostile URDF is written into ``tmp_path`` next to a folder of someone's notes
(``secret/notes.obj``, an OBJ whose comment line holds :data:`SECRET`). Every mesh that points outside
the URDF's tree is refused by ``pmp-pin validate`` and ``pmp-pin run`` before anything is planned or
written (exit 2, one line naming the URDF, the link and the mesh filename), and the secret never
reaches a ``scene.html``; listing the folder in ``robot.allow_mesh_paths`` lets the same URDF load
and its mesh be embedded.
"""

import base64
import os
from pathlib import Path

import pytest
import yaml
from conftest import one_error_line as error_line
from test_viewer import page_commands

import pmp_pin as pp
from pmp_pin import mesh_paths
from pmp_pin.cli import main
from pmp_pin.errors import MeshPathError
from pmp_pin.viewer import SceneData, ViewerError, export

SECRET = "SECRET-NOTE-4f1c"
"""A string of someone's notes that must never reach a scene."""

OBJ = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n"
"""One triangle, a valid OBJ mesh."""

LINK = "base"
"""The link whose visual (or collision) geometry names the mesh."""

INERTIA = '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'


def urdf_text(filename: str, kind: str = "visual") -> str:
    """A two-joint arm whose base link's geometry is the mesh ``filename``."""
    inertial = f'<inertial><origin xyz="0 0 0.2"/><mass value="1"/>{INERTIA}</inertial>'
    return f"""<robot name="arm">
  <link name="{LINK}">{inertial}
    <{kind}><geometry><mesh filename="{filename}"/></geometry></{kind}>
  </link>
  <link name="upper">{inertial}</link>
  <link name="hand">{inertial}</link>
  <joint name="shoulder" type="revolute"><parent link="{LINK}"/><child link="upper"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="hand"/>
    <origin xyz="0 0 0.4" rpy="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
"""


@pytest.fixture
def tree(tmp_path):
    """``robot/urdf/`` (the URDF's folder, with an inside mesh and escaping symlinks: a file and
    a folder) and ``secret/notes.obj`` (someone's notes) side by side."""
    (tmp_path / "secret").mkdir()
    (tmp_path / "secret" / "notes.obj").write_text(f"# {SECRET}\n{OBJ}")
    folder = tmp_path / "robot" / "urdf"
    (folder / "meshes").mkdir(parents=True)
    (folder / "meshes" / "ok.obj").write_text(OBJ)
    (folder / "escape.obj").symlink_to(Path("..", "..", "secret", "notes.obj"))
    (tmp_path / "secret" / "sub").mkdir()
    (folder / "meshes" / "portal").symlink_to(tmp_path / "secret" / "sub")
    return tmp_path


def write_case(tree: Path, filename: str, kind: str = "visual", **robot) -> Path:
    """The URDF naming ``filename`` and a config using it; returns the config."""
    urdf = tree / "robot" / "urdf" / "robot.urdf"
    urdf.write_text(urdf_text(filename, kind))
    config = {
        "name": "hostile",
        "robot": {"urdf": "robot/urdf/robot.urdf", "end_effector": "hand", **robot},
        "task": {"offset": [0.0, 0.02, 0.0], "duration": 0.2},
    }
    path = tree / "hostile.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def files_holding(folder: Path, text: str) -> list[Path]:
    """Files under ``folder`` holding ``text``, plain or in a scene's (decoded) commands."""
    found = []
    for path in folder.rglob("*"):
        if not path.is_file() or path.is_symlink():
            continue
        data = path.read_bytes()
        commands = page_commands(data.decode())[1] if b'id="pmp-commands"' in data else []
        if text.encode() in data or any(text.encode() in c for c in commands):
            found.append(path)
    return found


# ---------------------------------------------------------------------- refused
HOSTILE = {
    "absolute": ("/etc/passwd", "/etc/passwd is outside the URDF's package tree"),
    "parent_escape": ("../../secret/notes.obj", "secret/notes.obj is outside"),
    "symlink_escape": ("escape.obj", "secret/notes.obj is outside"),
    # lexically meshes/notes.obj; the symlinked folder is resolved before '..'
    "symlink_then_dotdot": ("meshes/portal/../notes.obj", "secret/notes.obj is outside"),
    "file_uri": ("file://{tree}/secret/notes.obj", "secret/notes.obj is outside"),
    "sibling_package": ("package://secret/notes.obj", "secret/notes.obj is outside"),
    "package_escape": ("package://urdf/../../secret/notes.obj", "secret/notes.obj is outside"),
    "missing": ("meshes/missing.stl", "mesh not found: "),
    "unknown_package": ("package://unknownpkg/meshes/x.stl", "package 'unknownpkg' not found"),
    "url": ("https://example.com/x.stl", "unsupported URI scheme 'https://'"),
}


@pytest.mark.parametrize("name", HOSTILE)
def test_validate_refuses_the_mesh_naming_the_urdf_link_and_file(name, tree, capsys):
    filename, fragment = HOSTILE[name]
    filename = filename.format(tree=tree)
    config = write_case(tree, filename)
    assert main(["validate", str(config)]) == 2
    line = error_line(capsys)
    urdf = tree / "robot" / "urdf" / "robot.urdf"
    prefix = (
        f"pmp-pin: error: {config}: robot.urdf: {urdf}: link '{LINK}': visual mesh {filename!r}: "
    )
    assert line.startswith(prefix), line
    assert fragment in line
    assert SECRET not in line


@pytest.mark.parametrize("name", ["absolute", "parent_escape", "symlink_escape", "missing"])
def test_run_refuses_before_planning_and_writes_nothing(name, tree, capsys, monkeypatch):
    monkeypatch.chdir(tree)
    config = write_case(tree, HOSTILE[name][0])
    before = sorted(tree.rglob("*"))
    assert main(["run", str(config), "--out", str(tree / "out"), "--quiet"]) == 2
    assert "robot.urdf" in error_line(capsys)
    assert sorted(tree.rglob("*")) == before  # no run folder, no temporary folder
    assert files_holding(tree, SECRET) == [tree / "secret" / "notes.obj"]


def test_a_collision_mesh_is_refused_too(tree, capsys):
    """Pinocchio (coal's assimp) opens collision meshes as well: the sole outlines read them."""
    config = write_case(tree, "../../secret/notes.obj", kind="collision")
    assert main(["validate", str(config)]) == 2
    assert f"link '{LINK}': collision mesh '../../secret/notes.obj'" in error_line(capsys)


def test_the_python_api_refuses_before_pinocchio_builds_geometry(tree, monkeypatch):
    import pinocchio as pin

    write_case(tree, "/etc/passwd")

    def forbidden(*args, **kwargs):
        raise AssertionError("Pinocchio was asked to build geometry")

    monkeypatch.setattr(pin, "buildGeomFromUrdf", forbidden)
    monkeypatch.setattr(pin, "buildGeomFromUrdfString", forbidden)
    with pytest.raises(MeshPathError, match=r"link 'base': visual mesh '/etc/passwd'") as info:
        pp.Robot.from_urdf(tree / "robot" / "urdf" / "robot.urdf", "hand")
    assert isinstance(info.value, pp.ModelError)


def test_geometry_is_built_from_the_checked_copy_not_the_file_on_disk(tree):
    """A URDF edited after loading cannot hand Pinocchio an unchecked mesh."""
    write_case(tree, "meshes/ok.obj")
    robot = pp.Robot.from_urdf(tree / "robot" / "urdf" / "robot.urdf", "hand")
    write_case(tree, "../../secret/notes.obj")
    for kind in ("visual", "collision"):
        paths = {o.meshPath for o in robot.geometry(kind).geometryObjects}
        assert paths <= {str(tree / "robot" / "urdf" / "meshes" / "ok.obj")}, kind


# ---------------------------------------------------------------------- allowed, and embedded
ALLOWED = [
    "parent_escape",
    "symlink_escape",
    "symlink_then_dotdot",
    "file_uri",
    "sibling_package",
    "package_escape",
]


@pytest.mark.parametrize("name", ALLOWED)
def test_allow_mesh_paths_lets_the_folder_be_read(name, tree, capsys):
    config = write_case(tree, HOSTILE[name][0].format(tree=tree), allow_mesh_paths=["secret"])
    assert main(["validate", str(config)]) == 0, capsys.readouterr().err


def test_an_allowed_mesh_is_embedded_and_the_run_records_the_absolute_folder(tree, capsys):
    config = write_case(tree, "../../secret/notes.obj", allow_mesh_paths=["secret"])
    out = tree / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-plots"]) == 0
    assert files_holding(out, SECRET) == [out / "scene.html"]
    saved = yaml.safe_load((out / "config.yaml").read_text())
    assert saved["robot"]["allow_mesh_paths"] == [str(tree / "secret")]
    # the run folder loads from anywhere: `pmp-pin view` re-exports the same page
    (out / "scene.html").unlink()
    assert main(["view", str(out)]) == 0
    assert files_holding(out, SECRET) == [out / "scene.html"]


def test_view_refuses_a_run_whose_urdf_now_names_a_hostile_mesh(tree, capsys):
    config = write_case(tree, "meshes/ok.obj")
    out = tree / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-plots"]) == 0
    write_case(tree, "escape.obj")  # the URDF the run folder points at is replaced
    assert main(["view", str(out), "--out", str(tree / "again.html")]) == 2
    assert "visual mesh 'escape.obj'" in error_line(capsys)
    assert not (tree / "again.html").exists()
    assert files_holding(tree, SECRET) == [tree / "secret" / "notes.obj"]


def test_allow_mesh_paths_does_not_make_a_file_a_mesh(tree, capsys):
    config = write_case(tree, "/etc/passwd", allow_mesh_paths=["/etc"])
    assert main(["validate", str(config)]) == 2
    assert "'no suffix' is not a mesh format (stl, obj, dae, ply)" in error_line(capsys)


def test_a_missing_allowed_folder_names_its_key(tree, capsys):
    config = write_case(tree, "meshes/ok.obj", allow_mesh_paths=["secret", "no_such_folder"])
    assert main(["validate", str(config)]) == 2
    line = error_line(capsys)
    assert f"{config}: robot.allow_mesh_paths[1]: allowed mesh path not found: " in line


# ---------------------------------------------------------------------- the package tree
def test_a_ros_package_is_the_urdf_package_tree(tree, capsys):
    """``pkg/package.xml`` + ``pkg/urdf/robot.urdf``: meshes anywhere in ``pkg`` may be read."""
    package = tree / "robot"
    (package / "meshes").mkdir()
    (package / "meshes" / "link.obj").write_text(OBJ)
    for filename in ("package://robot/meshes/link.obj", "../meshes/link.obj"):
        config = write_case(tree, filename)
        assert main(["validate", str(config)]) == 2
        hint = f"(or a package.xml in {package} makes it the URDF's package)"
        assert (hint in error_line(capsys)) == filename.startswith("package://robot/")
        (package / "package.xml").write_text("<package><name>robot</name></package>")
        assert main(["validate", str(config)]) == 0, capsys.readouterr().err
        (package / "package.xml").unlink()
    # the package is the tree: a package:// escape out of it is still refused
    (package / "package.xml").write_text("<package><name>robot</name></package>")
    config = write_case(tree, "package://robot/../secret/notes.obj")
    assert main(["validate", str(config)]) == 2
    assert "secret/notes.obj is outside" in error_line(capsys)


def test_package_dirs_are_roots_and_ros_package_path_too(tree, capsys, monkeypatch):
    config = write_case(tree, "package://secret/notes.obj", package_dirs=["."])
    assert main(["validate", str(config)]) == 0, capsys.readouterr().err
    config = write_case(tree, "package://secret/notes.obj")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tree))
    assert main(["validate", str(config)]) == 0, capsys.readouterr().err


# ---------------------------------------------------------------------- what a mesh is
def test_a_mesh_must_be_a_regular_readable_file_in_its_format(tree, capsys, monkeypatch):
    meshes = tree / "robot" / "urdf" / "meshes"
    (meshes / "notes.stl").write_text(f"{SECRET}\n")
    (meshes / "folder.stl").mkdir()
    (meshes / "locked.obj").write_text(OBJ)
    (meshes / "locked.obj").chmod(0)
    (meshes / "binary.obj").write_bytes(b"\0\1\2" * 10)
    (meshes / "empty.ply").write_bytes(b"")
    cases = {
        "meshes/notes.stl": "not an STL file",
        "meshes/folder.stl": "is not a regular file",
        "meshes/binary.obj": "not an OBJ file (binary content)",
        "meshes/empty.ply": "is empty",
        "robot.urdf": "'.urdf' is not a mesh format",
    }
    if os.geteuid() != 0:  # root reads any file
        cases["meshes/locked.obj"] = "Permission denied"
    for filename, fragment in cases.items():
        config = write_case(tree, filename)
        assert main(["validate", str(config)]) == 2, filename
        line = error_line(capsys)
        assert f"visual mesh {filename!r}: " in line and fragment in line, line
        assert SECRET not in line
    monkeypatch.setattr(mesh_paths, "MAX_MESH_BYTES", 16)
    config = write_case(tree, "meshes/ok.obj")
    assert main(["validate", str(config)]) == 2
    line = error_line(capsys)
    assert f"has {len(OBJ)} bytes, more than the 16 bytes a mesh file may have" in line


def test_an_obj_material_library_outside_the_tree_is_refused(tree, capsys):
    """assimp opens an OBJ's ``mtllib`` when coal loads the mesh."""
    meshes = tree / "robot" / "urdf" / "meshes"
    (meshes / "with_mtl.obj").write_text(f"mtllib ../../../secret/notes.mtl\n{OBJ}")
    config = write_case(tree, "meshes/with_mtl.obj")
    assert main(["validate", str(config)]) == 2
    assert "its material " in error_line(capsys)
    (meshes / "inside.mtl").write_text("newmtl a\n")
    (meshes / "with_mtl.obj").write_text(f"mtllib inside.mtl\n{OBJ}")
    assert main(["validate", str(config)]) == 0, capsys.readouterr().err


COLLADA = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_images><image id="img"><init_from>{texture}</init_from></image></library_images>
  <library_geometries><geometry id="tri"><mesh>
    <source id="pos"><float_array id="pos-a" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
      <technique_common><accessor source="#pos-a" count="3" stride="3"><param name="X" type="float"/>
        <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common>
    </source>
    <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#tri"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def test_a_collada_texture_is_confined_like_its_mesh(tree, capsys):
    """meshcat embeds a COLLADA file's ``library_images`` in the page as data URLs."""
    secret_png = tree / "secret" / "photo.png"
    secret_png.write_bytes(SECRET.encode())
    dae = tree / "robot" / "urdf" / "meshes" / "textured.dae"
    dae.write_text(COLLADA.format(texture="../../../secret/photo.png"))
    config = write_case(tree, "meshes/textured.dae")
    assert main(["validate", str(config)]) == 2
    assert f"its texture {secret_png} is outside" in error_line(capsys)
    dae.write_text(COLLADA.format(texture="missing.png"))
    assert main(["validate", str(config)]) == 2
    assert "its texture not found: " in error_line(capsys)
    # allowed: the texture is in the page, as meshcat's data URL
    dae.write_text(COLLADA.format(texture="../../../secret/photo.png"))
    config = write_case(tree, "meshes/textured.dae", allow_mesh_paths=["secret"])
    out = tree / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-plots"]) == 0
    commands = page_commands((out / "scene.html").read_text())[1]
    assert any(base64.b64encode(SECRET.encode()) in c for c in commands)


def test_a_urdf_material_texture_is_confined_too(tree, capsys):
    """Pinocchio keeps a material's texture filename (``meshTexturePath``): it gets checked paths."""
    urdf = tree / "robot" / "urdf" / "robot.urdf"
    config = write_case(tree, "meshes/ok.obj")
    material = '<material name="skin"><texture filename="{}"/></material>'
    text = urdf.read_text()
    for filename in ("../../secret/photo.png", "/etc/passwd"):
        urdf.write_text(text.replace("</geometry>", "</geometry>" + material.format(filename)))
        assert main(["validate", str(config)]) == 2
        line = error_line(capsys)
        assert f"link '{LINK}': material texture {filename!r}: " in line and "is outside" in line
    (tree / "robot" / "urdf" / "meshes" / "skin.png").write_bytes(b"png")
    urdf.write_text(text.replace("</geometry>", "</geometry>" + material.format("meshes/skin.png")))
    robot = pp.Robot.from_urdf(urdf, "hand")
    assert robot.geometry("visual").geometryObjects[0].meshTexturePath == str(
        tree / "robot" / "urdf" / "meshes" / "skin.png"
    )


def test_a_mesh_coal_cannot_parse_names_link_mesh_and_key(tree, capsys):
    """Content checks are cheap sniffs: assimp's own failure (when geometry is built) is just as
    clear, with the reason in full rather than coal's first line (its source file)."""
    (tree / "robot" / "urdf" / "meshes" / "words.obj").write_text("hello\nnot a mesh\n")
    config = write_case(tree, "meshes/words.obj")
    out = tree / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-plots"]) == 2
    line = error_line(capsys)
    assert line.startswith(f"pmp-pin: error: {config}: robot.urdf: "), line
    assert "link 'base': visual mesh 'meshes/words.obj': coal (assimp) cannot load " in line
    assert line.endswith("No meshes found in file " + str(tree / "robot/urdf/meshes/words.obj"))
    assert not out.exists()


# ---------------------------------------------------------------------- the exporter
def test_the_exporter_embeds_only_files_the_resolver_checked(tree, tmp_path):
    write_case(tree, "meshes/ok.obj")
    robot = pp.Robot.from_urdf(tree / "robot" / "urdf" / "robot.urdf", "hand")
    geometry = robot.geometry("visual")
    assert robot.mesh_table().approves(geometry.geometryObjects[0].meshPath)
    geometry.geometryObjects[0].meshPath = str(tree / "secret" / "notes.obj")
    q = [robot.q0, robot.q0]
    zeros = [[0.0, 0.0, 0.0]] * 2
    data = SceneData(
        t=[0.0, 0.02],
        q=q,
        p_ee=zeros,
        p_target=zeros,
        com=zeros,
        goal=[0, 0, 0],
        start=[0, 0, 0],
        task_axes=(0, 1, 2),
    )
    page = tmp_path / "page.html"
    with pytest.raises(ViewerError, match=r"geometry 'base_0' .* did not check: not embedding it"):
        export(robot, data, page)
    assert not page.exists()


def test_a_geometry_meshcat_cannot_convert_is_a_note_in_notes_txt(tree, capsys, monkeypatch):
    """The one fallback: a checked mesh meshcat fails on is left out of the page, said in the
    page and in NOTES.txt (the robot's other geometries are drawn)."""
    from pmp_pin.viewer.recorder import import_meshcat

    def fails(cls, path):
        raise ValueError(f"simulated failure on {Path(path).name}")

    monkeypatch.setattr(import_meshcat().geometry.ObjMeshGeometry, "from_file", classmethod(fails))
    config = write_case(tree, "meshes/ok.obj")
    urdf = tree / "robot" / "urdf" / "robot.urdf"
    box = '<visual><geometry><box size="0.05 0.05 0.4"/></geometry></visual></link>'
    urdf.write_text(urdf_text("meshes/ok.obj").replace("</link>", box, 2))
    out = tree / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--no-plots"]) == 0
    notes = (out / "NOTES.txt").read_text()
    assert "scene.html: Error while loading geometry object: base_0 " in notes
    assert "simulated failure on ok.obj" in notes
    info = page_commands((out / "scene.html").read_text())[0]
    assert any("simulated failure on ok.obj" in n for n in info["notes"])


def test_example_robot_data_meshes_are_all_resolved_in_the_installed_tree(talos):
    table = talos.mesh_table()
    share = mesh_paths.example_robot_data_share() / "example-robot-data"
    assert len(table.meshes) == table.urdf.read_text().count("<mesh ") > 40
    assert all(m.path.is_relative_to(share) for m in table.meshes)
    assert all(m.filename.startswith("package://example-robot-data/") for m in table.meshes)
    for kind in ("visual", "collision"):
        files = [o.meshPath for o in talos.geometry(kind).geometryObjects if "." in o.meshPath]
        assert len(files) > 40  # the others are primitives (meshPath 'CYLINDER')
        assert all(table.approves(f) for f in files)


def test_docs_state_the_limits_the_code_applies():
    docs = " ".join(
        (Path(__file__).resolve().parents[1] / "docs" / "config.md").read_text().split()
    )
    assert f"at most {mesh_paths.MAX_MESH_BYTES // 2**20} MiB" in docs
    suffixes = ", ".join(f"`{s}`" for s in mesh_paths.MESH_SUFFIXES[:-1])
    assert f"{suffixes} or `{mesh_paths.MESH_SUFFIXES[-1]}`" in docs
    assert "| `allow_mesh_paths` |" in docs
