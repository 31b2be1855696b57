"""Execution in MuJoCo: the model built from Pinocchio's, standing still, the paper's plans, the CLI.

The MuJoCo model must be the Pinocchio model: same mass, CoM, frame placements, mass matrix and
gravity torques at random postures. A robot that executes a motionless plan must stand: the ground
carries its weight, its feet neither slip nor tilt, the CoP sits where the ankle torque puts it.
The paper's uniform plan needs a CoP beyond the foot and tips over; the adapted one stays up.
"""

import json
import math
import sys

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import ROOT, TALOS_ROBOT, random_q
from test_cli import QUIET, one_error_line, planar_config

pytest.importorskip("mujoco")
import mujoco

from pmp_pin.cli import main
from pmp_pin.config import from_dict, load_config
from pmp_pin.execution.builder import SOLE_SPACING, build_model
from pmp_pin.execution.report import execution_metrics
from pmp_pin.execution.run import gains, mujoco_model, root_frame, standing_plan
from pmp_pin.execution.tracker import execute
from pmp_pin.runner import run
from pmp_pin.scenario import build_scenario
from pmp_pin.soles import sole_outline

FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
EXECUTION_KEYS = (
    "engine",
    "fell",
    "hand_final_error_m",
    "hand_max_tracking_error_m",
    "foot_max_slip_m",
    "foot_max_tilt_deg",
    "torque_saturated_s",
)
TALOS_STANDING = {  # half-sitting, grippers and head locked, both soles on the ground
    "name": "talos_standing",
    "robot": TALOS_ROBOT,
    "support": {"feet": ["left_sole_link", "right_sole_link"]},
    "task": {"offset": [0.1, 0.0, 0.0]},
    "execution": {"hold": 0.0},
}


def mujoco_of(robot, feet):
    kp, kd = gains(robot, None, None)
    return build_model(robot, robot.q0, feet, kp=kp, kd=kd)


def soles(robot, feet):
    return {f: sole_outline(robot, f) for f in feet}


@pytest.fixture(scope="module")
def planar_mj(planar):
    return mujoco_of(planar, soles(planar, [root_frame(planar)]))


@pytest.fixture(scope="module")
def talos_mj(talos):
    return mujoco_of(talos, soles(talos, ["left_sole_link", "right_sole_link"]))


@pytest.fixture(params=["planar", "talos"])
def pair(request):
    robot = request.getfixturevalue(request.param)
    return robot, request.getfixturevalue(f"{request.param}_mj")


def forward(mj, q, v=None):
    data = mujoco.MjData(mj.model)
    data.qpos[:] = mj.qpos(q)
    if v is not None:
        data.qvel[:] = mj.qvel(q, v)
    mujoco.mj_forward(mj.model, data)
    return data


# ---------------------------------------------------------------------- the model
def test_root_joints(planar_mj, talos_mj):
    assert planar_mj.root == "sagittal"  # fixed at the ankle in Pinocchio, free here
    assert planar_mj.model.nq == 3 + 7 and planar_mj.root_axes == (1, 2, 0)
    assert talos_mj.root == "free" and talos_mj.model.nq == talos_mj.robot.nq
    assert talos_mj.model.nu == talos_mj.robot.n_actuated == 28
    for mj, dofs in ((planar_mj, 3), (talos_mj, 6)):  # nothing is welded to the world
        roots = np.flatnonzero(mj.model.body_parentid == 0)[1:]
        assert len(roots) == 1 and mj.model.body_dofnum[roots[0]] == dofs


def test_same_mass_and_com(pair):
    robot, mj = pair
    rng = np.random.default_rng(1)
    assert mj.total_mass() - mj.foot_mass == pytest.approx(pin.computeTotalMass(robot.model), 1e-12)
    for _ in range(3):
        q = random_q(robot, rng)
        data = forward(mj, q)
        mass = mj.model.body_mass.copy()
        if mj.foot_mass:
            mass[mj.feet[0].body] = 0.0  # the added foot: Pinocchio's root link has no mass
        com = mass @ data.xipos / mass.sum()
        assert (
            np.abs(com - pin.centerOfMass(robot.model, robot.model.createData(), q)).max() < 1e-12
        )


