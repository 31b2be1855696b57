# Morasso (2025), Fig. 3: a 0.43 m reach in 1 s with no load, then 15 steps of compliance adaptation.
# The paper gives neither the start posture nor the direction (its figures are missing from the text):
# ours is a natural standing posture, upright, the arm forward and the hand in front of the chest,
# and a forward-down reach at -45 deg. With Cvec = 1 the CoM stays >= 2 cm inside the foot and Q_peak
# is of the paper's order (paper: 130 Nm), not the "CoM slammed into the toe wall" regime.
name: fig3
description: "Fig. 3: 0.43 m forward-down in 1 s, no load, 15 adaptation steps"
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
support:
  com_interval: [-0.05, 0.25]      # the foot, ankle at the origin (paper section 2.2)
  com_frame: pelvis_center         # F_c acts on the centre of the pelvis (eq. 11)
task:
  offset: [0.30406, -0.30406]      # 0.43 m at -45 deg: forward and down
  duration: 1.0
  load: 0.0
fields:
  focal: {stiffness: 2000.0}       # K_e (not in the paper): tracking lag well under 1 mm
  com: {gain: 400.0, sharpness: 50}
  rom: {gain: 300.0, sharpness: 50}
compliance: [1, 1, 1, 1, 1, 1, 1]
adaptation: {steps: 15}
