# expect: adaptation.steps: 1000 steps over 7 groups are about 9001 plans of 1e+04 integration steps
# also: use fewer adaptation.steps
# 1000 adaptation steps of ~9 plans of 1e4 explicit steps each: ~9e7 steps.
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
task:
  offset: [0.1, -0.1]
  duration: 1.0
integrator: {method: euler, dt: 1.0e-4}
adaptation: {steps: 1000}
