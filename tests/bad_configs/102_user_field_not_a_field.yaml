# expect: fields.my_wall.type: 'pmp_pin.robot:Robot' is not a pmp_pin.Field subclass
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
fields:
  my_wall: {type: "pmp_pin.robot:Robot"}
