"""Dynamic feasibility: ZMP, friction, normal force, effort, and the contact split in wrench cones."""

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT
from test_dynamics import G, planar_gravity_closed_form, static_trajectory

import pmp_pin as pp
from pmp_pin.config import load_config
from pmp_pin.contact import (
    ContactSurface,
    WrenchDistributor,
    cone_faces,
    contact_surface,
    friction_pyramid,
    simplify_polygon,
)
from pmp_pin.dynamics import GroundWrench, torque_profile
from pmp_pin.errors import ConfigError
from pmp_pin.feasibility import Dynamics, dynamics_profile, zmp_on_ground
from pmp_pin.scenario import build_scenario

FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
TALOS = ROOT / "configs" / "humanoids" / "talos_reach.yaml"
SOLE = np.array([[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]])  # [m] 20 x 10 cm
MU = 0.7


def scenario_motion(scenario, q=None, v=None, a=None, n=3):
    """A trajectory of ``n`` samples at ``q`` (default: the start) with velocity and acceleration."""
    robot = scenario.robot
    traj = static_trajectory(robot, robot.q0 if q is None else q, n)
    if v is not None:
        traj.v[:] = v
    if a is not None:
        traj.a[:] = a
    return traj


def plan_dynamics(scenario, traj) -> tuple:
    surfaces = scenario.surfaces if scenario.robot.floating_base else None
    torques = torque_profile(scenario.composer, traj, surfaces=surfaces)
    return torques, dynamics_profile(scenario, torques)


# ---------------------------------------------------------------------------------- the ZMP
@pytest.mark.parametrize("config", [FIG3, TALOS])
def test_static_zmp_is_the_com_ground_projection(config):
    # Standing still, the ground pushes with the weight along the vertical through the CoM.
    scenario = build_scenario(load_config(config, ["variants=null", "adaptation=null"]))
    robot = scenario.robot
    traj = scenario_motion(scenario)
    torques, dyn = plan_dynamics(scenario, traj)
    com = pin.centerOfMass(robot.model, robot.model.createData(), robot.q0)
    axes = list(dyn.support.axes)
    np.testing.assert_allclose(dyn.zmp, np.tile(com[axes], (3, 1)), rtol=0, atol=1e-15)  # 4e-17
    np.testing.assert_allclose(dyn.normal_force, robot.total_mass() * G, rtol=1e-14)  # 3e-16
    assert dyn.metrics()["friction_max_ratio"] < 1e-12
    # the plane's height does not matter without a horizontal force
    moved = zmp_on_ground(torques.ground_wrench, 0.37)[:, axes]
    np.testing.assert_allclose(moved, dyn.zmp, atol=1e-9)


def foot_pendulum(foot_mass, foot_com, length, mass):
    """A point mass on a massless rod about x at the ankle (the origin), on a foot of mass."""
    model = pin.Model()
    model.inertias[0] = pin.Inertia(foot_mass, np.asarray(foot_com), np.zeros((3, 3)))
    jid = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "ankle")
    model.appendBodyToJoint(
        jid, pin.Inertia(mass, np.array([0.0, length, 0.0]), np.zeros((3, 3))), pin.SE3.Identity()
    )
    return model


