# 200 adapted reaches of the paper's planar body from the Fig. 3 start posture: targets on 5 rings
# (0.2 to 0.43 m) x 40 directions from straight down (-90 deg) to 30 deg above forward, each with
# the paper's 15 steps of compliance adaptation. `pmp-pin sweep configs/sweeps/adapted.yaml`.
name: adapted
description: "Planar body, Fig. 3 posture: 200 targets, each with 15 adaptation steps"
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 86, knee: 15, hip: -5, lumbar: -5, shoulder: -130, elbow: 110, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
  com_frame: pelvis_center
fields:
  focal: {stiffness: 2000.0}
  com: {gain: 400.0, sharpness: 50}
  rom: {gain: 300.0, sharpness: 50}
compliance: [1, 1, 1, 1, 1, 1, 1]
adaptation: {steps: 15}
task:
  offset: [0.37239, -0.215]
  duration: 1.0
sweep:
  targets:
    disc: {radius: 0.43, inner_radius: 0.2, angles_deg: [-90, 30]}   # from the forward axis, up +
    n: [5, 40]                                                        # radii x directions
