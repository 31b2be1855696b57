# expect: integrator.dt: 0.5 s of motion at integrator.dt = 1e-09 s is about 5.1e+08 integration steps
# also: use a larger integrator.dt
# A nanosecond step: 5e8 steps for a 0.5 s reach.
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
integrator: {dt: 1.0e-9}