def test_planar_cop_from_the_ankle_torque_with_the_foot_weight():
    # Closed form: a point mass m at (0, l cos th, l sin th) on a foot of mass m_f whose CoM is at
    # (0, y_f, z_f); the sole plane is z = h. Newton-Euler of the whole: the ground supplies
    # F = m (p'' - g) + m_f (-g), and the moment about x of all of it; the CoP on z = h is
    # y = (M_x + h F_y) / F_z, where M_x = tau_ankle + m_f g y_f.
    m_f, y_f, z_f, length, mass, h = 1.3, 0.1, -0.015, 0.8, 3.0, -0.03
    model = foot_pendulum(m_f, [0.0, y_f, z_f], length, mass)
    model.gravity.linear = np.array([0.0, 0.0, -G])
    data = model.createData()
    ground = GroundWrench(model)
    rng = np.random.default_rng(4)
    for _ in range(10):
        th, dth, ddth = rng.uniform(0.5, 2.5), rng.normal(), rng.normal()
        tau = pin.rnea(model, data, np.array([th]), np.array([dth]), np.array([ddth]))[0]
        p = length * np.array([np.cos(th), np.sin(th)])
        acc = length * ddth * np.array([-np.sin(th), np.cos(th)]) - length * dth**2 * p / length
        f_y = mass * acc[0]
        f_z = mass * (acc[1] + G) + m_f * G
        m_x = mass * (p[0] * (acc[1] + G) - p[1] * acc[0]) + m_f * G * y_f
        cop = (m_x + h * f_y) / f_z
        wrench = ground(data)
        # measured: 7e-15 N, N m; 1e-16 m; 2e-15 N m
        np.testing.assert_allclose(wrench[[1, 2, 3]], [f_y, f_z, m_x], rtol=0, atol=2e-13)
        assert zmp_on_ground(wrench[None], h)[0, 1] == pytest.approx(cop, abs=3e-15)
        # the ankle torque is the moment of everything above the foot about the ankle
        assert tau + m_f * G * y_f == pytest.approx(m_x, abs=5e-14)


def test_fig3_uniform_plan_tips_the_foot_and_the_adapted_one_does_not():
    # The paper body is welded at the ankle; resting on its foot, Cvec = 1 puts the CoP behind the
    # heel (t = 0.27 s) and in front of the toe (0.83 s); the adapted plan keeps it on the foot.
    m = pp.run(load_config(FIG3), progress=False).metrics
    first = m["initial_dynamics"]
    assert first["dynamic_violations"] == ["zmp"] and m["initial"]["limiting"] == "zmp"
    assert first["zmp_min_margin_m"] == pytest.approx(-0.0459, abs=2e-3)
    assert m["dynamically_feasible"] and m["limiting"] is None
    assert m["zmp_min_margin_m"] > 0.02
    assert m["friction_max_ratio"] < 0.1 < first["friction_max_ratio"] < 0.7


# ---------------------------------------------------------------------------------- friction, effort
def test_friction_normal_force_and_effort_metrics_against_hand_computed_values():
    scenario = build_scenario(load_config(FIG3, ["adaptation=null"]))
    robot, model = scenario.robot, scenario.robot.model
    rng = np.random.default_rng(6)
    a = rng.normal(scale=2.0, size=model.nv)
    traj = scenario_motion(scenario, a=a)
    _, dyn = plan_dynamics(scenario, traj)
    m = dyn.metrics()
    # independent: the centroidal momentum's rate, d(h)/dt - m g
    data = model.createData()
    pin.computeCentroidalMomentumTimeVariation(model, data, robot.q0, np.zeros(model.nv), a)
    force = data.dhg.linear - robot.total_mass() * model.gravity.linear
    assert m["normal_force_min_n"] == pytest.approx(force[2], rel=1e-12)
    assert m["friction_max_ratio"] == pytest.approx(
        np.hypot(*force[:2]) / force[2], rel=5e-15, abs=0
    )  # measured: 2e-16
    assert m["friction_max_ratio_feet"] == {"foot": pytest.approx(m["friction_max_ratio"])}
    # effort: the static torques of the closed form over the URDF's 1000 N m
    static = scenario_motion(scenario)
    _, still = plan_dynamics(scenario, static)
    expected = np.abs(planar_gravity_closed_form(robot.q0)) / 1000.0
    sm = still.metrics()
    assert sm["effort_max_ratio"] == pytest.approx(expected.max(), rel=1e-14, abs=0)  # 2e-16
    assert sm["effort_limiting_joint"] == robot.actuated_dof_names[int(np.argmax(expected))]
    # a dof without a limit (0 in the URDF) is skipped
    model.effortLimit[int(np.argmax(expected))] = 0.0
    _, skipped = plan_dynamics(scenario, static)
    assert skipped.metrics()["effort_max_ratio"] == pytest.approx(
        np.sort(expected)[-2], rel=1e-14, abs=0
    )


