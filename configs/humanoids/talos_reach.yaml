# Talos (example-robot-data) standing on both feet: right-hand reaches with the paper's composer.
# Nothing here is Talos-specific in the code: change the names below to point it at another humanoid.
name: talos_reach
description: "Talos, both soles held: right-hand reaches forward, sideways, down, and a low one"
robot:
  example_robot_data: talos            # free-flyer root, SRDF posture half_sitting
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  # [deg] arms off their limits; the free left arm holds its forearm forward (elbow 90 deg): hanging
  # out straight, its weight alone takes 0.66 of the shoulder roll's 22 N m, and the trunk's lean in
  # `down` and `low` took it past the limit (docs/method.md, Room for the centre of pressure)
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25, arm_left_4_joint: -90}
support:
  feet: [left_sole_link, right_sole_link]   # held by foot anchors; polygon from the soles' meshes
  # margin unset: auto, the CoM walls 20 % of the soles' width inside them (room for the CoP)
task:
  offset: [0.30, 0.0, 0.0]
  duration: 1.0
fields:
  focal: {stiffness: 5000.0}           # [N/m] stiffer than the planar body's 2000: longer chains
variants:
  - {name: forward, task: {offset: [0.30, 0.0, 0.0]}}
  - {name: sideways, task: {offset: [0.0, -0.30, 0.0]}}
  - {name: down, task: {offset: [0.05, 0.0, -0.30]}}
  - {name: low, task: {offset: [0.25, 0.05, -0.55], duration: 1.5}}   # needs knees and trunk
