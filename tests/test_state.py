"""The shared kinematic state: frame Jacobians formed from the joint Jacobians, and live views."""

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_q

import pmp_pin as pp
from pmp_pin.state import support_columns

WORLD = pin.LOCAL_WORLD_ALIGNED


@pytest.mark.parametrize("with_com", [True, False])
@pytest.mark.parametrize("name", ["planar", "humanoid", "talos"])
def test_every_frame_jacobian_matches_pinocchio(name, with_com, request):
    robot = request.getfixturevalue(name)
    model, data = robot.model, robot.model.createData()
    state = pp.RobotState(robot, with_com=with_com)
    assert state._one_pass == with_com  # Pinocchio's CoM pass fills data.J: one pass, not two
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = random_q(robot, rng)
        state.update(q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for fid in range(model.nframes):
            expected = pin.getFrameJacobian(model, data, fid, WORLD)
            np.testing.assert_allclose(state.frame_jacobian(fid), expected, atol=1e-12)
            # Outside the supporting joints' columns the Jacobian is exactly zero.
            outside = np.setdiff1d(np.arange(model.nv), support_columns(model, fid))
            assert np.all(expected[:, outside] == 0.0)
        if with_com:
            np.testing.assert_allclose(state.view_com(), pin.centerOfMass(model, data, q))
            pin.jacobianCenterOfMass(model, data, q)
            np.testing.assert_allclose(state.view_com_jacobian(), data.Jcom, atol=1e-12)


def test_frame_jacobian_is_the_derivative_of_the_frame_position(talos):
    state = pp.RobotState(talos)
    rng = np.random.default_rng(5)
    q = random_q(talos, rng)
    fid = talos.ee_frame_id
    jac = state.update(q).frame_jacobian(fid)[:3].copy()
    p0 = state.frame_position(fid)
    eps = 1e-7
    for i in range(talos.nv):
        dq = np.zeros(talos.nv)
        dq[i] = eps
        p1 = state.update(pin.integrate(talos.model, q, dq)).frame_position(fid)
        # forward differences: measured 3.5e-8 m (h |p''| / 2)
        np.testing.assert_allclose((p1 - p0) / eps, jac[:, i], rtol=0, atol=1e-6)


def test_views_are_live_and_reads_are_copies(talos):
    state = pp.RobotState(talos)
    view = state.frame(talos.ee_frame_id)
    com_view = state.view_com()
    copy = state.frame_position(talos.ee_frame_id)
    q = random_q(talos, np.random.default_rng(7))
    state.update(q)
    data = talos.model.createData()
    pin.framesForwardKinematics(talos.model, data, q)
    np.testing.assert_allclose(view.translation, data.oMf[talos.ee_frame_id].translation)
    np.testing.assert_allclose(view.rotation, data.oMf[talos.ee_frame_id].rotation)
    np.testing.assert_allclose(com_view, pin.centerOfMass(talos.model, data, q), atol=1e-12)
    assert not np.allclose(copy, view.translation)  # the copy kept the old position


def test_a_copied_state_has_views_of_its_own_data(talos):
    import copy

    state = pp.RobotState(talos)
    state.frame(talos.ee_frame_id)
    twin = copy.deepcopy(state)
    q = random_q(talos, np.random.default_rng(11))
    twin.update(q)
    fresh = pp.RobotState(talos).update(q)
    np.testing.assert_allclose(twin.frame(talos.ee_frame_id).translation, fresh.p_world_ee)
    np.testing.assert_allclose(twin.view_com(), fresh.com)
    assert not np.allclose(state.p_world_ee, fresh.p_world_ee)  # the original did not move


ONE_JOINT_URDF = """<robot name="one">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 0.25"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="50" velocity="3"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/>
    <origin xyz="0 0 0.5"/></joint>
</robot>
"""


def test_a_one_joint_robot_has_matrix_views(tmp_path):
    # eigenpy gives a (6, 1) data.J as a vector; the state keeps (6, nv) live views of it.
    path = tmp_path / "one.urdf"
    path.write_text(ONE_JOINT_URDF)
    robot = pp.Robot.from_urdf(path, "tip", task_axes="yz")
    state = pp.RobotState(robot)
    tip = robot.frame_id("tip")
    for angle in (0.3, -1.1):
        state.update(np.array([angle]))
        # The tip at 0.5 m from the axis moves along (0, -0.5 cos, -0.5 sin) per radian.
        expected = [0.0, -0.5 * np.cos(angle), -0.5 * np.sin(angle)]
        np.testing.assert_allclose(state.frame_jacobian(tip)[:3, 0], expected, atol=1e-12)
        # Pinocchio's CoM leaves out the root link, fixed to the world: the arm's 0.25 m alone.
        com_rate = 0.25 * np.array([0.0, -np.cos(angle), -np.sin(angle)])
        np.testing.assert_allclose(state.view_com_jacobian()[:, 0], com_rate, atol=1e-12)
