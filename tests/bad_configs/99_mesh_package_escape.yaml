# expect: robot.urdf: mesh_package_escape.urdf: link 'arm': visual mesh 'package://bad_configs/../../README.md':
# also: README.md is outside the URDF's package tree
robot:
  urdf: urdf/mesh_package_escape.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
