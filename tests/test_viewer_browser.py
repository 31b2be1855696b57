"""The offline scene in a real browser: Debian's Chromium driven by Playwright (no browser download).

Each page is loaded once per module from ``file://`` with every non-file request aborted, then
checked: it loads with no error, the robot's nodes are in meshcat's scene tree, after seeking the
animation the nodes' world matrices equal Pinocchio's ``oMg * diag(meshScale)`` (a mirrored Talos
limb included), and the robot is really drawn (a screenshot changes when it is hidden).

These tests skip only when Chromium is absent and ``PMP_PIN_REQUIRE_BROWSER`` is unset; CI sets it
(``.ci/run``, which installs ``chromium``), and then a missing browser fails.
"""

import io
import os
import time
from pathlib import Path

import numpy as np
import pytest
from test_viewer import expected_world_poses, planar_reach, talos_reach

from pmp_pin.viewer import export
from pmp_pin.viewer.frames import animation_frames

CHROMIUM = Path("/usr/lib/chromium/chromium")
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
POSE_TOLERANCE = 1e-6  # [m] and [1]: meshcat keeps animation keys in float32
LOAD_TIMEOUT_MS = 60_000


def _unavailable(reason: str):
    if os.environ.get("PMP_PIN_REQUIRE_BROWSER"):
        pytest.fail(f"PMP_PIN_REQUIRE_BROWSER is set but {reason}", pytrace=False)
    pytest.skip(f"{reason} (set PMP_PIN_REQUIRE_BROWSER=1 to make this a failure)")


