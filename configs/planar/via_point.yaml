# The paper's planar body (configs/paper/fig3.yaml's posture and fields) reaching fig3's target
# through a via point: a sequence of two minimum-jerk segments, each with its own bell (the hand
# stops at the via point), then 8 steps of compliance adaptation on the peak torque of the whole
# motion. The via point is a detour forward and up, over an imaginary edge.
name: planar_via_point
description: "Planar body: fig3's target through a via point (2 segments), 8 adaptation steps"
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
compliance: [1, 1, 1, 1, 1, 1, 1]
adaptation: {steps: 8}
task:
  sequence:
    - {offset: [0.10, 0.15], duration: 0.6}                # [m] up and forward to the via point
    - {offset: [0.27239, -0.365], duration: 0.8, hold: 0.2}  # on to fig3's target, held 0.2 s