def test_same_frame_placements(pair):
    robot, mj = pair
    rng = np.random.default_rng(2)
    pdata = robot.model.createData()
    for _ in range(3):
        q = random_q(robot, rng)
        data = forward(mj, q)
        pin.framesForwardKinematics(robot.model, pdata, q)
        for f in range(robot.model.nframes):
            site = mj.frame_sites[f]
            assert np.abs(data.site_xpos[site] - pdata.oMf[f].translation).max() < 1e-9
            rot = data.site_xmat[site].reshape(3, 3)
            assert np.abs(rot - pdata.oMf[f].rotation).max() < 1e-9


def test_same_gravity_torques_and_mass_matrix(pair):
    robot, mj = pair
    rng = np.random.default_rng(3)
    model = mj.model
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT  # no floor, no limits
    try:
        pdata = robot.model.createData()
        for _ in range(3):
            q = random_q(robot, rng)
            data = forward(mj, q)
            data.qacc[:] = 0.0
            mujoco.mj_inverse(model, data)
            g = pin.computeGeneralizedGravity(robot.model, pdata, q)
            act = robot.actuated_v_idx
            assert np.abs(data.qfrc_inverse[mj.act_dof] - g[act]).max() < 1e-9 * max(
                1.0, np.abs(g).max()
            )
            if robot.floating_base:  # MuJoCo's free joint: world-frame force, local torque
                pin.forwardKinematics(robot.model, pdata, q)
                rot = pdata.oMi[1].rotation
                assert np.allclose(data.qfrc_inverse[mj.root_dof[:3]], rot @ g[:3], atol=1e-9)
                assert np.allclose(data.qfrc_inverse[mj.root_dof[3:]], g[3:6], atol=1e-9)
            else:  # holding the free foot: the whole weight, and the ankle's torque + the foot's
                weight = mj.total_mass() * -robot.model.gravity.linear[2]
                slide_z, hinge = mj.root_dof[1], mj.root_dof[2]
                foot = mj.feet[0].body
                foot_moment = mj.foot_mass * 9.81 * data.xipos[foot][1]
                assert data.qfrc_inverse[slide_z] == pytest.approx(weight, rel=1e-12)
                assert data.qfrc_inverse[hinge] == pytest.approx(g[0] + foot_moment, abs=1e-9)
            v = rng.normal(size=robot.nv)  # same kinetic energy: same mass matrix
            data = forward(mj, q, v)
            full = np.zeros((model.nv, model.nv))
            mujoco.mj_fullM(model, data, full)
            qvel = mj.qvel(q, v)
            rotors = 0.5 * qvel @ (model.dof_armature * qvel)  # the servos' armature, alone
            assert 0.5 * qvel @ full @ qvel - rotors == pytest.approx(
                0.5 * v @ pin.crba(robot.model, pdata, q) @ v, rel=1e-10
            )
    finally:
        model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)


def test_coordinates_round_trip(pair):
    robot, mj = pair
    rng = np.random.default_rng(4)
    q = random_q(robot, rng)
    v = rng.normal(size=robot.nv)
    back, root = mj.configuration(mj.qpos(q))
    assert np.abs(pin.difference(robot.model, q, back)).max() < 1e-12
    assert root.isIdentity()
    assert np.abs(mj.velocity(mj.qpos(q), mj.qvel(q, v)) - v).max() < 1e-12


