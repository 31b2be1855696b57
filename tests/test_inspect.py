"""pmp-pin inspect: frames by kind, joints in config units, suggested feet and hands, the ground."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

import pmp_pin as pp
from pmp_pin.cli import main
from pmp_pin.inspect import TESTED_HUMANOIDS, inspect_robot, inspect_target

ROOT = Path(__file__).resolve().parents[1]
PLANAR = ROOT / "urdf" / "planar7.urdf"
HUMANOID_CONFIGS = sorted((ROOT / "configs" / "humanoids").glob("*_reach.yaml"))


@pytest.fixture(scope="module")
def planar_report():
    return inspect_target(PLANAR)


@pytest.fixture(scope="module")
def talos_report():
    return inspect_target("talos")


@pytest.fixture(scope="module")
def g1_report():
    return inspect_target("g1")


# ---------------------------------------------------------------------- the planar body
def test_planar_frames_are_grouped_by_pinocchio_frame_type(planar_report):
    model = pin.buildModelFromUrdf(str(PLANAR))
    frames = planar_report.frames
    assert sum(len(v) for v in frames.values()) == model.nframes
    for f in model.frames:
        kind = {pin.FrameType.BODY: "body", pin.FrameType.JOINT: "joint"}.get(f.type, "fixed")
        assert f.name in frames[kind]
    assert {"hand_tip", "pelvis_center", "hand"} <= set(planar_report.link_frames)
    assert "hand_tip_joint" not in planar_report.link_frames  # a fixed joint is not a link
    assert frames["joint"] == ["ankle", "knee", "hip", "lumbar", "shoulder", "elbow", "wrist"]


def test_planar_joints_are_in_degrees_with_the_urdf_limits(planar_report):
    model = pin.buildModelFromUrdf(str(PLANAR))
    assert [j.name for j in planar_report.joints] == list(model.names)[1:]
    for j, info in zip(range(1, model.njoints), planar_report.joints, strict=True):
        iq = model.joints[j].idx_q
        assert info.kind == "revolute" and info.unit == "deg"
        assert info.lower == pytest.approx(math.degrees(model.lowerPositionLimit[iq]), abs=1e-12)
        assert info.upper == pytest.approx(math.degrees(model.upperPositionLimit[iq]), abs=1e-12)
        assert info.effort == pytest.approx(model.effortLimit[model.joints[j].idx_v])
    elbow = next(j for j in planar_report.joints if j.name == "elbow")
    assert (elbow.lower, elbow.upper) == pytest.approx((0.0, 120.0))  # Table 2


def test_planar_reference_posture_limits_are_measured_in_degrees_and_wall_lengths(planar_report):
    # The neutral posture (all zeros) is outside the ankle's range and on the elbow's lower limit.
    by_joint = {a.joint: a for a in planar_report.at_limit}
    ankle = next(j for j in planar_report.joints if j.name == "ankle")
    assert by_joint["ankle"].side == "lower"
    assert by_joint["ankle"].margin == pytest.approx(0.0 - ankle.lower)
    assert by_joint["ankle"].walls == pytest.approx(
        -ankle.lower / ((ankle.upper - ankle.lower) / 50)
    )
    assert by_joint["elbow"].margin == pytest.approx(0.0) and by_joint["elbow"].side == "lower"
    assert "knee" not in by_joint  # neutral 0 deg is mid-range for the knee
    assert all(a.walls <= 3.0 for a in planar_report.at_limit)


def test_planar_has_no_feet_and_its_hand_is_the_tip(planar_report):
    assert planar_report.feet == [] and not planar_report.floating_base
    assert [h.frames for h in planar_report.hands] == [("hand_tip", "hand")]
    assert planar_report.origin_frame == "foot"
    assert not planar_report.humanoid


def test_json_has_the_contract_keys_and_no_nan(capsys):
    assert main(["inspect", str(PLANAR), "--json"]) == 0
    out = capsys.readouterr().out
    report = json.loads(out)  # one object
    assert {"frames", "joints", "feet", "hands", "link_frames", "at_limit", "ground"} <= set(report)
    assert report["hands"] == ["hand_tip"] and report["feet"] == []
    assert {"name", "kind", "unit", "lower", "upper", "effort"} <= set(report["joints"][0])
    assert "NaN" not in out and "Infinity" not in out


def test_text_report_names_its_sections(capsys):
    assert main(["inspect", str(PLANAR)]) == 0
    out = capsys.readouterr().out
    for fragment in ("link frames (body, op)", "joints (7 actuated", "suggested hands", "hand_tip"):
        assert fragment in out


# ---------------------------------------------------------------------- humanoids
def test_talos_feet_hands_and_ground(talos_report):
    r = talos_report
    assert r.humanoid and r.floating_base and r.reference_posture == "half_sitting"
    assert [f.frame for f in r.feet] == ["left_sole_link", "right_sole_link"]
    assert [h.frames[0] for h in r.hands] == ["gripper_left_base_link", "gripper_right_base_link"]
    assert [h.side for h in r.hands] == ["left", "right"]
    assert abs(r.feet_z) < 1e-4  # the world origin is on the ground between the soles
    assert -1e-3 < r.sole_z <= r.feet_z + 1e-9
    assert r.origin_frame is None
    # In half_sitting both grippers sit exactly on a limit (issue 16: lock them).
    assert {(a.joint, a.posture) for a in r.at_limit if a.walls < 1e-9} == {
        ("gripper_left_joint", "reference"),
        ("gripper_right_joint", "reference"),
    }


def test_g1_origin_is_at_the_pelvis_with_the_feet_76_cm_below(g1_report):
    r = g1_report
    assert r.humanoid and r.reference_posture == "neutral"
    assert [f.frame for f in r.feet] == ["left_ankle_roll_link", "right_ankle_roll_link"]
    assert r.origin_frame == "pelvis"
    assert r.feet_z == pytest.approx(-0.757, abs=2e-3)
    assert -0.80 < r.sole_z < r.feet_z - 0.02  # the contact spheres lie below the ankle frame
    assert "right_rubber_hand" in r.hands[1].frames and r.hands[1].side == "right"
    # The neutral posture's straight knees are pressed against their lower limit.
    assert {a.joint for a in r.at_limit} == {"left_knee_joint", "right_knee_joint"}


def test_the_ground_height_matches_the_sole_outline_of_the_support_polygon():
    """The lowest collision point agrees with pmp_pin.soles (a separate code path): the sole
    outline's points lie in the 5 mm slab above it."""
    from pmp_pin.inspect import load
    from pmp_pin.soles import SOLE_SLAB, sole_outline

    loaded = load(ROOT / "configs" / "humanoids" / "talos_reach.yaml")
    r = inspect_robot(loaded.robot)
    data = loaded.robot.model.createData()
    pin.framesForwardKinematics(loaded.robot.model, data, loaded.robot.q0)
    for foot in r.feet:
        oMf = data.oMf[loaded.robot.frame_id(foot.frame)]
        z = (sole_outline(loaded.robot, foot.frame) @ oMf.rotation.T + oMf.translation)[:, 2]
        assert foot.sole_z <= z.min() + 1e-9
        assert z.max() <= foot.sole_z + SOLE_SLAB + 1e-9


