# iCub, both soles held: both hands reach at once, each to its own target (task.effectors), while
# the head follows the right hand's moving target (task.gaze: the head frame looks along its -x
# axis). Sole outline as in icub_reach.yaml.
name: icub_bimanual
description: "iCub, both soles held: both hands reach forward to two targets at once, the head following the right hand"
robot:
  example_robot_data: icub
  end_effector: r_hand_dh_frame   # the load (task.load) hangs here
  posture: {l_shoulder_pitch: -15, r_shoulder_pitch: -15}   # [deg] off their upper limit (5 deg)
support:
  feet: [l_sole, r_sole]
  foot_polygon: [[0.08, 0.03], [0.08, -0.03], [-0.045, -0.03], [-0.045, 0.03]]   # [m]
task:
  duration: 1.0
  effectors:
    - {frame: r_hand_dh_frame, offset: [0.10, 0.05, 0.08]}   # [m] forward, inward, up
    - {frame: l_hand_dh_frame, offset: [0.12, -0.05, 0.03]}
  gaze: {frame: head, axis: [-1, 0, 0], target: r_hand_dh_frame}
fields:
  focal: {stiffness: 5000.0}
