# expect: integrator.dt: integration diverged while relaxing the start posture (the run's integrator: rk4, dt = 0.005 s)
# also: use a smaller integrator.dt (e.g. 0.0005 s) or integrator.method: implicit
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
  duration: 0.5
integrator: {method: rk4, dt: 0.005}