def test_metrics_name_every_cause_in_order_and_never_hold_nan():
    t = np.linspace(0, 1, 4)
    dyn = Dynamics(
        t=t,
        friction=MU,
        normal_force=np.array([800.0, 700.0, -5.0, 800.0]),
        friction_ratio=np.array([0.1, 0.9, np.nan, 0.1]),
        zmp_margin=np.array([0.01, -0.02, np.nan, 0.01]),
        feet_friction_ratio={"l": np.array([0.1, np.nan, np.nan, 0.2])},
        feet_normal_force={"l": np.array([400.0, np.nan, np.nan, 300.0])},
        contact_feasible=np.array([True, False, False, True]),
        effort_ratio=np.array([[0.5, 1.2], [0.2, 0.1], [0.3, 0.3], [0.1, 0.1]]),
        effort_names=("a", "b"),
    )
    m = dyn.metrics()
    assert m["dynamic_violations"] == ["normal_force", "zmp", "friction", "effort:b"]
    assert not m["dynamically_feasible"]
    assert m["zmp_min_margin_m"] == -0.02 and m["zmp_min_margin_time_s"] == pytest.approx(1 / 3)
    assert m["friction_max_ratio"] == 0.9 and m["friction_max_ratio_feet"] == {"l": 0.2}
    assert m["normal_force_min_n_feet"] == {"l": 300.0}
    assert m["effort_max_ratio"] == 1.2 and m["effort_limiting_joint"] == "b"
    assert m["contact_infeasible_samples"] == 2
    values = [v for v in m.values() if isinstance(v, float)]
    assert all(np.isfinite(values))


def test_friction_is_a_support_key_and_must_be_positive():
    assert build_scenario(load_config(FIG3, ["support.friction=0.4"])).friction == 0.4
    with pytest.raises(ConfigError) as err:
        load_config(FIG3, ["support.friction=0"])
    assert err.value.key == "support.friction"


# ---------------------------------------------------------------------------------- wrench cones
def caron_rectangle_rows(half_x, half_y, mu):
    """The 16 faces of the contact wrench cone of a rectangle (Caron, Pham & Nakamura 2015) with
    the friction pyramid |f_x|, |f_y| <= mu f_z, as rows ``A`` of ``A [f; tau] <= 0``."""
    X, Y = half_x, half_y
    rows = []
    for s in (1, -1):
        rows.append([s, 0, -mu, 0, 0, 0])
        rows.append([0, s, -mu, 0, 0, 0])
        rows.append([0, 0, -Y, s, 0, 0])
        rows.append([0, 0, -X, 0, s, 0])
    for s1 in (1, -1):
        for s2 in (1, -1):
            # tau_z >= -mu (X + Y) f_z + |Y f_x - mu tau_x| + |X f_y - mu tau_y|
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1])
            # tau_z <= mu (X + Y) f_z - |Y f_x + mu tau_x| - |X f_y + mu tau_y|
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1])
    rows = np.array(rows, dtype=float)
    return rows / np.linalg.norm(rows, axis=1)[:, None]


def test_wrench_cone_of_a_rectangle_is_the_closed_form():
    half_x, half_y, mu = 0.1, 0.05, 0.6
    corners = np.array([[half_x, half_y], [-half_x, half_y], [-half_x, -half_y], [half_x, -half_y]])
    box = np.array([[sx * mu, sy * mu, 1.0] for sx in (1, -1) for sy in (1, -1)])
    faces = cone_faces(corners, box)
    expected = caron_rectangle_rows(half_x, half_y, mu)
    assert len(faces) == 16
    for row in expected:
        assert np.max(faces @ row) == pytest.approx(1.0, abs=1e-14)  # measured: 2e-16


