"""Self-collision and obstacle fields: gradients, broad phase, the example reaches, config errors."""

import shutil

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import ROOT, STANDING, non_finite_values, numeric_gradient

import pmp_pin as pp
from pmp_pin import collision as col
from pmp_pin.cli import main
from pmp_pin.config import load_config
from pmp_pin.fields.distance import START_SHARE
from pmp_pin.fields.obstacles import ObstacleField
from pmp_pin.fields.self_collision import SelfCollisionField
from pmp_pin.obstacles import Obstacle
from pmp_pin.runner import run

PLANAR_OBSTACLE = ROOT / "configs" / "paper" / "planar_obstacle.yaml"
TALOS_TABLE = ROOT / "configs" / "humanoids" / "talos_table.yaml"
TALOS_SELF = ROOT / "configs" / "humanoids" / "talos_self_collision.yaml"


def near_pairs(field, state):
    """(indices, distances) of the pairs within their activation distance at ``state``."""
    ks, d, *_ = field._near(state)
    inside = d < field.d_on[ks]
    return ks[inside], d[inside]


def check_gradient(robot, field, q, *, atol):
    state = pp.RobotState(robot)
    state.update(q)
    tau, stiffness = field.linearize(state, 0.0)
    grad = numeric_gradient(robot, field, state, q)
    np.testing.assert_allclose(tau, -grad, atol=atol, err_msg=field.name)
    np.testing.assert_allclose(tau, field.torque(state, 0.0), atol=1e-12)
    np.testing.assert_allclose(stiffness, stiffness.T, atol=1e-9 * np.abs(stiffness).max())
    assert np.linalg.eigvalsh(stiffness).min() > -1e-9 * np.abs(stiffness).max()
    return tau


@pytest.fixture(scope="module")
def self_demo():
    """The Talos reach across the body, with the field (`on`) and measuring only (`off`)."""
    return run(load_config(TALOS_SELF), progress=False)


# ---------------------------------------------------------------------- the barrier
def test_barrier_engages_c2_at_the_activation_distance_and_derives_from_its_potential():
    gain, d_on = 400.0, 0.05
    for d in (d_on, d_on + 0.01, 1.0):
        assert col.barrier(d, d_on, gain) == (0.0, 0.0, 0.0)
    _, f0, k0 = col.barrier(0.0, d_on, gain)
    assert f0 == pytest.approx(gain) and k0 == pytest.approx(3 * gain / d_on)
    assert col.barrier(-d_on, d_on, gain)[1] == pytest.approx(8 * gain)  # grows through contact
    h = 1e-6
    for d in (-0.02, 0.0, 0.013, 0.049):
        _, f, k = col.barrier(d, d_on, gain)
        up, down = col.barrier(d + h, d_on, gain), col.barrier(d - h, d_on, gain)
        assert f == pytest.approx(-(up[0] - down[0]) / (2 * h), rel=1e-6)  # f = -dU/dd
        assert k == pytest.approx(-(up[1] - down[1]) / (2 * h), rel=1e-6)  # k = -df/dd
    # f, f' and f'' vanish at d_on: one wall length before it they are O(e^3), O(e^2), O(e)
    e = 1e-3
    _, f, k = col.barrier(d_on - e, d_on, gain)
    assert f == pytest.approx(gain * (e / d_on) ** 3) and k == pytest.approx(
        3 * gain * e**2 / d_on**3
    )


# ---------------------------------------------------------------------- pairs and broad phase
def test_pairs_skip_the_srdf_disabled_and_adjacent_links(talos):
    geom = col.convex_collision_geometry(talos)
    srdf = talos.source.srdf
    assert srdf is not None and srdf.name == "talos.srdf"
    pairs = col.self_collision_pairs(talos.model, geom, srdf)
    everything = col.self_collision_pairs(talos.model, geom, None)
    # 1326 pairs of 52 geometries: 116 on one body, 57 adjacent, 270 more disabled by the SRDF
    assert len(everything) == 1153 and len(pairs) == 883
    assert set(pairs) < set(everything)

    def named(ps):
        return {(geom.geometryObjects[a].name, geom.geometryObjects[b].name) for a, b in ps}

    grandparent = ("leg_left_1_link_0", "leg_left_3_link_0")  # not adjacent, disabled in the SRDF
    assert grandparent in named(everything) and grandparent not in named(pairs)
    for a, b in pairs:
        ja, jb = geom.geometryObjects[a].parentJoint, geom.geometryObjects[b].parentJoint
        assert not col.adjacent(talos.model, ja, jb)