def test_joints_limits_actuators_and_soles(talos, talos_mj):
    model, mj = talos.model, talos_mj
    for j in mj.joints:
        jid = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_JOINT, j.name)
        lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
        assert np.allclose(mj.model.jnt_range[jid], [lo, hi])  # radians, not degrees
        act = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_ACTUATOR, j.name)
        effort = model.effortLimit[j.idx_v]
        assert np.allclose(mj.model.actuator_forcerange[act], [-effort, effort])
        # the servo's spring is explicit: armature 4 kp dt^2 (URDFs give none), omega dt <= 1/2
        kp = mj.model.actuator_gainprm[act, 0]
        armature = mj.model.dof_armature[mj.model.jnt_dofadr[jid]]
        assert armature == pytest.approx(max(model.armature[j.idx_v], 4 * kp * 1e-6), rel=1e-12)
        assert mj.model.opt.timestep * np.sqrt(kp / armature) <= 0.5 + 1e-12
    assert np.all(np.isfinite(mj.effort)) and mj.effort.min() > 0
    for foot in mj.feet:  # the sole's hull, flat on the ground, points at most 5 cm apart
        ring = np.vstack([foot.sole, foot.sole[:1]])
        assert np.linalg.norm(np.diff(ring, axis=0), axis=1).max() <= SOLE_SPACING + 1e-12
        data = forward(mj, talos.q0)
        world = data.geom_xpos[foot.geoms]
        assert np.ptp(world[:, 2]) < 1e-12 and len(world) >= 4
        assert world[:, 2].min() == pytest.approx(mj.ground_height + 0.002, abs=1e-12)


# ---------------------------------------------------------------------- standing still
@pytest.fixture(scope="module")
def standing():
    """Talos in half-sitting and the planar body standing, each executed for 2 s."""
    out = {}
    configs = {
        "talos": from_dict(TALOS_STANDING),
        "planar": load_config(FIG3, ["execution.hold=0", "adaptation=null"]),
    }
    for name, config in configs.items():
        scenario = build_scenario(config)
        motion = standing_plan(scenario, 2.0)
        mj, tracking = mujoco_model(scenario, motion.q[0])
        ex = execute(mj, motion, tracking)
        goal = ex.p_ee[0][list(scenario.robot.task_axes)]
        out[name] = (scenario, mj, ex, execution_metrics(ex, scenario.robot.task_axes, goal))
    return out


@pytest.mark.parametrize("name", ["talos", "planar"])
def test_standing_still_stays_up(standing, name):
    _, mj, ex, m = standing[name]
    assert ex.t[-1] == pytest.approx(2.0)
    assert not m["fell"]
    assert m["foot_max_slip_m"] < 1e-4  # the 0.1 mm (measured: 1 um Talos, 14 um planar)
    assert m["foot_max_tilt_deg"] < 0.1  # measured 0.0005 deg (Talos), 0.03 deg (planar)
    assert m["hand_final_error_m"] < 2e-3
    assert m["torque_saturated_s"] == 0.0
    weight = mj.total_mass() * 9.81  # the ground carries the robot (and the added foot)
    fz = ex.contact_force[..., 2].sum(axis=1)
    assert np.abs(fz[-500:] / weight - 1).max() < 2e-3


def test_standing_cop_is_where_the_ankle_torque_puts_it(standing):
    """Planar body: y_CoP = (ankle gravity torque + the foot's own moment) / weight (mean, 1 s)."""
    scenario, mj, ex, _ = standing["planar"]
    robot = scenario.robot
    g_ankle = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), robot.q0)[0]
    foot_y = mj.model.body_ipos[mj.feet[0].body][1]
    expected = (g_ankle + mj.foot_mass * 9.81 * foot_y) / (mj.total_mass() * 9.81)
    assert np.mean(ex.cop[-1000:, 0, 1]) == pytest.approx(expected, abs=2e-3)  # -7.4 mm


def test_a_light_link_between_two_servos_does_not_chatter_on_the_ground():
    # G1's ankle-pitch link (0.074 kg, 7e-6 kg m^2) sits between two 350 N m/rad servos; MuJoCo
    # integrates their springs explicitly (omega dt = 7 at 1 ms without armature). Standing at the
    # end of its forward reach (arm out, 2/3 of the weight on the right foot) it then rocked from
    # foot to foot at 14 Hz and walked 62 mm in 2 s. With the servos' armature (4 kp dt^2): 0.41 mm
    # and 0.64 deg of tilt (from the relaxed start that stops once its drift adds no torque; 0.04 mm
    # from the older one).
    from pmp_pin.runner import plan

    config = load_config(
        ROOT / "configs" / "humanoids" / "g1_reach.yaml", ["execution={engine: mujoco}"]
    )
    scenario = build_scenario(config.variant("forward"))
    q = plan(scenario).trajectory.q[-1]
    mj, tracking = mujoco_model(scenario, q)
    ex = execute(mj, standing_plan(scenario, 2.0, q), tracking)
    m = execution_metrics(ex, scenario.robot.task_axes, ex.p_ee[0][list(scenario.robot.task_axes)])
    assert not m["fell"]
    assert m["foot_max_slip_m"] < 1.0e-3 and m["foot_max_tilt_deg"] < 1.5
    assert any("armature raised" in note for note in mj.notes)