@pytest.mark.parametrize("config", HUMANOID_CONFIGS, ids=lambda p: p.stem)
def test_suggestions_contain_what_the_shipped_configs_use(config):
    spec = yaml.safe_load(config.read_text())
    r = inspect_target(config)
    assert r.humanoid
    assert set(spec["support"]["feet"]) <= {f.frame for f in r.feet}
    assert spec["robot"]["end_effector"] in {name for h in r.hands for name in h.frames}
    assert r.end_effector == spec["robot"]["end_effector"]
    assert set(r.locked_joints) == set(spec["robot"].get("locked_joints", []))
    names = {j.name for j in r.joints}
    assert not names & set(r.locked_joints)
    for joint, deg in spec["robot"].get("posture", {}).items():  # the start posture, in degrees
        assert next(j.start for j in r.joints if j.name == joint) == pytest.approx(deg)


def test_tested_humanoids_are_the_ones_in_configs_humanoids():
    used = {
        yaml.safe_load(p.read_text())["robot"].get("example_robot_data")
        for p in (ROOT / "configs" / "humanoids").glob("*.yaml")
    }
    assert set(TESTED_HUMANOIDS) == used - {None}


def test_robots_marks_humanoids_and_not_others(capsys):
    assert main(["robots"]) == 0
    marks = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()}
    for name in ("romeo", "simple_humanoid", "talos_full"):
        assert "humanoid" in marks[name] and "tested" not in marks[name]
    for name in ("ur5", "panda", "a1", "solo12", "anymal_kinova", "pr2"):  # arms, quadrupeds
        assert "humanoid" not in marks[name], marks[name]