def test_the_friction_pyramid_is_inscribed_in_the_coulomb_cone():
    edges = friction_pyramid(MU)
    np.testing.assert_allclose(np.hypot(edges[:, 0], edges[:, 1]) / edges[:, 2], MU)
    faces = cone_faces(SOLE, edges)
    rng = np.random.default_rng(0)
    for _ in range(200):  # a positive mix of corner forces is in the cone and within friction
        p = np.column_stack([SOLE, np.zeros(4)])
        lam = rng.exponential(size=(4, len(edges)))
        f = lam @ edges
        wrench = np.r_[f.sum(axis=0), np.cross(p, f).sum(axis=0)]
        assert np.max(faces @ wrench) <= 1e-9 * np.linalg.norm(wrench)
        assert np.hypot(*wrench[:2]) <= MU * wrench[2]
    # the faces are MU cos(pi/8) away: a force along a face's middle at that ratio is on the boundary
    on_face = np.array(
        [
            MU * np.cos(np.pi / 8) * np.cos(np.pi / 8),
            MU * np.cos(np.pi / 8) * np.sin(np.pi / 8),
            1.0,
        ]
    )
    assert np.max(faces @ np.r_[on_face, 0, 0, 0]) == pytest.approx(0.0, abs=5e-15)  # 1e-16


def test_sole_simplification_keeps_the_corners_and_stays_inside():
    ring = np.array([[0.1, 0.05], [0.0, 0.0501], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]])
    simple = simplify_polygon(ring, 1e-3)
    np.testing.assert_allclose(simple, ring[[0, 2, 3, 4]])
    assert len(simplify_polygon(ring, 1e-5)) == 5


# ---------------------------------------------------------------------------------- the QP split
def two_feet(y=0.1, mu=MU):
    """Two flat 20 x 10 cm soles at (0, +-y, 0), world-aligned, as the distributor sees them."""
    model = pin.Model()
    for name in ("left", "right"):
        model.addFrame(pin.Frame(name, 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))

    class _Robot:
        def frame_id(self, name):
            return model.getFrameId(name)

    surfaces = [contact_surface(_Robot(), f, SOLE, mu) for f in ("left", "right")]
    rotation = np.tile(np.eye(3), (1, 2, 1, 1))
    position = np.array([[[0.0, y, 0.0], [0.0, -y, 0.0]]])
    return surfaces, rotation, position


def weight_at(point, mass=80.0, horizontal=(0.0, 0.0)):
    """The ground wrench holding a mass at ``point`` with an extra horizontal push [N]."""
    force = np.array([horizontal[0], horizontal[1], mass * G])
    return np.r_[force, np.cross(point, force)][None]


def split(surfaces, rotation, position, wrench):
    distributor = WrenchDistributor(surfaces)
    return distributor.distribute(wrench, distributor.geometry(rotation, position))


def balance(solution, position):
    f = solution.wrench_world[0, :, :3]
    tau = solution.wrench_world[0, :, 3:] + np.cross(position[0], f)
    return np.r_[f.sum(axis=0), tau.sum(axis=0)]


def test_symmetric_double_stance_gives_equal_feet():
    surfaces, rot, pos = two_feet()
    for com in ([0.02, 0.0, 0.9], [0.0, 0.0, 0.9], [-0.03, 0.0, 0.9]):
        wrench = weight_at(np.array(com), horizontal=(40.0, 0.0))
        sol = split(surfaces, rot, pos, wrench)
        left, right = sol.wrench_contact[0]
        assert sol.feasible.all()
        assert left[2] == pytest.approx(80 * G / 2, rel=1e-12)
        mirror = np.array([1, -1, 1, -1, 1, -1])  # the feet's wrenches mirror about y = 0
        np.testing.assert_allclose(left, mirror * right, atol=1e-9)
        np.testing.assert_allclose(balance(sol, pos), wrench[0], atol=1e-9)


