"""The Fig. 3 reach (configs/paper/fig3.yaml, no adaptation) as a plain numpy + Pinocchio script.

Explicit Euler at 0.1 ms (the paper's method) with the same fields and constants: focal attractor
K_e = 2000 N/m on a minimum-jerk target, range-of-motion walls (K_rom = 300 N m, k = 50) and the
CoM walls of the foot [-0.05, 0.25] m acting at pelvis_center (K_com = 400 N, k = 50), C = 1. As
pmp-pin does, the start posture is first relaxed with the target held at the hand (until every
joint moves slower than 0.01 rad/s, at most 2 s of flow); then the 1 s reach, the joint torques by
RNEA and Q_peak. No files written: the cold-start reference of ``benchmarks/run_benchmarks.py``
(``python benchmarks/plain_reach.py``, timed as a fresh process).
"""

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

URDF = Path(__file__).resolve().parents[1] / "urdf" / "planar7.urdf"
POSTURE_DEG = [86, 15, -5, -5, -130, 110, 0]  # ankle knee hip lumbar shoulder elbow wrist
OFFSET = np.array([0.37239, -0.215])  # [m] on world y, z
T, DT, K_E, K_ROM, K_COM, SHARP = 1.0, 1e-4, 2000.0, 300.0, 400.0, 50.0
Y_MIN, Y_MAX = -0.05, 0.25  # [m] the foot
RELAX_TIME, RELAX_SPEED = 2.0, 0.01  # [s], [rad/s]
WORLD = pin.LOCAL_WORLD_ALIGNED


def main() -> int:
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    hand, pelvis = model.getFrameId("hand_tip"), model.getFrameId("pelvis_center")
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    mid, d_rom, d_com = (lower + upper) / 2, (upper - lower) / SHARP, (Y_MAX - Y_MIN) / SHARP

    def torque(q, p_mt):  # the three fields' torques [N m]
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        com_y = pin.centerOfMass(model, data, q, False)[1]
        j_hand = pin.getFrameJacobian(model, data, hand, WORLD)[1:3]
        tau = j_hand.T @ (K_E * (p_mt - data.oMf[hand].translation[1:]))
        a = (q - mid) / d_rom
        tau -= K_ROM * np.exp(-SHARP / 2) * (np.exp(a) - np.exp(-a))
        f_com = -K_COM * (np.exp((com_y - Y_MAX) / d_com) - np.exp((Y_MIN - com_y) / d_com))
        return tau + pin.getFrameJacobian(model, data, pelvis, WORLD)[1] * f_com

    q = np.radians(POSTURE_DEG).astype(float)
    pin.framesForwardKinematics(model, data, q)
    p0 = data.oMf[hand].translation[1:].copy()
    for _ in range(round(RELAX_TIME / DT)):  # relax, the target held where the hand started
        q_dot = torque(q, p0)  # C = 1
        if np.abs(q_dot).max() < RELAX_SPEED:
            break
        q = q + DT * q_dot
    steps = round(T / DT)
    qs = np.empty((steps + 1, model.nq))
    qs[0] = q
    for n in range(steps):
        s = n * DT / T
        q = q + DT * torque(q, p0 + OFFSET * s**3 * (10 - 15 * s + 6 * s * s))  # minimum jerk
        qs[n + 1] = q
    dq = np.diff(qs, axis=0) / DT
    ddq = np.diff(dq, axis=0) / DT
    q_peak = max(
        np.abs(pin.rnea(model, data, qs[n + 1], (dq[n] + dq[n + 1]) / 2, ddq[n])).max()
        for n in range(steps - 1)
    )
    pin.framesForwardKinematics(model, data, q)
    error = np.linalg.norm(p0 + OFFSET - data.oMf[hand].translation[1:])
    print(f"final error {1000 * error:.3f} mm, Q_peak {q_peak:.1f} N m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