def test_feed_forward_is_what_the_actuators_apply_at_rest(standing):
    """After settling, the actuators apply the plan's torques: PD errors are tiny."""
    _, _, ex, _ = standing["talos"]
    tail = slice(-500, None)
    assert np.abs(ex.tau[tail] - ex.tau_ff[tail]).max() < 0.05 * np.abs(ex.tau_ff).max()


# ---------------------------------------------------------------------- the paper's plans
@pytest.fixture(scope="module")
def fig3_executed():
    config = load_config(FIG3, ["execution.engine=mujoco", "adaptation.workers=1"])
    return run(config, progress=False)


def test_fig3_uniform_tips_over_and_adapted_stays_up(fig3_executed):
    m = fig3_executed.metrics
    uniform, adapted = m["initial_execution"], m["execution"]
    for report in (uniform, adapted):
        assert set(EXECUTION_KEYS) <= set(report)
        assert all(math.isfinite(report[k]) for k in EXECUTION_KEYS[2:])
    # the uniform plan needs the CoP 0.28 m ahead of the ankle, past the toe at 0.25 m
    assert uniform["fell"] and uniform["fell_because"] == "tilt"
    assert 0.7 < uniform["fell_at_s"] < 1.5
    assert not adapted["fell"]
    assert adapted["foot_max_tilt_deg"] < 0.5 and adapted["foot_max_slip_m"] < 1e-3
    assert adapted["hand_final_error_m"] < 0.01
    json.dumps(m, allow_nan=False)


def test_fig3_execution_figure(fig3_executed, tmp_path):
    from pmp_pin.execution.figure import execution_figure, outcome
    from pmp_pin.plots import _save

    png = _save(execution_figure(fig3_executed), tmp_path / "execution.png")
    assert png.stat().st_size > 50_000
    ex, m = fig3_executed.executions["initial"], fig3_executed.metrics["initial_execution"]
    assert outcome(ex, m) == f"fell at {m['fell_at_s']:.2f} s (a foot tipped)"


def test_fig3_executed_hand_follows_the_plan_until_the_foot_tips(fig3_executed):
    ex = fig3_executed.executions["initial"]
    err = np.linalg.norm(ex.p_ee - ex.p_ee_plan, axis=1)
    assert err[: int(0.1 / ex.dt)].max() < 5e-3  # tracking while the foot is flat
    assert err[-1] > 0.1  # and far off once it tipped


# ---------------------------------------------------------------------- CLI
def test_cli_execute_writes_executed_npz_and_metrics(tmp_path, capsys):
    path = planar_config(tmp_path, execution={"hold": 0.2})
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), *QUIET]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    report = metrics["execution"]
    assert report["engine"] == "mujoco" and set(EXECUTION_KEYS) <= set(report)
    assert report["simulated_s"] == pytest.approx(0.5)
    with np.load(out / "executed.npz") as npz:
        for key in ("t", "q", "v", "tau", "p_ee", "feet_pos", "feet_rot", "contact_force", "cop"):
            assert key in npz, key
        assert npz["q"].shape == (len(npz["t"]), 7)
        assert np.isclose(npz["t"][1] - npz["t"][0], 1e-3)
        with np.load(out / "trajectory.npz") as plan:
            goal = plan["goal"]
        final = np.linalg.norm(npz["p_ee"][-1, 1:] - goal)  # the task axes y, z
        assert report["hand_final_error_m"] == pytest.approx(final, rel=1e-12)
        tracking = np.linalg.norm(npz["p_ee"] - npz["p_ee_plan"], axis=1).max()
        assert report["hand_max_tracking_error_m"] == pytest.approx(tracking, rel=1e-12)
        assert report["foot_max_slip_m"] == pytest.approx(npz["foot_slip"].max(), rel=1e-12)
    assert main(["view", str(out)]) == 0  # the scene shows the execution as a ghost
    assert '"ghost_root":"/meshcat/executed"' in (out / "scene.html").read_text()


