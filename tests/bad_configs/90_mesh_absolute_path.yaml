# expect: robot.urdf: mesh_absolute.urdf: link 'arm': visual mesh '/etc/passwd': /etc/passwd is outside the URDF's package tree
# also: list its folder in robot.allow_mesh_paths to read it
robot:
  urdf: urdf/mesh_absolute.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
