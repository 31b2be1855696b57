# iCub (example-robot-data). Its foot meshes load turned by 90 deg about z (the Collada files' axes),
# so the sole outline read from the collision geometry would be sideways: the outline is given here
# instead (the iCub sole, ~12.5 x 6 cm, in each sole frame: x forward, origin under the ankle).
name: icub_reach
description: "iCub, both soles held: right-hand reaches forward, sideways, down, and a low one"
robot:
  example_robot_data: icub
  end_effector: r_hand_dh_frame
  # [deg] every joint at least 10 range-wall lengths from its limits, so the relaxation before the
  # Go signal keeps this posture: shoulder pitches off their upper limit (5 deg), shoulder rolls off
  # their lower one (0 deg; example-robot-data: 20), wrists pitched down off their upper one (10 deg;
  # example-robot-data: 0). From example-robot-data's posture the relaxation ran its 2 s without
  # converging, turned the base 13 deg about z and moved the CoM 21 mm back, to 18 mm from the
  # heels: the first acceleration of a forward reach then put the ZMP behind them.
  posture: {l_shoulder_pitch: -15, r_shoulder_pitch: -15, l_shoulder_roll: 35, r_shoulder_roll: 35,
            l_wrist_pitch: -20, r_wrist_pitch: -20}
support:
  feet: [l_sole, r_sole]
  foot_polygon: [[0.08, 0.03], [0.08, -0.03], [-0.045, -0.03], [-0.045, 0.03]]   # [m]
task:
  offset: [0.15, 0.0, 0.0]
  duration: 1.0
fields:
  focal: {stiffness: 5000.0}
variants:
  - {name: forward, task: {offset: [0.15, 0.0, 0.0]}}
  - {name: sideways, task: {offset: [0.0, -0.15, 0.0]}}
  - {name: down, task: {offset: [0.03, 0.0, -0.15]}}
  - {name: low, task: {offset: [0.10, 0.0, -0.25], duration: 1.5}}   # needs knees and trunk
