# expect: robot.urdf: mesh_sibling_package.urdf: link 'arm': visual mesh 'package://configs/paper/fig3.yaml':
# also: configs/paper/fig3.yaml is outside the URDF's package tree
robot:
  urdf: urdf/mesh_sibling_package.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
