# expect: description.l2[0][0][0][0]: alias *l1 nests values more than 100 levels deep
# Each alias nests the previous value 20 levels deeper: 123 levels once expanded.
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
  l0: &l0 [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]
  l1: &l1 [[[[[[[[[[[[[[[[[[[[*l0]]]]]]]]]]]]]]]]]]]]
  l2: &l2 [[[[[[[[[[[[[[[[[[[[*l1]]]]]]]]]]]]]]]]]]]]
  l3: &l3 [[[[[[[[[[[[[[[[[[[[*l2]]]]]]]]]]]]]]]]]]]]