# ---------------------------------------------------------------------- errors and speed
@pytest.mark.parametrize(
    ("target", "fragment"),
    [
        ("tallos", "unknown example-robot-data model 'tallos' (did you mean 'talos'"),
        ("nothere/robot.urdf", "nothere/robot.urdf: no such URDF file"),
        ("nothere.yaml", "config file not found"),
    ],
)
def test_bad_targets_exit_2_with_one_line(target, fragment, capsys):
    assert main(["inspect", target]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pmp-pin: error: ") and fragment in err


def test_frame_suggestions_offer_link_frames_not_joints():
    with pytest.raises(pp.ModelError) as info:
        pp.Robot.from_example_robot_data("g1", "left_hand_palm")
    message = str(info.value)
    assert "left_rubber_hand" in message and "pmp-pin inspect" in message
    assert "_joint" not in message  # left_hand_palm_joint is a FIXED_JOINT frame


def test_inspect_and_help_load_no_kernels():
    code = (
        "import sys, io, contextlib\n"
        "from pmp_pin.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main(['inspect', {str(PLANAR)!r}]) == 0\n"
        "    assert main(['inspect', 'configs/paper/fig3.yaml', '--json']) == 0\n"
        "assert 'numba' not in sys.modules and 'pmp_pin.kernels' not in sys.modules\n"
        "import pmp_pin\n"
        "assert 'pmp_pin.kernels' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)
    code = (
        "import sys, contextlib, io\n"
        "from pmp_pin.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['--help']) == 0\n"
        "assert not {'numba', 'pinocchio', 'numpy'} & set(sys.modules), sorted(sys.modules)\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_joint_values_follow_the_units_of_robot_posture():
    """A prismatic joint is in metres, a revolute one in degrees (PX is prismatic, too)."""
    from pmp_pin.model import apply_posture, is_prismatic, joint_value_text

    model = pin.Model()
    a = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide")
    model.addJoint(a, pin.JointModelRZ(), pin.SE3.Identity(), "turn")
    assert [is_prismatic(j) for j in list(model.joints)[1:]] == [True, False]
    q = apply_posture(model, np.zeros(2), {"slide": 0.25, "turn": 30})
    assert q == pytest.approx([0.25, math.radians(30)])
    assert joint_value_text(model.joints[1], 0.25) == "0.2500 m"
    assert joint_value_text(model.joints[2], math.radians(-12.5)) == "-12.5 deg"


def test_the_readme_shows_what_inspect_prints_for_g1(g1_report):
    readme = (ROOT / "README.md").read_text()
    block = readme.split("<!-- inspect:g1 -->", 1)[1].split("```", 2)[1]
    shown = [line for line in block.splitlines() if line.startswith("suggested")]
    assert len(shown) == 2
    printed = g1_report.text().splitlines()
    for line in shown:
        assert line in printed
