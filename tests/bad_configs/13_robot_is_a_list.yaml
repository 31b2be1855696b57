# expect: robot: must be a mapping of keys, got a list ['../../urdf/planar7.urdf', 'hand_tip']
robot: [../../urdf/planar7.urdf, hand_tip]
task:
  offset: [0.1, -0.1]
  duration: 0.5