def test_the_qp_moves_the_load_when_the_closed_form_leaves_a_cone():
    # CoP at y = 0.14, between the left sole's middle (0.1) and edge (0.15): the smallest wrenches
    # would pull on the right foot; the QP puts (nearly) all the load on the left one.
    surfaces, rot, pos = two_feet()
    wrench = weight_at(np.array([0.0, 0.14, 0.9]))
    sol = split(surfaces, rot, pos, wrench)
    left, right = sol.wrench_contact[0]
    assert sol.feasible.all()
    assert 0.0 <= right[2] <= 0.1 * 80 * G and left[2] >= 0.9 * 80 * G
    for i, s in enumerate(surfaces):
        assert s.contains(sol.wrench_contact[0, i], tolerance=1e-6)
    np.testing.assert_allclose(balance(sol, pos), wrench[0], rtol=1e-9, atol=1e-8)


@pytest.mark.parametrize(
    ("wrench", "why"),
    [
        # pushed at the ground: friction alone (at the CoM's height the CoP would leave too)
        (weight_at(np.array([0.0, 0.0, 0.0]), horizontal=(0.8 * 80 * G, 0.0)), "friction"),
        (weight_at(np.array([0.0, 0.2, 0.9])), "CoP outside the soles"),
        (-weight_at(np.array([0.0, 0.0, 0.9])), "pulling on the ground"),
        (weight_at(np.array([0.0, 0.0, 0.9])) + np.array([[0, 0, 0, 0, 0, 120.0]]), "yaw"),
    ],
)
def test_an_infeasible_split_is_detected(wrench, why):
    surfaces, rot, pos = two_feet()
    sol = split(surfaces, rot, pos, wrench)
    assert not sol.feasible.any(), why
    # the torques keep the balancing (cone-violating) split: the base equation still holds
    np.testing.assert_allclose(balance(sol, pos), wrench[0], atol=1e-9)


def test_a_feasible_yaw_torque_is_split():
    surfaces, rot, pos = two_feet()
    wrench = weight_at(np.array([0.0, 0.0, 0.9])) + np.array([[0, 0, 0, 0, 0, 40.0]])
    sol = split(surfaces, rot, pos, wrench)
    assert sol.feasible.all()
    np.testing.assert_allclose(balance(sol, pos), wrench[0], atol=1e-8)


def test_talos_feet_carry_no_internal_ankle_roll_moment_standing_still():
    # The old minimum-norm split gave the two ankle rolls equal and opposite torques; standing
    # still, the QP's feet push straight down under their own CoPs.
    scenario = build_scenario(load_config(TALOS, ["variants=null"]))
    torques, dyn = plan_dynamics(scenario, scenario_motion(scenario))
    assert dyn.metrics()["dynamically_feasible"]
    w = torques.contacts.wrench_contact[0]
    assert np.abs(w[:, :2]).max() < 1e-5 * w[:, 2].sum()  # no horizontal (internal) forces
    assert w[:, 2].sum() == pytest.approx(scenario.robot.total_mass() * G, rel=1e-9)


def test_contact_surfaces_of_the_shipped_robots():
    scenario = build_scenario(load_config(TALOS, ["variants=null"]))
    assert [s.frame for s in scenario.surfaces] == ["left_sole_link", "right_sole_link"]
    for s in scenario.surfaces:
        assert isinstance(s, ContactSurface) and s.friction == 0.7
        assert (len(s.outline), len(s.corners)) == (13, 7)  # docs/method.md: "Talos 13 -> 7"
        # the contact frame's z is the world's up at the start posture
        oMf = pp.RobotState(scenario.robot).frame_placement(s.frame_id)
        np.testing.assert_allclose((oMf * s.foot_M_contact).rotation[:, 2], [0, 0, 1], atol=1e-6)
