# Torque-aware tuning on a humanoid: the paper's compliance adaptation (eq. 16) on Talos, with one
# compliance per joint group. Joint torques come from RNEA with the ground wrench shared between the
# two soles inside their contact wrench cones (pmp_pin.contact).
name: talos_adapt
description: "Talos, right hand 0.3 m forward in 1 s, Cvec adapted per group (legs, torso, arms)"
robot:
  example_robot_data: talos
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25, arm_left_4_joint: -90}   # as talos_reach
support:
  feet: [left_sole_link, right_sole_link]
task:
  offset: [0.30, 0.0, -0.10]
  duration: 1.0
fields:
  focal: {stiffness: 5000.0}
adaptation:
  steps: 15
  objective: q_peak                      # the paper's (effort: the largest |tau_i| / tau_max,i)
  constraints: [zmp, friction, effort]   # the adapted plan must be dynamically feasible
  groups:
    legs: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint,
           leg_left_6_joint, leg_right_1_joint, leg_right_2_joint, leg_right_3_joint,
           leg_right_4_joint, leg_right_5_joint, leg_right_6_joint]
    torso: [torso_1_joint, torso_2_joint]
    right_arm: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
                arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
    left_arm: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint,
               arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
