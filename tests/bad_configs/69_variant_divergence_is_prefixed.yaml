# expect: variants[1].integrator.dt: integration diverged
# run names the failing variant's key as its schema errors do
# command: run
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
task:
  offset: [0.1, -0.1]
  duration: 0.3
variants:
  - {name: implicit}
  - {name: euler, integrator: {method: euler, dt: 0.005}}
