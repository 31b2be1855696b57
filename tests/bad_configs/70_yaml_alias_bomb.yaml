# expect: description.a4[1]: the document holds more than 20000 values once its aliases are expanded
# Nine levels of nine aliases: 9^9 (387 million) values once expanded.
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
task:
  offset: [0.1, -0.1]
  duration: 0.5
description:
  a0: &a0 [x, x, x, x, x, x, x, x, x]
  a1: &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
  a2: &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
  a3: &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
  a4: &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
  a5: &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
  a6: &a6 [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]
  a7: &a7 [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]
  a8: &a8 [*a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7]
