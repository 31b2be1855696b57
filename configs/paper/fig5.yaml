# Morasso (2025), Fig. 5: loads of 0, 20 and 40 kg in the hand, 0.43 m in 1 s.
# The start posture and the directions are ours (the paper's figures are missing from its text);
# they are the same in every figure config and kept fixed. With Cvec = 1 the CoM stays >= 2 cm
# inside the foot: the paper's regime, not the "CoM slammed into the toe wall" one.
name: fig5
description: "Fig. 5: 0.43 m at -30 deg in 1 s with 0, 20 and 40 kg in the hand"
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  # A standing posture (ours: the paper gives none), upright, the arm raised forward: the hand
  # starts about 0.2 m above the shoulder and 0.4 m in front of it.
  posture: {ankle: 86, knee: 15, hip: -5, lumbar: -5, shoulder: -130, elbow: 110, wrist: 0}
support:
  com_interval: [-0.05, 0.25]      # the foot, ankle at the origin (paper section 2.2)
  com_frame: pelvis_center         # F_c acts on the centre of the pelvis (eq. 11)
fields:
  focal: {stiffness: 2000.0}       # K_e (not in the paper): tracking lag well under 1 mm
  com: {gain: 400.0, sharpness: 50}
  rom: {gain: 300.0, sharpness: 50}
compliance: [1, 1, 1, 1, 1, 1, 1]
adaptation: {steps: 15}
task:
  offset: [0.37239, -0.215]
  duration: 1.0
  load: 0.0
variants:
  - {name: load0, task: {load: 0.0}}   # [kg] a point mass at the hand tip
  - {name: load20, task: {load: 20.0}}   # [kg] a point mass at the hand tip
  - {name: load40, task: {load: 40.0}}   # [kg] a point mass at the hand tip
