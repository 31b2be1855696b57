"""Loading robots: URDF, example-robot-data, floating base, locked joints, postures, errors."""

import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import JOINTS, PLANAR_URDF, STANDING

import pmp_pin as pp


def test_planar_robot_is_fixed_base_with_its_start_posture(planar):
    assert not planar.floating_base
    assert planar.actuated_joint_names == JOINTS
    assert planar.task_axes == (1, 2)
    np.testing.assert_allclose(np.degrees(planar.q0), [STANDING[j] for j in JOINTS])
    np.testing.assert_array_equal(planar.actuated_v_idx, np.arange(7))
    assert planar.base_v_idx.size == 0


def test_floating_base_is_detected_by_joint_type(humanoid, talos):
    for robot in (humanoid, talos):
        assert robot.floating_base
        np.testing.assert_array_equal(robot.base_v_idx, np.arange(6))
        assert robot.model.nq == robot.model.nv + 1
        assert robot.n_actuated == robot.nv - 6


def test_floating_base_can_be_added_to_a_urdf():
    robot = pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", floating_base=True, task_axes="yz")
    assert robot.floating_base and robot.nq == 14 and robot.nv == 13


def test_example_robot_data_reference_posture_is_half_sitting(talos):
    model = pin.buildModelFromUrdf(str(talos.source.urdf), pin.JointModelFreeFlyer())
    srdf = talos.source.urdf.parent.parent / "srdf" / "talos.srdf"
    pin.loadReferenceConfigurations(model, str(srdf), False)
    half = model.referenceConfigurations["half_sitting"]
    jid = talos.joint_id("leg_left_4_joint")
    assert talos.q0[talos.model.joints[jid].idx_q] == pytest.approx(
        half[model.joints[model.getJointId("leg_left_4_joint")].idx_q]
    )
    assert talos.q0[2] == pytest.approx(half[2])


def test_locked_joints_are_removed_at_the_start_posture():
    robot = pp.Robot.from_urdf(
        PLANAR_URDF, "hand_tip", task_axes="yz", posture={"wrist": 20.0}, locked_joints=["wrist"]
    )
    assert robot.nv == 6 and "wrist" not in robot.actuated_joint_names
    state = pp.RobotState(robot)
    full = pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", task_axes="yz", posture={"wrist": 20.0})
    np.testing.assert_allclose(state.p_world_ee, pp.RobotState(full).p_world_ee, atol=1e-12)
    assert robot.total_mass() == pytest.approx(75.5)


def test_posture_in_degrees_on_top_of_the_reference():
    robot = pp.Robot.from_urdf(PLANAR_URDF, "hand_tip", posture={"knee": 30.0})
    assert robot.q0[1] == pytest.approx(math.radians(30.0))
    assert robot.q0[0] == 0.0  # neutral elsewhere


def test_load_is_a_point_mass_at_the_end_effector(planar):
    loaded = planar.with_load(20.0)
    assert loaded.total_mass() == pytest.approx(95.5)
    assert planar.total_mass() == pytest.approx(75.5)  # the original is untouched
    com_loaded = pp.RobotState(loaded).com
    com, hand = pp.RobotState(planar).com, pp.RobotState(planar).p_world_ee
    np.testing.assert_allclose(com_loaded, (75.5 * com + 20.0 * hand) / 95.5, atol=1e-12)
    assert loaded.with_load(0.0).total_mass() == pytest.approx(75.5)
    assert loaded.with_load(40.0).total_mass() == pytest.approx(115.5)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"end_effector": "hand_top"}, "unknown frame 'hand_top' (did you mean 'hand_tip'"),
        ({"end_effector": "hand_tip", "posture": {"elbw": 10}}, "unknown posture joint 'elbw'"),
        ({"end_effector": "hand_tip", "locked_joints": ["wirst"]}, "did you mean 'wrist'"),
        ({"end_effector": "hand_tip", "task_axes": "yw"}, "unknown task axis 'w'"),
    ],
)
def test_errors_name_the_frame_or_joint_and_suggest(kwargs, fragment):
    with pytest.raises(pp.ModelError) as err:
        pp.Robot.from_urdf(PLANAR_URDF, **kwargs)
    assert fragment in str(err.value)


def test_unknown_example_robot_data_model_suggests():
    with pytest.raises(pp.ModelError, match="did you mean 'talos'"):
        pp.Robot.from_example_robot_data("tallos", "x")


def test_missing_and_malformed_urdf(tmp_path):
    with pytest.raises(pp.ModelError, match="URDF file not found"):
        pp.Robot.from_urdf(tmp_path / "nope.urdf", "x")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(pp.ModelError, match="malformed URDF"):
        pp.Robot.from_urdf(bad, "a")


def test_joint_with_empty_range_must_be_locked():
    model = pin.buildModelFromUrdf(str(PLANAR_URDF))
    model.upperPositionLimit[2] = model.lowerPositionLimit[2]  # the hip cannot move
    robot = pp.Robot.from_model(model, "hand_tip")
    with pytest.raises(pp.ModelError, match=r"'hip' has an empty range.*locked_joints"):
        pp.joint_ranges(robot)
    locked = pp.Robot.from_model(model, "hand_tip", locked_joints=["hip"])
    assert "hip" not in pp.joint_ranges(locked).names


def test_talos_grippers_sit_at_a_limit_in_half_sitting():
    robot = pp.Robot.from_example_robot_data("talos", "gripper_right_base_link")
    ranges = pp.joint_ranges(robot)
    margins = dict(zip(ranges.names, ranges.margins(robot.q0), strict=True))
    assert margins["gripper_left_joint"] == 0.0 and margins["gripper_right_joint"] == 0.0


def test_geometry_is_built_for_the_reduced_model(talos):
    visual = talos.geometry("visual")
    assert visual.ngeoms > 10
    assert max(g.parentJoint for g in visual.geometryObjects) < talos.model.njoints
