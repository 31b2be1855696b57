"""The offline scene export, without a browser: recorded commands, frames, poses, page, run folders.

The browser side (the page replayed in Chromium) is in ``test_viewer_browser.py``, which also uses
the short reaches built here.
"""

import base64
import gzip
import json
import re
import struct
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack
from conftest import PLANAR_URDF, SUPPORT

import pmp_pin as pp
from pmp_pin.soles import sole_outline, support_polygon
from pmp_pin.viewer import (
    MAX_FPS,
    RunDirError,
    SceneData,
    ViewerError,
    build_scene,
    export,
    export_run_dir,
    export_scene,
)
from pmp_pin.viewer.frames import animation_frames
from pmp_pin.viewer.page import render_page
from pmp_pin.viewer.recorder import RecordingWindow, import_meshcat

FEET = ["left_sole_link", "right_sole_link"]
REACH_S = 0.3  # [s] short reaches keep the tests (and the browser tests) fast
RECORD_DT = 0.01  # [s] a sample every 10 ms: every other sample is a 50 fps frame
URL = re.compile(r"[a-zA-Z][a-zA-Z0-9+.-]*://[^\s\"'`)<>]*")
# The only URL-like strings of meshcat's bundled viewer: the XHTML namespace of
# document.createElementNS (an identifier, never fetched) and the template of Viewer.connect(),
# which the page never calls.
ALLOWED_URLS = {"http://www.w3.org/1999/xhtml", "ws://${location.host}"}


# ---------------------------------------------------------------------- motions (shared with the
# browser tests)
def planar_reach(robot):
    """A 0.3 s forward-down reach of the planar body, with its support segment."""
    support = pp.Support.interval(1, *SUPPORT)
    fields = [
        pp.FocalField(robot, REACH_S, offset=[0.25, -0.2]),
        pp.RomField(robot),
        pp.ComField(robot, support, frame="pelvis_center"),
    ]
    composer = pp.Composer(robot, fields, pp.compliance_vector(robot))
    traj = pp.simulate(composer, REACH_S, pp.Integrator("implicit", 0.01), record_dt=RECORD_DT)
    return SceneData.from_trajectory(traj, robot.task_axes, support, name="planar reach")


def talos_reach(robot):
    """A 0.3 s reach of Talos' right gripper, feet held, CoM in the support polygon."""
    state = pp.RobotState(robot)
    support = support_polygon(state, FEET, {f: sole_outline(robot, f, state) for f in FEET})
    fields = [
        pp.FocalField(robot, REACH_S, offset=[0.15, -0.1, -0.1]),
        pp.RomField(robot),
        pp.ComField(robot, support),
        pp.FootAnchorField(robot, FEET),
    ]
    composer = pp.Composer(robot, fields, pp.compliance_vector(robot))
    traj = pp.simulate(composer, REACH_S, pp.Integrator("implicit", 0.01), record_dt=RECORD_DT)
    return SceneData.from_trajectory(traj, robot.task_axes, support, name="talos reach")


def expected_world_poses(robot, q):
    """Pinocchio's node matrices at ``q``: ``oMg * diag(meshScale)``, by geometry name."""
    geom = robot.geometry("visual")
    data, geom_data = robot.model.createData(), geom.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, geom, geom_data)
    return {
        obj.name: geom_data.oMg[i].homogeneous @ np.diag([*obj.meshScale, 1.0])
        for i, obj in enumerate(geom.geometryObjects)
    }


def decode(scene):
    return [umsgpack.unpackb(c) for c in scene.commands]


# ---------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def planar_data(planar):
    return planar_reach(planar)


@pytest.fixture(scope="module")
def talos_data(talos):
    return talos_reach(talos)


@pytest.fixture(scope="module")
def planar_scene(planar, planar_data):
    return build_scene(planar, planar_data)


@pytest.fixture(scope="module")
def talos_scene(talos, talos_data):
    return build_scene(talos, talos_data)