def test_a_hull_is_never_closer_than_its_mesh(talos):
    mesh = pin.GeometryModel(talos.geometry("collision"))
    hulls = col.convex_collision_geometry(talos)
    pairs = col.self_collision_pairs(talos.model, hulls, talos.source.srdf)[::40]
    exact = col.DistanceSet(talos.model, mesh, pairs)
    convex = col.DistanceSet(talos.model, hulls, pairs)
    state = pp.RobotState(talos)
    exact.place(state.data)
    convex.place(state.data)
    ks = np.arange(len(pairs))
    d_mesh, d_hull = exact.distances(ks)[0], convex.distances(ks)[0]
    assert np.all(d_hull <= d_mesh + 1e-9)
    assert np.max(d_mesh - d_hull) < 2e-3  # Talos' collision meshes are nearly convex


def test_the_placement_view_is_pinocchios(talos):
    field = SelfCollisionField(talos)
    ds = field.distances
    state = pp.RobotState(talos).update(
        pin.integrate(talos.model, talos.q0, np.full(talos.nv, 0.1))
    )
    ds.place(state.data)
    assert ds._view is not None  # the contiguous layout of this Pinocchio (no copying fallback)
    for i, oMg in enumerate(ds.data.oMg):
        np.testing.assert_array_equal(ds.placements[i, :9].reshape(3, 3, order="F"), oMg.rotation)
        np.testing.assert_array_equal(ds.placements[i, 9:], oMg.translation)


def test_the_broad_phase_never_drops_a_pair_within_reach(talos):
    field = SelfCollisionField(talos)
    ds = field.distances
    state = pp.RobotState(talos)
    field.start(state, 0.0)
    rng = np.random.default_rng(7)
    everything = np.arange(ds.n_pairs)
    reach = np.full(ds.n_pairs, 0.05)
    kept = []
    for scale in (0.0, 0.02, 0.05, 0.2, 0.05):  # the cache holds the previous posture's distances
        state.update(pin.integrate(talos.model, talos.q0, rng.normal(scale=scale, size=talos.nv)))
        ds.place(state.data)
        ks = ds.candidates(reach).copy()
        bounds = ds.bounds[: len(ks)].copy()
        d = ds.distances(everything)[0]
        assert set(np.flatnonzero(d < reach)) <= set(ks)
        assert np.all(bounds <= d[ks] + 1e-12)
        kept.append(len(ks))
    assert max(kept) < 100  # of 883 pairs (measured 21-70): the rest is excluded without coal


# ---------------------------------------------------------------------- gradients
def _planar_touching(planar, field, min_pairs):
    """A random posture of the planar body where at least ``min_pairs`` pairs are within reach."""
    state = pp.RobotState(planar)
    rng = np.random.default_rng(11)
    for _ in range(500):
        q = planar.q0 + rng.normal(scale=0.6, size=planar.nv)
        if len(near_pairs(field, state.update(q))[0]) >= min_pairs:
            return q
    raise AssertionError("no posture found")


def test_self_collision_torque_is_minus_the_gradient_on_the_planar_body(planar):
    field = SelfCollisionField(planar, distance=0.1, gain=100.0)
    field.start(pp.RobotState(planar), 0.0)
    q = _planar_touching(planar, field, 3)
    tau = check_gradient(planar, field, q, atol=1e-6)  # measured 3.5e-8
    assert np.abs(tau).max() > 1.0


