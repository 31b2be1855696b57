# expect: robot.urdf: mesh_parent_escape.urdf: link 'arm': visual mesh '../../secret/notes.obj':
# also: tests/secret/notes.obj is outside the URDF's package tree
robot:
  urdf: urdf/mesh_parent_escape.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
