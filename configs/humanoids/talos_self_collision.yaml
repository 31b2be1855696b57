# Talos (example-robot-data), both soles held: the right hand reaches across the body to the left
# hip. The moving target's straight path runs through the pelvis and the left hip: without the
# self-collision field (variant `off`, which only measures) the hand passes through the left hip
# link, a demonstration kept on purpose (tests/test_humanoids.py DEMONSTRATIONS, docs/collision.md);
# with it (`on`) the fingers go round the thigh at a positive distance and the hand arrives.
name: talos_self_collision
description: "Talos: right hand across the body to the left hip, self-collision field on and off"
robot:
  example_robot_data: talos            # its SRDF's disabled pairs are skipped
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25}   # [deg] arms off their limits
support:
  feet: [left_sole_link, right_sole_link]
  # [m] the CoM walls a third of the soles' 0.21 m width inside them (auto: a fifth). The hand
  # drags the body to the left: at auto the CoM ended on its wall beyond the left foot's centre,
  # which then carried 70 % of the weight with its CoP 8 mm inside its outer edge (28 mm here),
  # and executed in MuJoCo the feet rolled (6.9 deg; at 3 s it fell).
  margin: 0.07
task:
  target: [0.10, 0.12, 0.88]           # [m] world: in front of the left hip joint, at the pelvis
  # [s] 0.70 m across the body: in 1.5 s (0.88 m/s at the bell's peak) the hand dragged the CoM
  # sideways at 0.16 m/s into its left wall, whose braking pitched the pelvis and put the ZMP 67 mm
  # past the toes at 0.33 s (before any contact, in both variants), and the thigh's contact turned
  # the wrist at 31 rad/s^2
  duration: 2.5
fields:
  focal: {stiffness: 5000.0}
  self_collision: {distance: 0.05, gain: 400.0}   # [m] activation distance, [N] force at contact
variants:
  - {name: "on"}
  - {name: "off", fields: {self_collision: {enabled: false}}}