def test_self_collision_torque_is_minus_the_gradient_on_talos(talos, self_demo):
    field = SelfCollisionField(talos)
    field.start(pp.RobotState(talos), 0.0)
    q = self_demo.variants["off"].trajectory.q[-1]  # the hand inside the left hip
    ks, d = near_pairs(field, pp.RobotState(talos).update(q))
    assert len(ks) >= 3 and d.min() < -0.01  # overlapping pairs (EPA) and separated ones (GJK)
    tau = check_gradient(talos, field, q, atol=5e-6)  # measured 1.4e-7
    assert np.abs(tau).max() > 100.0


def test_obstacle_torque_is_minus_the_gradient_on_the_planar_body(planar):
    box = Obstacle("box", "box", (0.4, 0.1, 0.1), xyz=(0.0, 0.40, 1.52), rpy=(0.3, 0.0, 0.0))
    ball = Obstacle("ball", "sphere", (0.05,), xyz=(0.0, 0.44, 1.72))
    field = ObstacleField(planar, [box, ball], distance=0.1, gain=100.0)
    raised = planar.with_start(
        pin.integrate(planar.model, planar.q0, np.r_[0, 0, 0, 0, -1.0, 0, 0])
    )
    field.start(pp.RobotState(raised), 0.0)  # the start posture: the arm away from both
    ks, _ = near_pairs(field, pp.RobotState(planar))
    assert {field.distances.pairs[k][1] - field.distances.pairs[0][1] for k in ks} == {0, 1}
    tau = check_gradient(planar, field, planar.q0, atol=3e-6)  # measured 9.8e-8
    assert np.abs(tau).max() > 1.0


def test_obstacle_torque_is_minus_the_gradient_on_talos(talos):
    state = pp.RobotState(talos)
    hand = state.frame_position(talos.ee_frame_id)
    table = Obstacle(
        "table", "box", (0.4, 0.4, 0.04), xyz=tuple(hand + np.array([0.05, 0.0, -0.19]))
    )
    post = Obstacle("post", "capsule", (0.03, 0.3), xyz=tuple(hand + np.array([0.0, -0.19, 0.0])))
    field = ObstacleField(talos, [table, post])
    raise_arm = np.zeros(talos.nv)
    raise_arm[talos.model.joints[talos.joint_id("arm_right_2_joint")].idx_v] = -0.8
    away = talos.with_start(pin.integrate(talos.model, talos.q0, raise_arm))
    field.start(pp.RobotState(away), 0.0)
    ks, _ = near_pairs(field, state)
    assert len(ks) >= 3
    tau = check_gradient(talos, field, talos.q0, atol=5e-6)  # measured 2.1e-7
    assert np.abs(tau).max() > 10.0
    assert np.abs(tau[:6]).max() > 1.0  # the floating base is pushed too


def test_the_start_posture_is_at_rest(talos):
    field = SelfCollisionField(talos)  # Talos' thighs are 12 mm apart in half_sitting
    state = pp.RobotState(talos)
    field.start(state, 0.0)
    assert not np.any(field.torque(state, 0.0))
    ds = field.distances
    ds.place(state.data)
    d0 = ds.distances(np.arange(ds.n_pairs))[0]
    np.testing.assert_allclose(field.d_on, np.minimum(0.05, START_SHARE * d0))
    assert field.d_on.min() == pytest.approx(START_SHARE * 0.0119, abs=1e-4)


def test_pairs_in_contact_at_the_start_are_ignored_and_noted():
    config = load_config(PLANAR_OBSTACLE, ["fields.self_collision={}"]).variant("past")
    from pmp_pin.scenario import build_scenario

    sc = build_scenario(config)
    field = sc.composer.field("self_collision")
    assert field.ignored and all({a, b} == {"thigh", "trunk"} for a, b in field.ignored)
    assert any("already in contact in the start posture" in n for n in sc.notes)


