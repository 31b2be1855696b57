# expect: integrator.record_dt: recorded every 0.0001 s is about 2e+05 samples, above the limit of 1e+05
# 20 s recorded every 0.1 ms: 2e5 samples (the limit is 1e5).
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
task:
  offset: [0.1, -0.1]
  duration: 20.0
integrator: {method: euler, dt: 1.0e-4, record_dt: 1.0e-4}