@pytest.fixture(scope="session")
def browser():
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        _unavailable(f"Chromium is not installed at {CHROMIUM} (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("the playwright package is not installed (pip install -e .[test])")
    with sync_playwright() as p:  # launch() gives the browser a fresh temporary profile
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield browser
        browser.close()


class LoadedPage:
    """A scene page open in Chromium, with what happened while loading it."""

    def __init__(self, browser, path: Path):
        self.page = browser.new_page(viewport={"width": 960, "height": 720})
        self.page_errors: list[str] = []
        self.requests: list[str] = []
        self.console: list[tuple[str, str]] = []
        self.page.on("pageerror", lambda e: self.page_errors.append(str(e)))
        self.page.on("console", lambda m: self.console.append((m.type, m.text)))
        self.page.route("**/*", self._route)
        start = time.perf_counter()
        self.page.goto(path.as_uri())
        self.page.wait_for_function(
            "window.__pmp_loaded === true", timeout=LOAD_TIMEOUT_MS, polling=50
        )
        self.load_seconds = time.perf_counter() - start
        self.info = self.page.evaluate("window.__pmp_info")
        self.autoplay = self.page.evaluate("viewer.animator.playing")
        # a paused scene renders only when it changes: the checks below stay fast
        self.page.evaluate("() => viewer.animator.pause()")

    def _route(self, route):
        url = route.request.url
        self.requests.append(url)
        if url.startswith(("file:", "data:", "blob:")):
            route.continue_()
        else:
            route.abort()

    def seek(self, t: float, *, render: bool = False) -> None:
        """Pause the animation at time ``t`` [s] (and wait until the viewer has drawn it)."""
        self.page.evaluate(
            """([t, render]) => {
                viewer.animator.pause();
                viewer.animator.seek(t);
                // poses are read from the matrices: skip a software render (~1 s for Talos)
                if (!render) viewer.needs_render = false;
            }""",
            [t, render],
        )
        if render:
            self.next_frames()

    def next_frames(self) -> None:
        self.page.evaluate(
            "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"
        )

    def world_matrices(self, paths: list[str]) -> dict[str, np.ndarray]:
        """World matrices of nodes in meshcat's Z-up world frame (the ``/meshcat`` node's)."""
        js = """paths => {
            viewer.scene.updateMatrixWorld(true);
            const node = path => path.split("/").filter(s => s.length)
                .reduce((n, name) => n && n.children[name], viewer.scene_tree);
            const inv = node("/meshcat").object.matrixWorld.clone().invert();
            return paths.map(p => {
                const n = node(p);
                return n ? inv.clone().multiply(n.object.matrixWorld).elements : null;
            });
        }"""
        values = self.page.evaluate(js, paths)
        return {
            p: None if v is None else np.array(v).reshape(4, 4).T
            for p, v in zip(paths, values, strict=True)
        }

    def screenshot(self):
        from PIL import Image

        return np.asarray(Image.open(io.BytesIO(self.page.screenshot())).convert("RGB"))


def _open(browser, robot, data, path) -> tuple[LoadedPage, object]:
    report = export(robot, data, path)
    page = LoadedPage(browser, report.path)
    print(
        f"\n{robot.name}: page {report.size_bytes / 1e6:.2f} MB, export {report.seconds:.2f} s, "
        f"load in Chromium {page.load_seconds:.2f} s"
    )
    return page, report


@pytest.fixture(scope="module")
def planar_page(browser, planar, tmp_path_factory):
    data = planar_reach(planar)
    page, report = _open(browser, planar, data, tmp_path_factory.mktemp("planar") / "scene.html")
    yield page, planar, data, report
    page.page.close()


@pytest.fixture(scope="module")
def talos_page(browser, talos, tmp_path_factory):
    data = talos_reach(talos)
    page, report = _open(browser, talos, data, tmp_path_factory.mktemp("talos") / "scene.html")
    yield page, talos, data, report
    page.page.close()


@pytest.fixture(params=["planar", "talos"])
def loaded(request):
    return request.getfixturevalue(f"{request.param}_page")


# ---------------------------------------------------------------------- tests
def test_page_loads_offline_without_errors(loaded):
    page, _, _, report = loaded
    assert page.page_errors == []
    assert page.page.evaluate("window.__pmp_errors") == []
    assert page.page.locator("#pmp-errors").is_hidden()
    assert all(u.startswith("file:") for u in page.requests), page.requests
    assert len(page.requests) == 1  # the page itself: nothing else is fetched
    assert page.info["commands"] and len(page.info["commands"]) == report.commands
    # meshcat's viewer warns once per mesh recorded under its deprecated type (47 for Talos)
    warnings = [text for kind, text in page.console if kind in ("warning", "error")]
    assert not [w for w in warnings if "deprecated" in w], warnings


def test_robot_nodes_and_overlays_are_in_the_scene_tree(loaded):
    page, robot, _, _ = loaded
    paths = [*page.info["robot_nodes"], *page.info["overlays"].values()]
    found = page.page.evaluate(
        """paths => paths.map(p => p.split("/").filter(s => s.length)
            .reduce((n, name) => n && n.children[name], viewer.scene_tree) !== undefined)""",
        paths,
    )
    assert all(found), [p for p, f in zip(paths, found, strict=True) if not f]
    assert len(page.info["robot_nodes"]) == robot.geometry("visual").ngeoms
    # every robot node holds its mesh in the <object> child, as meshcat's set_object does
    meshes = page.page.evaluate(
        """paths => paths.map(p => p.split("/").filter(s => s.length).concat(["<object>"])
            .reduce((n, name) => n && n.children[name], viewer.scene_tree).object.type)""",
        list(page.info["robot_nodes"]),
    )
    assert set(meshes) == {"Mesh"}


def test_seeked_poses_equal_pinocchio(loaded):
    page, robot, data, _ = loaded
    frames = animation_frames(data.t, page.info["fps"])
    nodes = page.info["robot_nodes"]
    worst = 0.0
    for k in (0, len(frames) // 2, len(frames) - 1):  # keys sit on samples (see frames.index)
        assert frames.alpha[k] == 0.0
        page.seek(float(frames.times[k]))
        expected = expected_world_poses(robot, data.q[frames.index[k]])
        got = page.world_matrices(list(nodes))
        for path, name in nodes.items():
            assert got[path] is not None, path
            worst = max(worst, float(np.max(np.abs(got[path] - expected[name]))))
    print(f"largest pose error: {worst:.2e}")
    assert worst <= POSE_TOLERANCE


def test_mirrored_meshes_stay_mirrored(talos_page):
    page, robot, data, _ = talos_page
    geom = robot.geometry("visual")
    mirrored = {o.name for o in geom.geometryObjects if np.prod(o.meshScale) < 0}
    assert any(n.startswith("arm_right") for n in mirrored)
    assert any(n.startswith("leg_right") for n in mirrored)
    paths = [p for p, n in page.info["robot_nodes"].items() if n in mirrored]
    t = page.info["duration_s"]
    page.seek(t)
    expected = expected_world_poses(robot, data.q[-1])
    for path, m in page.world_matrices(paths).items():
        assert np.linalg.det(m[:3, :3]) == pytest.approx(-1.0, abs=1e-5), path
        name = page.info["robot_nodes"][path]
        np.testing.assert_allclose(m, expected[name], atol=POSE_TOLERANCE)


def test_animation_loops_and_pauses(loaded):
    page, _, _, _ = loaded
    assert page.autoplay is True
    state = page.page.evaluate(
        """() => ({
            n: viewer.animator.actions.length,
            loops: viewer.animator.actions.map(a => a.repetitions),
            duration: viewer.animator.duration,
        })"""
    )
    assert state["n"] == len(page.info["robot_nodes"]) + 2  # + moving target and CoM markers
    assert all(r is None or r == float("inf") for r in state["loops"])  # JSON: Infinity -> None
    assert state["duration"] == pytest.approx(page.info["duration_s"], abs=1e-6)
    page.page.evaluate("() => viewer.animator.play()")
    assert page.page.evaluate("viewer.animator.playing") is True
    page.page.evaluate("() => viewer.animator.pause()")
    assert page.page.evaluate("viewer.animator.playing") is False


def test_screenshot_changes_when_the_robot_is_hidden(loaded, tmp_path):
    page, _, _, _ = loaded
    page.seek(page.info["duration_s"] / 2, render=True)
    shown = page.screenshot()
    root = page.info["robot_root"]
    page.page.evaluate(
        """root => {
            const n = root.split("/").filter(s => s.length)
                .reduce((n, name) => n.children[name], viewer.scene_tree);
            n.object.visible = false;
            viewer.set_dirty();
        }""",
        root,
    )
    page.next_frames()
    hidden = page.screenshot()
    page.page.evaluate(
        """root => { root.split("/").filter(s => s.length)
            .reduce((n, name) => n.children[name], viewer.scene_tree).object.visible = true;
            viewer.set_dirty(); }""",
        root,
    )
    changed = np.any(shown != hidden, axis=2).mean()
    assert changed > 0.02, f"only {changed:.1%} of the pixels changed"
    assert len(np.unique(shown.reshape(-1, 3), axis=0)) > 50  # not a blank canvas


def test_a_failing_command_is_shown_and_the_rest_still_replayed(browser, tmp_path):
    import umsgpack

    from pmp_pin.viewer.page import render_page
    from pmp_pin.viewer.recorder import RecordingWindow, import_meshcat
    from pmp_pin.viewer.scene import Scene

    window = RecordingWindow()
    vis = window.visualizer()
    vis["before"].set_object(import_meshcat().geometry.Box([0.2, 0.2, 0.2]))
    bad = umsgpack.packb({"type": "set_transform", "path": "/meshcat/broken", "matrix": None})
    vis["after"].set_object(import_meshcat().geometry.Sphere(0.1))
    commands = [window.commands[0], bad, window.commands[1]]
    entries = [window.entries[0], ("set_transform", "/meshcat/broken"), window.entries[1]]
    info = {"title": "broken", "camera": {"target": [0, 0, 0], "position": [2, 0, 1]}}
    path = tmp_path / "broken.html"
    path.write_text(render_page(Scene(commands, entries, info)))
    page = LoadedPage(browser, path)
    try:
        errors = page.page.evaluate("window.__pmp_errors")
        assert (
            len(errors) == 1 and errors[0]["where"] == "command 1 (set_transform /meshcat/broken)"
        )
        box = page.page.locator("#pmp-errors")
        assert box.is_visible() and "1 error(s)" in box.inner_text()
        exists = page.page.evaluate(
            "() => ['before', 'after'].map(n => n in viewer.scene_tree.children.meshcat.children)"
        )
        assert exists == [True, True]
        assert page.page_errors == []  # caught, not thrown
    finally:
        page.page.close()


def test_obstacles_are_drawn_at_their_pose(browser, planar, tmp_path):
    """An obstacle is a mesh node at its world placement (issue 17), and it is really drawn."""
    from dataclasses import replace

    from pmp_pin.obstacles import Obstacle

    box = Obstacle("box", "box", (0.3, 0.2, 0.1), xyz=(0.0, 0.6, 1.4), rpy=(-0.5, 0.0, 0.0))
    ball = Obstacle("ball", "capsule", (0.05, 0.1), xyz=(0.0, 0.3, 0.6))
    data = replace(planar_reach(planar), obstacles=(box, ball))
    page, _ = _open(browser, planar, data, tmp_path / "scene.html")
    try:
        assert page.page_errors == [] and page.page.evaluate("window.__pmp_errors") == []
        paths = [page.info["overlays"][f"obstacle:{o.name}"] for o in (box, ball)]
        got = page.world_matrices(paths)
        for path, obstacle in zip(paths, (box, ball), strict=True):
            np.testing.assert_allclose(got[path], obstacle.placement.homogeneous, atol=1e-6)
        page.seek(0.0, render=True)
        shown = page.screenshot()
        page.page.evaluate(
            """paths => paths.forEach(p => p.split("/").filter(s => s.length)
                .reduce((n, name) => n.children[name], viewer.scene_tree).set_property("visible", false))""",
            paths,
        )
        page.next_frames()
        page.page.evaluate("() => { viewer.needs_render = true; }")
        page.next_frames()
        assert np.abs(shown.astype(int) - page.screenshot().astype(int)).sum() > 0
    finally:
        page.page.close()


def test_the_uniform_plan_ghost_follows_its_own_plan(browser, planar, tmp_path):
    from dataclasses import replace

    import pinocchio as pin

    from pmp_pin.viewer.ghost import plan_ghost
    from pmp_pin.viewer.skeleton import skeleton_geometry

    data = replace(planar_reach(planar), plan="adapted Cvec plan")
    other = data.q.copy()
    other[:, 4] += np.linspace(0.0, 0.4, len(other))  # the shoulder: another plan
    ghost = plan_ghost(planar, data.t, other, np.ones(planar.nv))
    report = export(planar, data, tmp_path / "scene.html", ghosts=(ghost,))
    page = LoadedPage(browser, report.path)
    try:
        assert page.page_errors == [] and page.page.evaluate("window.__pmp_errors") == []
        (shown,) = page.info["ghosts"]
        geometry = skeleton_geometry(planar.model, planar.ee_frame_id)
        gdata, mdata = geometry.createData(), planar.model.createData()
        frames = animation_frames(data.t, page.info["fps"])
        names = {obj.name: i for i, obj in enumerate(geometry.geometryObjects)}
        worst = 0.0
        for k in (0, len(frames) - 1):
            page.seek(float(frames.times[k]))
            pin.forwardKinematics(planar.model, mdata, other[frames.index[k]])
            pin.updateGeometryPlacements(planar.model, mdata, geometry, gdata)
            got = page.world_matrices(shown["nodes"])
            for path, matrix in got.items():
                i = names[path.rsplit("/", 1)[-1]]
                scale = np.diag([*geometry.geometryObjects[i].meshScale, 1.0])
                worst = max(worst, float(np.abs(matrix - gdata.oMg[i].homogeneous @ scale).max()))
        assert worst <= POSE_TOLERANCE, worst
    finally:
        page.page.close()
