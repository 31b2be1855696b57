# expect: task.duration: 1e+06 s of motion at integrator.dt = 0.005 s is about 2e+08 integration steps
# also: above the limit of 5e+06
# also: --max-steps N
# A million seconds at 5 ms: 2e8 integration steps.
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
task:
  offset: [0.1, -0.1]
  duration: 1.0e6
