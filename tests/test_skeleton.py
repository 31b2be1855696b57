"""One stick figure for the figures and the scene; one minimum-jerk bell; joint units in one place."""

import math
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import pmp_pin as pp
from pmp_pin.model import joint_config_series
from pmp_pin.moving_target import PEAK_SPEED_FACTOR, MovingTarget, minimum_jerk_speed
from pmp_pin.skeleton import Skeleton, bones
from pmp_pin.viewer.skeleton import skeleton_geometry


def test_the_figures_segments_and_the_scenes_cylinders_are_the_same_bones():
    robot = pp.Robot.planar7(posture={"elbow": 60})
    skel = Skeleton(robot, SimpleNamespace(feet=[]))
    q = robot.q0
    segments = skel.segments(q)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    # fixed base: a bone from the world origin to the root joint, one per joint, then the hand
    assert len(segments) == robot.model.njoints - 1 + 1
    for (a, b), bone in zip(segments, skel.bones, strict=True):
        assert np.array_equal(a, data.oMi[bone.parent].translation)
        end = data.oMi[bone.joint] if bone.joint is not None else data.oMf[bone.frame]
        assert np.array_equal(b, end.translation)
        # the scene's cylinder of the same bone: as long as the segment drawn in the figure
        assert np.linalg.norm(bone.offset(robot.model)) == pytest.approx(np.linalg.norm(b - a))
    geom = skeleton_geometry(robot.model, robot.ee_frame_id)
    cylinders = [o for o in geom.geometryObjects if o.name.endswith("_link")]
    scene_bones = bones(robot.model, [robot.ee_frame_id])  # the scene draws no world bone
    lengths = [np.linalg.norm(b.offset(robot.model)) for b in scene_bones]
    assert len(cylinders) == sum(length >= 1e-6 for length in lengths)
    assert [o.geometry.halfLength * 2 for o in cylinders] == pytest.approx(
        [length for length in lengths if length >= 1e-6]
    )


def test_the_minimum_jerk_bell_is_the_moving_targets_speed():
    target = MovingTarget(start=np.zeros(2), goal=np.array([0.3, -0.4]), t0=0.0, duration=1.2)
    t = np.linspace(-0.1, 1.3, 141)
    expected = [np.linalg.norm(target.velocity(float(s))) for s in t]
    speed = minimum_jerk_speed(t, 0.5, 1.2)
    np.testing.assert_allclose(speed, expected, rtol=1e-12, atol=1e-15)
    assert minimum_jerk_speed(np.array([0.6]), 0.5, 1.2)[0] == pytest.approx(
        PEAK_SPEED_FACTOR * 0.5 / 1.2, rel=1e-14
    )
    assert speed[0] == 0.0 and speed[-1] == 0.0  # before the Go signal and after T


def test_joint_series_are_in_the_units_a_config_uses():
    model = pin.Model()
    slide = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slide")
    turn = model.addJoint(slide, pin.JointModelRZ(), pin.SE3.Identity(), "turn")
    spin = model.addJoint(turn, pin.JointModelRUBZ(), pin.SE3.Identity(), "spin")
    ball = model.addJoint(spin, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    angles = np.radians([170.0, 179.0, -179.0, -170.0])  # the continuous joint crosses pi
    qs = np.zeros((4, model.nq))
    qs[:, 0] = [0.1, 0.2, 0.3, 0.4]
    qs[:, 1] = angles
    qs[:, 2], qs[:, 3] = np.cos(angles), np.sin(angles)
    unit, values = joint_config_series(model.joints[slide], qs)
    assert unit == "m" and values == pytest.approx([0.1, 0.2, 0.3, 0.4])
    unit, values = joint_config_series(model.joints[turn], qs)
    assert unit == "deg" and values == pytest.approx([170.0, 179.0, -179.0, -170.0])
    unit, values = joint_config_series(model.joints[spin], qs)
    assert unit == "deg" and values == pytest.approx([170.0, 179.0, 181.0, 190.0])  # unwrapped
    assert joint_config_series(model.joints[ball], qs) is None
    assert math.isfinite(values.sum())