# ---------------------------------------------------------------------- the example reaches
def test_the_reach_across_the_body_collides_without_the_field_and_clears_with_it(self_demo):
    on, off = self_demo.variants["on"], self_demo.variants["off"]
    assert off.metrics["self_collision_min_distance_m"] < -0.01  # through the left hip
    assert off.metrics["self_collision_min_distance_pair"] == (
        "leg_left_1_link/gripper_right_fingertip_3_link"
    )
    assert on.metrics["self_collision_min_distance_m"] > 0.005
    assert on.metrics["reached"]
    assert not np.any(off.trajectory.field_torques["self_collision"])  # off only measures
    # the field's own figure, independently at every sample: no pair of the hand overlaps
    field = on.scenario.composer.field("self_collision")
    state = pp.RobotState(on.scenario.robot)
    assert min(field.margin(state.update(q)) for q in on.trajectory.q) > 0.005


@pytest.mark.parametrize(
    ("path", "variant"),
    [(PLANAR_OBSTACLE, "past"), (PLANAR_OBSTACLE, "blocked"), (TALOS_TABLE, None)],
)
def test_obstacle_clearance_stays_positive_along_the_whole_path(path, variant):
    config = load_config(path, ["integrator.record_dt=0.005"])
    config = config.variant(variant) if variant else config
    result = run(config, progress=False)
    field = result.scenario.composer.field("obstacles")
    state = pp.RobotState(result.scenario.robot)
    clearance = [field.margin(state.update(q)) for q in result.trajectory.q]
    assert min(clearance) > 0.005
    assert result.metrics["obstacle_min_distance_m"] == pytest.approx(min(clearance))
    if variant != "blocked":
        assert result.metrics["reached"]
        # without the repulsion the same reach goes into the obstacle: the example is not idle
        weak = load_config(path, ["fields.obstacles.gain=1e-6"])
        weak = weak.variant(variant) if variant else weak
        assert run(weak, progress=False).metrics["obstacle_min_distance_m"] < 0


def test_a_reach_stalled_by_an_obstacle_is_not_reached_and_names_it():
    # The wall lies across the straight path: the repulsion balances the (saturated) pull, a local
    # minimum of the potential; the run ends on time, in front of the wall.
    result = run(load_config(PLANAR_OBSTACLE).variant("blocked"), progress=False)
    m = result.metrics
    assert not m["reached"] and m["final_error_m"] > 0.2
    assert m["limiting"] == "obstacle:wall"
    assert m["obstacle_min_distance_m"] > 0.005
    hand_y = result.trajectory.p_ee[:, 0]
    assert hand_y.max() < 0.56 - 0.03  # never past the wall's near face


# ---------------------------------------------------------------------- config and outputs
def test_the_fields_are_off_unless_asked(planar):
    from pmp_pin.scenario import build_scenario

    plain = build_scenario(load_config(ROOT / "configs" / "paper" / "fig3.yaml"))
    names = [f.name for f in plain.composer.fields]
    assert "self_collision" not in names and "obstacles" not in names
    assert (
        "self_collision_min_distance_m"
        not in run(
            load_config(ROOT / "configs" / "paper" / "fig3.yaml", ["adaptation=null"]),
            progress=False,
        ).metrics
    )


def test_run_writes_the_metrics_and_draws_the_obstacles(tmp_path):
    out = tmp_path / "run"
    assert main(["run", str(PLANAR_OBSTACLE), "--out", str(out), "--quiet", "--no-plots",
                 "--set", "variants=null", "--set", "fields.self_collision={}"]) == 0  # fmt: skip
    import json

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["obstacle_min_distance_m"] > 0 and metrics["self_collision_min_distance_m"] > 0
    assert not non_finite_values(out / "metrics.json")
    page = (out / "scene.html").read_text()
    assert "/meshcat/pmp/obstacles/box" in page
    # the saved folder alone rebuilds the page with its obstacle (config.yaml holds them)
    assert main(["view", str(out), "--out", str(tmp_path / "again.html")]) == 0
    assert "/meshcat/pmp/obstacles/box" in (tmp_path / "again.html").read_text()


def test_the_posture_figure_draws_the_obstacles():
    from pmp_pin.plots import posture_figure

    result = run(load_config(PLANAR_OBSTACLE).variant("past"), progress=False)
    fig = posture_figure(result)
    labels = [h.get_label() for ax in fig.axes for h in ax.patches]
    assert "obstacles" in labels