# ---------------------------------------------------------------------- recording
def test_recording_window_starts_no_server(monkeypatch):
    import meshcat.servers.zmqserver as zmqserver
    import meshcat.visualizer

    def forbidden(*args, **kwargs):
        raise AssertionError("a meshcat server was started")

    monkeypatch.setattr(zmqserver, "start_zmq_server_as_subprocess", forbidden)
    monkeypatch.setattr(meshcat.visualizer, "start_zmq_server_as_subprocess", forbidden)
    window = RecordingWindow()
    vis = window.visualizer()
    g = import_meshcat().geometry
    vis["a/b"].set_object(g.Box([0.1, 0.2, 0.3]))
    vis["a/b"].set_transform(np.eye(4))
    assert [kind for kind, _ in window.entries] == ["set_object", "set_transform"]
    assert window.entries[0][1] == "/meshcat/a/b"
    cmd = umsgpack.unpackb(window.commands[1])
    assert cmd["type"] == "set_transform" and cmd["matrix"] == list(np.eye(4).ravel())


def test_recorded_scene_is_deterministic(planar, planar_data, planar_scene):
    again = build_scene(planar, planar_data)
    assert again.commands == planar_scene.commands


# ---------------------------------------------------------------------- frames
def test_frames_are_at_most_max_fps_and_cover_the_motion():
    t = np.linspace(0.5, 1.5, 1001)  # 1 s recorded every ms
    frames = animation_frames(t, 50.0)
    assert len(frames) == 51 and frames.duration == pytest.approx(1.0)
    np.testing.assert_allclose(np.diff(frames.times), 0.02)
    odd = animation_frames(np.linspace(0.0, 0.99, 100), 50.0)
    assert odd.times[-1] == pytest.approx(0.99) and len(odd) == 51
    for fps in (0.0, -1.0, MAX_FPS + 1, float("nan")):
        with pytest.raises(ViewerError, match="fps must be in"):
            animation_frames(t, fps)


