# A workspace map of the paper's planar body from the Fig. 3 start posture: 1000 targets on a
# 40 x 25 grid of offsets from the start hand position (0.6 m forward-backward, 0.7 m up-down),
# 1 s reaches, uniform Cvec, no adaptation. `pmp-pin sweep configs/sweeps/workspace.yaml`.
name: workspace
description: "Planar body, Fig. 3 posture: which targets it reaches, at what Q_peak, how balanced"
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 86, knee: 15, hip: -5, lumbar: -5, shoulder: -130, elbow: 110, wrist: 0}
support:
  com_interval: [-0.05, 0.25]      # the foot, ankle at the origin
  com_frame: pelvis_center
fields:
  focal: {stiffness: 2000.0}
  com: {gain: 400.0, sharpness: 50}
  rom: {gain: 300.0, sharpness: 50}
task:
  offset: [0.37239, -0.215]       # replaced by each target of the sweep
  duration: 1.0
sweep:
  targets: {box: [[-0.1, -0.4], [0.5, 0.3]], n: [40, 25]}   # [m] along y (forward), z (up)