def test_a_mesh_obstacle_is_its_convex_hull_and_must_lie_beside_the_config(tmp_path):
    stl = next(
        (ROOT / ".venv").glob(
            "lib/*/site-packages/cmeel.prefix/share/example-robot-data/robots/talos_data/meshes/torso/torso_2_collision.STL"
        ),
        None,
    )
    if stl is None:
        pytest.skip("the Talos meshes are not in .venv")
    shutil.copy(stl, tmp_path / "rock.stl")
    base = yaml.safe_load(PLANAR_OBSTACLE.read_text())
    base.pop("variants")
    base["robot"]["urdf"] = str(ROOT / "urdf" / "planar7.urdf")
    base["obstacles"] = [{"name": "rock", "shape": "mesh", "mesh": "rock.stl", "scale": 0.5,
                          "pose": {"xyz": [0.0, 0.6, 1.0]}}]  # fmt: skip
    path = tmp_path / "mesh.yaml"
    path.write_text(yaml.safe_dump(base))
    from pmp_pin.scenario import build_scenario

    sc = build_scenario(load_config(path))
    rock = sc.obstacles[0]
    assert rock.mesh == (tmp_path / "rock.stl").resolve()
    verts, faces = rock.triangles()
    assert len(verts) >= 4 and faces.max() < len(verts)
    hull = rock.geometry()
    assert type(hull).__name__ == "Convex"
    out = tmp_path / "run"  # the run folder's config.yaml reads the same mesh (view rebuilds it)
    assert main(["run", str(path), "--out", str(out), "--quiet", "--no-plots"]) == 0
    assert main(["view", str(out), "--out", str(tmp_path / "again.html")]) == 0
    assert "/meshcat/pmp/obstacles/rock" in (tmp_path / "again.html").read_text()
    outside = tmp_path / "elsewhere"  # a config one folder down may not read the mesh above it
    outside.mkdir()
    base["obstacles"][0]["mesh"] = "../rock.stl"
    (outside / "escape.yaml").write_text(yaml.safe_dump(base))
    assert main(["validate", str(outside / "escape.yaml")]) == 2


BAD_OBSTACLES = [
    ({"name": "a", "shape": "box", "size": [0.1, 0.2]}, "obstacles[0].size", "needs 3 values"),
    ({"name": "a", "shape": "box", "size": [0.1, -0.2, 0.3]}, "obstacles[0].size[1]", "> 0 m"),
    ({"name": "a", "shape": "sphere"}, "obstacles[0].size", "a sphere needs 'size'"),
    ({"name": "a", "shape": "capsule", "size": [0.1]}, "obstacles[0].size", "[radius, length]"),
    ({"name": "a", "shape": "cone", "size": [0.1]}, "obstacles[0].shape", "must be one of"),
    ({"name": "a", "shape": "mesh"}, "obstacles[0].mesh", "needs 'mesh'"),
    ({"name": "a", "shape": "mesh", "mesh": "nope.stl"}, "obstacles[0].mesh", "not found"),
    ({"name": "a", "shape": "mesh", "mesh": "/etc/passwd"}, "obstacles[0].mesh", "outside"),
    ({"name": "a", "shape": "box", "size": [1, 1, 1], "scale": 2}, "obstacles[0].scale", "only a mesh"),
    ({"name": "a b", "shape": "sphere", "size": [0.1]}, "obstacles[0].name", "letters"),
    ({"name": "a", "shape": "sphere", "size": [0.1], "pose": {"xyz": [0, 0]}}, "obstacles[0].pose.xyz", "needs 3 values"),
    ({"name": "a", "shape": "sphere", "size": [0.1], "pose": {"rpy": [0, 0, float("nan")]}}, "obstacles[0].pose.rpy[2]", "finite"),
    ({"name": "a", "shape": "sphere", "size": [0.1], "colour": "red"}, "obstacles[0].colour", "unknown key"),
]  # fmt: skip


