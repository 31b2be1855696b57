"""Plan the paper's reach on the planar body in a few lines, and look at its torques.

Run from the repository root: ``python examples/planar_reach.py``.
"""

from pathlib import Path

import numpy as np

import pmp_pin as pp
from pmp_pin.dynamics import torque_profile

ROOT = Path(__file__).resolve().parents[1]

robot = pp.Robot.from_urdf(
    ROOT / "urdf" / "planar7.urdf",
    "hand_tip",
    task_axes="yz",  # the body moves in the y-z plane
    posture={"ankle": 86, "knee": 15, "hip": -5, "lumbar": -5, "shoulder": -130, "elbow": 110},
)
fields = [
    pp.FocalField(robot, duration=1.0, offset=[0.372, -0.215]),  # 0.43 m forward-down [m]
    pp.RomField(robot),  # joint-range walls, K_rom = 300 N m
    pp.ComField(robot, pp.Support.interval(1, -0.05, 0.25), frame="pelvis_center"),  # the foot
]
composer = pp.Composer(robot, fields, pp.compliance_vector(robot))  # Cvec = 1
trajectory = pp.simulate(composer, duration=1.0)

metrics = pp.reach_metrics(trajectory, pp.joint_ranges(robot))
torques = torque_profile(composer, trajectory)
print(
    f"final error {1000 * metrics['final_error_m']:.3f} mm, "
    f"peak hand speed {metrics['peak_speed_m_s']:.3f} m/s at {metrics['peak_speed_time_s']:.2f} s, "
    f"CoM margin {1000 * metrics['com_min_margin_m']:.0f} mm, "
    f"Q_peak {torques.q_peak:.1f} N m at the {torques.peak_joint}"
)
print("joint angles at the end [deg]:", np.round(np.degrees(trajectory.q[-1]), 1))
