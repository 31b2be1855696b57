# The sensitivity of the paper's trends (docs/results.md): the Fig. 3 reach (0.43 m in 1 s, no load,
# 15 adaptation steps) from 9 start postures (shoulder x elbow) in 7 directions, with 3 adaptation
# step sizes: 189 adapted reaches. Run by `python tools/make_results.py --sweeps` (table in
# docs/data/sensitivity.parquet), or on its own: `pmp-pin sweep configs/sweeps/sensitivity.yaml`.
name: sensitivity
description: "Fig. 3 reach: start posture (shoulder, elbow) x direction x adaptation step size"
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
  load: 0.0
sweep:
  grid:
    robot.posture.shoulder: [-130, -100, -70]   # [deg]
    robot.posture.elbow: [60, 85, 110]          # [deg]
    adaptation.step_size: [0.25, 0.5, 1.0]      # [log-compliance]
  targets:                                      # 0.43 m at -90 (down) ... 0 deg (forward)
    disc: {radius: 0.43, angles_deg: [-90, 0]}
    n: [1, 7]
