"""The compliance vector (pmp_pin/compliance.py): sequences, mappings, multi-dof joints, the base."""

import numpy as np
import pinocchio as pin
import pytest

import pmp_pin as pp
from pmp_pin.errors import ModelError


def v_slice(robot, name):
    """The velocity indices of a joint, from the model (no assumption on the order)."""
    joint = robot.model.joints[robot.model.getJointId(name)]
    return np.arange(joint.idx_v, joint.idx_v + joint.nv)


@pytest.fixture(scope="module")
def ball_arm():
    """A fixed-base arm: a revolute hip, a spherical shoulder (3 dofs, nq = 4), a revolute elbow."""
    model = pin.Model()
    parent = 0
    for name, joint in (
        ("hip", pin.JointModelRX()),
        ("shoulder", pin.JointModelSpherical()),
        ("elbow", pin.JointModelRY()),
    ):
        parent = model.addJoint(parent, joint, pin.SE3(np.eye(3), np.array([0, 0, 0.3])), name)
        model.appendBodyToJoint(parent, pin.Inertia.FromSphere(1.0, 0.05), pin.SE3.Identity())
    tip = pin.SE3(np.eye(3), np.array([0, 0, 0.3]))
    model.addFrame(pin.Frame("tip", parent, 0, tip, pin.FrameType.OP_FRAME))
    return pp.Robot.from_model(model, "tip")


def test_a_mapping_sets_the_named_joints_and_defaults_the_others(planar):
    c = pp.compliance_vector(planar, {"elbow": 2.5, "knee": 0.0}, default=0.5)
    expected = np.full(planar.nv, 0.5)
    expected[v_slice(planar, "elbow")] = 2.5
    expected[v_slice(planar, "knee")] = 0.0
    np.testing.assert_array_equal(c, expected)
    # the same as the sequence in the model's order of the actuated dofs
    by_dof = dict(zip(planar.actuated_dof_names, c[planar.actuated_v_idx], strict=True))
    assert by_dof["elbow"] == 2.5 and by_dof["knee"] == 0.0 and by_dof["wrist"] == 0.5
    np.testing.assert_array_equal(pp.compliance_vector(planar, list(by_dof.values())), c)
    np.testing.assert_array_equal(pp.compliance_vector(planar, {}, default=2.0), 2.0)


def test_a_mapping_fills_every_dof_of_a_multi_dof_joint(ball_arm):
    assert ball_arm.actuated_dof_names == (
        "hip",
        "shoulder[0]",
        "shoulder[1]",
        "shoulder[2]",
        "elbow",
    )
    c = pp.compliance_vector(ball_arm, {"shoulder": 3.0}, default=0.5)
    expected = np.full(ball_arm.nv, 0.5)
    expected[v_slice(ball_arm, "shoulder")] = 3.0
    np.testing.assert_array_equal(c, expected)
    assert c.shape == (ball_arm.nv,) != (ball_arm.nq,)
    with pytest.raises(ModelError, match=r"needs 5 values .*shoulder\[0\].*got 3"):
        pp.compliance_vector(ball_arm, [1.0, 2.0, 3.0])


def test_a_floating_base_keeps_its_own_rows(humanoid):
    c = pp.compliance_vector(humanoid, {"rarm_elbow_joint": 4.0}, base=[1, 2, 3, 4, 5, 6])
    np.testing.assert_array_equal(c[humanoid.base_v_idx], [1, 2, 3, 4, 5, 6])
    np.testing.assert_array_equal(c[v_slice(humanoid, "rarm_elbow_joint")], 4.0)
    others = np.setdiff1d(humanoid.actuated_v_idx, v_slice(humanoid, "rarm_elbow_joint"))
    np.testing.assert_array_equal(c[others], 1.0)
    np.testing.assert_array_equal(pp.compliance_vector(humanoid, base=0.25)[:6], 0.25)
    # the root joint is not an actuated joint a mapping can name
    with pytest.raises(ModelError, match="unknown actuated joint 'root_joint'"):
        pp.compliance_vector(humanoid, {"root_joint": 1.0})


def test_mapping_errors_name_the_joint(planar):
    with pytest.raises(
        ModelError, match=r"unknown actuated joint 'elbw' \(did you mean 'elbow'\?\)"
    ):
        pp.compliance_vector(planar, {"elbw": 1.0})
    with pytest.raises(ModelError, match="finite and >= 0"):
        pp.compliance_vector(planar, {"elbow": -1.0})
    with pytest.raises(ModelError, match="at least one actuated joint needs a positive"):
        pp.compliance_vector(planar, {}, default=0.0)
    # one named joint is enough
    c = pp.compliance_vector(planar, {"wrist": 1e-3}, default=0.0)
    assert np.count_nonzero(c) == 1 and c[v_slice(planar, "wrist")] == 1e-3