@pytest.mark.parametrize(("entry", "key", "words"), BAD_OBSTACLES)
def test_a_bad_obstacle_exits_2_naming_its_key(tmp_path, capsys, entry, key, words):
    base = yaml.safe_load(PLANAR_OBSTACLE.read_text())
    base.pop("variants")
    base["robot"]["urdf"] = str(ROOT / "urdf" / "planar7.urdf")
    base["obstacles"] = [entry]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(base))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"pmp-pin: error: {path}: {key}: "), err
    assert words in err, err
    assert len(err.splitlines()) == 1


def test_duplicate_obstacle_names_and_bad_field_values_name_their_key(tmp_path, capsys):
    base = yaml.safe_load(PLANAR_OBSTACLE.read_text())
    base.pop("variants")
    base["robot"]["urdf"] = str(ROOT / "urdf" / "planar7.urdf")
    base["obstacles"] = [{"name": "a", "shape": "sphere", "size": [0.1]}] * 2
    path = tmp_path / "dup.yaml"
    path.write_text(yaml.safe_dump(base))
    assert main(["validate", str(path)]) == 2
    assert "obstacles: obstacle names must be unique, repeated: a" in capsys.readouterr().err
    for key, value, words in (
        ("fields.self_collision.distance", "0", "must be > 0 m"),
        ("fields.self_collision.gain", "-1", "must be > 0 N"),
        ("fields.obstacles.distance", "inf", "finite"),
    ):
        assert main(["validate", str(PLANAR_OBSTACLE), "--set", f"{key}={value}"]) == 2
        err = capsys.readouterr().err
        assert f": {key}: " in err and words in err, err


def test_a_robot_without_collision_geometry_is_refused(humanoid):
    with pytest.raises(pp.ModelError, match="no collision geometry"):
        SelfCollisionField(humanoid)


def test_the_planar_body_is_covered_by_collision_spheres(planar):
    geom = planar.geometry("collision")
    tables = yaml.safe_load((ROOT / "urdf" / "planar7_tables.yaml").read_text())
    model = planar.model
    for row in tables["links"]:
        spheres = [
            o for o in geom.geometryObjects if model.frames[o.parentFrame].name == row["name"]
        ]
        ys = np.array(sorted(o.placement.translation[1] for o in spheres))
        radius = spheres[0].geometry.radius
        assert radius == pytest.approx(row["width"] / 2)
        assert ys[0] == 0.0 and ys[-1] == pytest.approx(row["length"])
        assert np.diff(ys).max() <= radius + 1e-12
    assert STANDING  # the fixture's posture (conftest) is the configs' one


def test_the_barrier_stiffness_keeps_the_5ms_step_stable(monkeypatch):
    # The stalled reach presses the hand into a barrier whose stiffness (3 G / d_on = 24 kN/m at
    # contact, through a 1.7 m lever) is far beyond an explicit 5 ms step; with its Gauss-Newton
    # stiffness in the implicit step the hand waits in front of the wall (measured: |a| <= 1.6
    # rad/s^2 over the last 0.3 s); treated explicitly the same plan chatters through it
    # (measured: 7e3 rad/s^2 and 56 mm into the wall).
    def last(result):
        tr = result.trajectory
        return np.abs(tr.a[tr.t > 0.7]).max(), result.metrics["obstacle_min_distance_m"]

    config = load_config(PLANAR_OBSTACLE).variant("blocked")
    acc, clearance = last(run(config, progress=False))
    assert acc < 5.0 and clearance > 0.005
    from pmp_pin.fields.distance import DistanceField

    implicit = DistanceField.accumulate
    monkeypatch.setattr(
        DistanceField,
        "accumulate",
        lambda self, state, t, tau, stiffness=None: implicit(self, state, t, tau),
    )
    acc, clearance = last(run(config, progress=False))
    assert acc > 250.0 and clearance < 0


def test_the_collision_page_is_up_to_date(capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_collision", ROOT / "tools" / "make_collision.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert tool.main(["--check"]) == 0, capsys.readouterr().out
