# The planar body (Morasso 2025, Tables 1-2) reaching forward and down past a box in its path.
# The box lies along the hand's straight path, tilted with it, its lower face 1 cm into the volume
# the hand would sweep: the obstacle field pushes the hand and forearm under it and the reach still
# arrives. The `blocked` variant puts a wall across the path: the repulsion balances the pull (a
# local minimum of the potential) and the run ends reached: false, limiting: obstacle:wall,
# without passing through.
name: planar_obstacle
description: "Planar body: 0.49 m forward-down past a box (and a wall that blocks the reach)"
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 86, knee: 15, hip: -5, lumbar: -5, shoulder: -130, elbow: 110, wrist: 0}
support:
  com_interval: [-0.05, 0.25]
  com_frame: pelvis_center
fields:
  focal: {stiffness: 2000.0}
  obstacles: {distance: 0.05, gain: 400.0}   # [m] activation distance, [N] force at contact
task:
  offset: [0.41, -0.27]        # [m] along y, z: forward and down, a path at -33.5 deg
  duration: 1.0
obstacles:                     # world frame; the body moves in the y-z plane (x = 0)
  # 0.2 m along the path, tilted with it (roll -0.585 rad about x), centred 7 cm above it
  - {name: box, shape: box, size: [0.4, 0.2, 0.1], pose: {xyz: [0.0, 0.585, 1.643], rpy: [-0.585, 0.0, 0.0]}}
variants:
  - {name: past}
  - name: blocked
    obstacles:
      - {name: wall, shape: box, size: [0.4, 0.06, 0.6], pose: {xyz: [0.0, 0.56, 1.55]}}
