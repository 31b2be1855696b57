"""Add a field of your own: a spherical obstacle the hand must go around.

A field is one class with two methods: ``accumulate`` adds its torque (and, optionally, its
stiffness for the fast integrator) and ``potential`` gives its energy. The composer sums it with the
others; nothing else changes. Run: ``python examples/custom_field.py``.
"""

from pathlib import Path

import numpy as np

import pmp_pin as pp

ROOT = Path(__file__).resolve().parents[1]


class Obstacle(pp.Field):
    """Exponential repulsion of a frame from a ball: ``F = K exp(-(r - R) / D) (p - c) / r``."""

    def __init__(self, robot, center, radius, gain=50.0, length=0.02, frame=None, name="obstacle"):
        self.name = name
        self.frame_id = robot.frame_id(frame or robot.end_effector)
        self.center, self.radius = np.asarray(center, float), radius
        self.gain, self.length = gain, length

    def _geometry(self, state):
        d = state.frame_position(self.frame_id) - self.center
        r = float(np.linalg.norm(d))
        return d, r, self.gain * np.exp(-(r - self.radius) / self.length)

    def accumulate(self, state, t, tau, stiffness=None):
        d, r, magnitude = self._geometry(state)
        jac = state.frame_jacobian(self.frame_id)[:3]  # world-aligned linear rows
        tau += jac.T @ (magnitude * d / r)

    def potential(self, state, t):
        _, _, magnitude = self._geometry(state)
        return self.length * magnitude


robot = pp.Robot.from_urdf(
    ROOT / "urdf" / "planar7.urdf",
    "hand_tip",
    task_axes="yz",
    posture={"ankle": 86, "knee": 15, "hip": -5, "lumbar": -5, "shoulder": -130, "elbow": 110},
)
start = pp.RobotState(robot).p_world_ee
offset = np.array([0.372, -0.215])
ball = start + np.array([0.0, *(0.5 * offset)]) + np.array([0.0, 0.0, 0.03])  # on the way
support = pp.Support.interval(1, -0.05, 0.25)
for extra in ([], [Obstacle(robot, ball, radius=0.04)]):
    fields = [
        pp.FocalField(robot, 1.0, offset=offset),
        pp.RomField(robot),
        pp.ComField(robot, support, frame="pelvis_center"),
        *extra,
    ]
    traj = pp.simulate(pp.Composer(robot, fields, pp.compliance_vector(robot)), 1.0)
    clearance = np.linalg.norm(traj.p_ee - ball[1:], axis=1).min() - 0.04
    m = pp.reach_metrics(traj, pp.joint_ranges(robot))
    label = "with the obstacle field" if extra else "without it          "
    print(
        f"{label}: closest approach to the ball {1000 * clearance:+.1f} mm, "
        f"final error {1000 * m['final_error_m']:.2f} mm"
    )