def test_execute_flag_turns_execution_on(tmp_path):
    path = planar_config(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--execute", *QUIET]) == 0
    assert (out / "executed.npz").is_file()
    resolved = yaml.safe_load((out / "config.yaml").read_text())
    assert resolved["execution"]["engine"] == "mujoco" and resolved["execution"]["dt"] == 1e-3


@pytest.mark.parametrize("command", ["run", "validate"])
def test_missing_mujoco_is_exit_2_with_the_install_hint(command, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    path = planar_config(tmp_path)
    out = tmp_path / "out"
    argv = [command, str(path), "--set", "execution.engine=mujoco"]
    if command == "run":
        argv += ["--out", str(out), *QUIET]
    assert main(argv) == 2
    line = one_error_line(capsys)
    assert line.startswith(f"pmp-pin: error: {path}: execution.engine: ")
    assert 'pip install "pmp-pin[sim]"' in line
    assert not out.exists()


def test_floating_base_without_feet_is_an_execution_error(tmp_path, capsys):
    data = {k: v for k, v in TALOS_STANDING.items() if k != "support"}
    path = tmp_path / "nofeet.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["run", str(path), "--out", str(tmp_path / "o"), *QUIET]) == 2
    line = one_error_line(capsys)
    assert "support.feet" in line and "stand on the ground" in line


# ---------------------------------------------------------------------- the generated page
def test_execution_page_is_current_for_fig3():
    """docs/execution.md's numbers come from tools/make_execution.py (Fig. 3 re-run here)."""
    import subprocess

    tool = ROOT / "tools" / "make_execution.py"
    done = subprocess.run(
        [sys.executable, str(tool), "--check", "--only", "fig3"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    page = (ROOT / "docs" / "execution.md").read_text()
    assert page.startswith("<!-- generated by tools/make_execution.py")
    stored = json.loads((ROOT / "docs" / "execution.json").read_text())
    uniform = stored["fig3 fig3: uniform Cvec"]
    assert uniform["fell"] and f"at {uniform['fell_at_s']:.2f} s" in page


# ---------------------------------------------------------------------- the scene's ghost
def test_ghost_nodes_follow_the_root_pose_and_the_configuration(planar):
    pytest.importorskip("meshcat")
    from pmp_pin.viewer.frames import animation_frames
    from pmp_pin.viewer.ghost import GhostData, add_ghost
    from pmp_pin.viewer.recorder import RecordingWindow

    n = 11
    t = np.linspace(0.0, 1.0, n)
    q = np.tile(planar.q0, (n, 1))
    q[:, 0] += np.linspace(0.0, 0.3, n)  # the ankle moves
    roots = [pin.SE3(pin.exp3(np.array([a, 0.0, 0.0])), np.array([0.0, a, 0.0])) for a in t / 10]
    ghost = GhostData(
        t,
        q,
        np.array([pin.SE3ToXYZQUAT(r) for r in roots]),
        feet=("foot",),
        sole_min=np.array([[-0.06, -0.05, -0.03]]),
        sole_max=np.array([[0.06, 0.25, -0.03]]),
    )
    window = RecordingWindow()
    frames = animation_frames(t, 10.0)  # one frame per sample
    layer = add_ghost(window.visualizer(), window, planar, ghost, frames, 1.0)
    geometry = layer.nodes.geometry
    assert any(obj.name == "foot_sole" for obj in geometry.geometryObjects)  # the sole plate
    data, gdata = planar.model.createData(), geometry.createData()
    for k in (0, 5, 10):
        pin.forwardKinematics(planar.model, data, q[k])
        pin.updateGeometryPlacements(planar.model, data, geometry, gdata)
        for i, path in layer.nodes.paths.items():
            expected = roots[k] * gdata.oMg[i]
            positions, quaternions = layer.clips[path]
            assert np.abs(positions[k] - expected.translation).max() < 1e-12
            rot = pin.Quaternion(np.array(quaternions[k])).normalized().matrix()
            assert np.abs(rot - expected.rotation).max() < 1e-9