def test_frames_interpolate_on_the_manifold(talos):
    model = talos.model
    q0 = talos.q0
    dq = np.zeros(model.nv)
    dq[3:6] = [0.3, -0.2, 0.5]  # the base turns: its quaternion must stay unit
    q1 = pin.integrate(model, q0, dq)
    frames = animation_frames(np.array([0.0, 0.1]), 25.0)
    q = frames.configurations(model, np.array([q0, q1]))
    assert len(q) == 4  # 0, 0.04, 0.08 and the last sample, 0.1 s
    np.testing.assert_allclose(np.linalg.norm(q[:, 3:7], axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(q[1], pin.interpolate(model, q0, q1, 0.4), atol=1e-12)
    np.testing.assert_allclose(q[-1], q1, atol=1e-12)


def test_frames_on_samples_take_the_samples(planar_data):
    frames = animation_frames(planar_data.t, 50.0)
    assert np.all(frames.alpha == 0.0)
    np.testing.assert_array_equal(frames.index, np.arange(0, len(planar_data.t), 2))


# ---------------------------------------------------------------------- scene commands
@pytest.mark.parametrize("which", ["planar", "talos"])
def test_robot_nodes_get_unscaled_poses_and_a_separate_scale(which, request):
    robot = request.getfixturevalue(which)
    scene = request.getfixturevalue(f"{which}_scene")
    data = request.getfixturevalue(f"{which}_data")
    expected = expected_world_poses(robot, data.q[0])
    transforms, scales = {}, {}
    for cmd in decode(scene):
        if cmd["type"] == "set_transform":
            transforms[cmd["path"]] = np.array(cmd["matrix"]).reshape(4, 4).T
        if cmd["type"] == "set_property" and cmd["property"] == "scale":
            scales[cmd["path"]] = np.array(cmd["value"])
    nodes = scene.info["robot_nodes"]
    assert len(nodes) == robot.geometry("visual").ngeoms
    mirrored = 0
    for path, name in nodes.items():
        m, s = transforms[path], scales[path]
        rot = m[:3, :3]
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) > 0  # a rotation, whatever the mesh's scale
        world = m @ np.diag([*s, 1.0])
        np.testing.assert_allclose(world, expected[name], atol=1e-12)
        mirrored += np.prod(s) < 0
    if which == "talos":
        assert mirrored >= 12  # right arm and right leg


def test_animation_loops_forever_with_one_key_per_frame(talos, talos_data, talos_scene):
    (anim,) = [c for c in decode(talos_scene) if c["type"] == "set_animation"]
    assert anim["options"]["play"] is True
    assert anim["options"]["repetitions"] == float("inf")
    frames = animation_frames(talos_data.t, talos_scene.info["fps"])
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert set(talos_scene.info["robot_nodes"]) <= set(clips)
    assert {talos_scene.info["overlays"][k] for k in ("target", "com")} <= set(clips)
    name_to_index = {o.name: i for i, o in enumerate(talos.geometry("visual").geometryObjects)}
    q_last = talos_data.q[-1]
    data, geom = talos.model.createData(), talos.geometry("visual")
    geom_data = geom.createData()
    pin.forwardKinematics(talos.model, data, q_last)
    pin.updateGeometryPlacements(talos.model, data, geom, geom_data)
    for path, name in talos_scene.info["robot_nodes"].items():
        clip = clips[path]
        assert clip["fps"] == frames.fps
        tracks = {t["name"]: t for t in clip["tracks"]}
        assert set(tracks) == {".position", ".quaternion"}
        times = track_array(tracks[".quaternion"]["times"])
        np.testing.assert_allclose(times, frames.keys, rtol=1e-6)  # [frames]
        assert times[-1] == pytest.approx(frames.duration * frames.fps)
        quats = track_array(tracks[".quaternion"]["values"]).reshape(-1, 4)
        positions = track_array(tracks[".position"]["values"]).reshape(-1, 3)
        assert len(quats) == len(positions) == len(frames)
        oMg = geom_data.oMg[name_to_index[name]]
        x, y, z, w = quats[-1]
        quat = pin.Quaternion(float(w), float(x), float(y), float(z)).normalized()
        np.testing.assert_allclose(quat.matrix(), oMg.rotation, atol=1e-6)  # float32 keys
        np.testing.assert_allclose(positions[-1], oMg.translation, atol=1e-6)


def track_array(ext):
    assert ext.type == 0x17  # msgpack-lite's Float32Array
    return np.frombuffer(ext.data, dtype="<f4")


def test_overlays_are_drawn(planar_scene, talos_scene):
    for scene, support in ((planar_scene, "support segment"), (talos_scene, "support polygon")):
        overlays = scene.info["overlays"]
        for key in ("goal", "target", "target_path", "ee_path", "com", "com_path", "support"):
            assert overlays[key].startswith("/meshcat/pmp/"), key
        objects = {path for kind, path in scene.entries if kind == "set_object"}
        assert set(overlays.values()) <= objects
        assert support in [e["label"] for e in scene.info["legend"]]


def test_goal_and_ground_overlays_sit_where_they_should(planar, planar_data, planar_scene):
    cmds = decode(planar_scene)
    transforms = {c["path"]: c["matrix"] for c in cmds if c["type"] == "set_transform"}
    p_world_goal = np.array(transforms[planar_scene.info["overlays"]["goal"]]).reshape(4, 4).T
    np.testing.assert_allclose(p_world_goal[[1, 2], 3], planar_data.goal)
    assert p_world_goal[0, 3] == pytest.approx(0.0, abs=1e-9)  # the body's plane
    # the ground is the lowest point of the body: the foot box's sole
    assert planar_scene.info["ground_height_m"] == pytest.approx(-0.03, abs=1e-6)


# ---------------------------------------------------------------------- the page
def page_commands(text):
    info = json.loads(re.search(r'id="pmp-info">(.*?)</script>', text, re.S).group(1))
    blob = re.search(r'id="pmp-commands">\s*(.*?)\s*</script>', text, re.S).group(1)
    if info["encoding"] == "base64":
        return info, [base64.b64decode(line) for line in blob.split()]
    raw, out, at = gzip.decompress(base64.b64decode(blob)), [], 0
    while at < len(raw):
        (n,) = struct.unpack_from("<I", raw, at)
        out.append(raw[at + 4 : at + 4 + n])
        at += 4 + n
    return info, out


@pytest.mark.parametrize("compress", [True, False])
def test_page_holds_the_viewer_and_every_command_offline(planar_scene, compress):
    text = render_page(planar_scene, compress=compress)
    viewer_js = Path(import_meshcat().__file__).parent / "viewer" / "dist" / "main.min.js"
    assert viewer_js.read_text(encoding="utf-8") in text
    info, commands = page_commands(text)
    assert commands == planar_scene.commands
    assert len(info["commands"]) == len(commands)
    assert "handle_command_bytearray" in text and "__pmp_loaded = true" in text
    assert "__pmp_errors" in text and "catch (e)" in text
    found = set(URL.findall(text))
    assert found <= ALLOWED_URLS, found - ALLOWED_URLS
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", text)


def test_export_reports_size_and_time(tmp_path, planar, planar_data):
    report = export(planar, planar_data, tmp_path / "deep" / "scene.html")
    assert report.path.is_file() and report.size_bytes == report.path.stat().st_size
    assert 0.5e6 < report.size_bytes < 2e6  # the viewer (0.85 MB) and a few boxes
    assert report.frames == 16 and report.seconds > 0
    assert not list((tmp_path / "deep").glob(".*.tmp"))  # written atomically


# ---------------------------------------------------------------------- input errors
def test_scene_data_rejects_inconsistent_arrays(planar_data):
    base = {
        k: getattr(planar_data, k)
        for k in ("t", "q", "p_ee", "p_target", "com", "goal", "start", "task_axes")
    }
    cases = [
        ({"p_ee": planar_data.p_ee[:, :1]}, r"p_ee has shape \(31, 1\), expected \(31, 2\)"),
        ({"t": planar_data.t[::-1]}, "t must be strictly increasing"),
        ({"com": planar_data.com * np.nan}, "com has non-finite values"),
        ({"task_axes": (1, 1)}, "task_axes must be distinct"),
        ({"goal": np.zeros(3)}, r"goal has shape \(3,\), expected \(2,\)"),
    ]
    for change, message in cases:
        with pytest.raises(ViewerError, match=message):
            SceneData(**{**base, **change}, source="run/trajectory.npz")
    with pytest.raises(ViewerError, match="support_vertices and support_axes come together"):
        SceneData(**base, support_vertices=np.zeros((2, 1)))
    with pytest.raises(ViewerError, match="missing arrays com, goal") as err:
        SceneData.from_arrays(
            {k: v for k, v in base.items() if k not in ("com", "goal")}, source="x.npz"
        )
    assert str(err.value).startswith("x.npz: ")


def test_trajectory_of_another_robot_is_refused(talos, planar_data):
    with pytest.raises(ViewerError, match=rf"q has 7 columns but the robot has nq = {talos.nq}"):
        build_scene(talos, planar_data)


def test_robot_without_visuals_is_a_stick_figure(humanoid):
    q = np.array([humanoid.q0, humanoid.q0])
    state = pp.RobotState(humanoid)
    p = state.frame_position(humanoid.ee_frame_id)
    data = SceneData(
        t=np.array([0.0, 0.1]),
        q=q,
        p_ee=np.array([p, p]),
        p_target=np.array([p, p]),
        com=np.zeros((2, 3)),
        goal=p,
        start=p,
        task_axes=(0, 1, 2),
    )
    scene = build_scene(humanoid, data)
    assert len(scene.info["robot_nodes"]) > humanoid.model.njoints
    assert "stick figure" in scene.info["notes"][0]


# ---------------------------------------------------------------------- run folders
def write_run_folder(folder, result):
    from pmp_pin.output import write_run

    return write_run(result, folder, plots=False)


@pytest.fixture(scope="module")
def planar_run(tmp_path_factory):
    from pmp_pin.config import load_config
    from pmp_pin.runner import run

    root = tmp_path_factory.mktemp("runs")
    config = load_config(
        PLANAR_URDF.parents[1] / "configs" / "paper" / "fig3.yaml",
        [f"task.duration={REACH_S}", "adaptation=null"],
    )
    result = run(config, progress=False)
    return result, write_run_folder(root / "fig3", result)


def test_run_writes_the_scene_and_view_rebuilds_the_same_page(planar_run, tmp_path):
    result, folder = planar_run
    page = folder / "scene.html"
    assert page.is_file()
    out = export_run_dir(folder, tmp_path / "again.html")
    assert out == tmp_path / "again.html"
    assert out.read_bytes() == page.read_bytes()  # one code path, deterministic
    assert export_scene(result, tmp_path / "direct.html").read_bytes() == page.read_bytes()


def test_view_cli_writes_the_page_and_reports_bad_folders(planar_run, tmp_path, capsys):
    from pmp_pin.cli import main

    _, folder = planar_run
    assert main(["view", str(folder), "--out", str(tmp_path / "v.html")]) == 0
    assert (tmp_path / "v.html").is_file()
    capsys.readouterr()
    assert main(["view", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"pmp-pin: error: {tmp_path / 'missing'}: run folder not found"
    assert err.count("\n") == 1


def test_bad_run_folders_raise_run_dir_errors(planar_run, tmp_path):
    _, folder = planar_run
    with pytest.raises(RunDirError, match="run folder not found"):
        export_run_dir(tmp_path / "missing")
    (tmp_path / "file").write_text("x")
    with pytest.raises(RunDirError, match="not a folder"):
        export_run_dir(tmp_path / "file")
    with pytest.raises(RunDirError, match=r"no trajectory\.npz"):
        export_run_dir(tmp_path)
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "config.yaml").write_bytes((folder / "config.yaml").read_bytes())
    (broken / "trajectory.npz").write_bytes(b"not a zip")
    with pytest.raises(RunDirError, match=r"broken/trajectory.npz: cannot read"):
        export_run_dir(broken)
    arrays = dict(np.load(folder / "trajectory.npz"))
    del arrays["com"]
    np.savez(broken / "trajectory.npz", **arrays)
    with pytest.raises(RunDirError, match=r"trajectory.npz: missing arrays com"):
        export_run_dir(broken)
    (broken / "config.yaml").unlink()
    with pytest.raises(RunDirError, match=r"no config\.yaml"):
        export_run_dir(broken)
    assert issubclass(RunDirError, pp.PmpError)


@pytest.fixture(scope="module")
def adapted_run(tmp_path_factory):
    from pmp_pin.config import load_config
    from pmp_pin.runner import run

    config = load_config(
        PLANAR_URDF.parents[1] / "configs" / "paper" / "fig3.yaml",
        [f"task.duration={REACH_S}", "adaptation.steps=1"],
    )
    result = run(config, progress=False)
    return result, write_run_folder(tmp_path_factory.mktemp("runs") / "adapted", result)


def _page_info(path: Path) -> dict:
    text = path.read_text()
    return json.loads(re.search(r'id="pmp-info">(.*?)</script>', text, re.S).group(1))


def test_an_adapted_run_shows_both_plans_and_says_which_is_which(adapted_run, planar_run, tmp_path):
    result, folder = adapted_run
    page = folder / "scene.html"
    info = _page_info(page)
    assert info["title"] == f"{result.name}: adapted Cvec plan"
    assert f"<title>{result.name}: adapted Cvec plan — pmp_pin</title>" in page.read_text()
    labels = [e["label"] for e in info["legend"]]
    assert labels[0] == "robot: adapted Cvec plan" and "uniform Cvec plan (ghost)" in labels
    (ghost,) = info["ghosts"]
    assert ghost["root"] == "/meshcat/uniform_plan" and ghost["nodes"]
    assert "Scene &rsaquo; uniform_plan" in page.read_text()  # the switch is named
    # the ghost holds the uniform plan: its first keys are the uniform plan's poses
    from pmp_pin.viewer.ghost import plan_ghost
    from pmp_pin.viewer.skeleton import skeleton_geometry

    robot, first = result.scenario.robot, result.initial.trajectory
    geometry = skeleton_geometry(robot.model, robot.ee_frame_id)
    assert not np.allclose(first.q[-1], result.trajectory.q[-1])  # two different plans
    shown = plan_ghost(robot, first.t, first.q, result.initial.compliance)
    assert np.array_equal(shown.q, first.q) and shown.label == "uniform Cvec plan (ghost)"
    assert len(ghost["nodes"]) == geometry.ngeoms
    # pmp-pin view rebuilds the same page from the folder (trajectory.npz keeps initial_*)
    again = export_run_dir(folder, tmp_path / "again.html")
    assert again.read_bytes() == page.read_bytes()
    # a run without adaptation: one plan, no ghost, the run's name as the title
    plain = _page_info(planar_run[1] / "scene.html")
    assert plain["ghosts"] == [] and plain["title"] == "fig3" and plain["plan"] is None


def test_suite_gets_a_page_per_variant_and_an_index(planar_run, tmp_path):
    from pmp_pin.runner import RunResult

    result, _ = planar_run
    suite = RunResult("suite", result.config, {}, variants={"a": result, "b": result})
    index = export_scene(suite, tmp_path / "scene.html")
    assert (tmp_path / "a" / "scene.html").is_file() and (tmp_path / "b" / "scene.html").is_file()
    text = index.read_text()
    assert 'href="a/scene.html"' in text and 'href="b/scene.html"' in text


def test_export_without_meshcat_names_the_extra(monkeypatch, planar, planar_data, tmp_path):
    import builtins

    real_import = builtins.__import__

    def no_meshcat(name, *args, **kwargs):
        if name == "meshcat" or name.startswith("meshcat."):
            raise ImportError("No module named 'meshcat'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_meshcat)
    with pytest.raises(ViewerError, match=r"pip install pmp-pin\[viz\]"):
        export(planar, planar_data, tmp_path / "x.html")
