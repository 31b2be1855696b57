# expect: integrator.dt: at a relaxation step of 0.001 s (the run's integrator: implicit, dt = 0.005 s)
# also: driven by field 'focal' (its stiffness is not finite); lower that field's gains
# command: run
# A finite but absurd stiffness: K dt overflows in the first relaxation step.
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
  focal: {stiffness: 1.0e308}
