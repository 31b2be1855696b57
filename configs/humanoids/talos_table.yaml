# Talos (example-robot-data) standing in front of a table: the right hand starts below the table
# top, beside the front edge, and goes to a point above the table. Its straight path would cut
# through the edge: the obstacle field lifts the hand over it.
#
# Contact costs a first-order plan torque (docs/collision.md): the fingertips' force acts away from
# the hand frame the focal field holds, so it drives the null space (the wrist turns the fingers
# off the table, the trunk and pelvis follow) at q_dot = C tau, and every change of that force is
# an acceleration: its onset, the witness points switching between the fingertip hulls' vertices
# and edges along the table's edge, its release. In 2 s, with the config's uniform compliance, the
# pelvis took 5 m/s^2 as the first fingertip engaged (at 1.8 N): ZMP 353 mm outside the soles,
# leg_right_5_joint at 1.21 of its effort limit. A slower reach and the adaptation with the dynamic
# constraints (which stiffens the trunk) make the plan feasible; neither alone does (3 s: ZMP
# -177 mm, 4 s: -94 mm; adapted in 2 s: -36 mm).
name: talos_table
description: "Talos, both soles held: right hand over a table edge to a point above the table"
robot:
  example_robot_data: talos
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25}   # [deg] arms off their limits
support:
  feet: [left_sole_link, right_sole_link]
task:
  # [m] world frame; the gripper frame is 0.15 m above its fingertips: this holds them 4 cm above
  # the table top (z = 0.76 m)
  target: [0.45, -0.40, 0.95]
  duration: 3.0                        # [s] 0.44 m (was 2 s)
fields:
  focal: {stiffness: 5000.0}
  obstacles: {distance: 0.05, gain: 400.0}   # [m] activation distance, [N] force at contact
obstacles:
  - {name: table, shape: box, size: [0.60, 1.00, 0.04], pose: {xyz: [0.60, -0.20, 0.74]}}
adaptation:                            # as talos_adapt.yaml: the plan must be dynamically feasible
  steps: 15
  constraints: [zmp, friction, effort]
  groups:
    legs: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint,
           leg_left_6_joint, leg_right_1_joint, leg_right_2_joint, leg_right_3_joint,
           leg_right_4_joint, leg_right_5_joint, leg_right_6_joint]
    torso: [torso_1_joint, torso_2_joint]
    right_arm: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
                arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
    left_arm: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint,
               arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
