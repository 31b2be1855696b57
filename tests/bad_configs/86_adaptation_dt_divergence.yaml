# expect: adaptation.dt: the descent's plans use euler, dt = 0.005 s
# also: use a smaller adaptation.dt
# command: run
# The run's explicit Euler at 0.2 ms is stable; the adaptation's plans at 5 ms are not.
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
integrator: {method: euler, dt: 2.0e-4}
adaptation: {steps: 1, dt: 0.005}
