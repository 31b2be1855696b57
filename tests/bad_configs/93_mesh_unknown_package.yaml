# expect: robot.urdf: mesh_unknown_package.urdf: link 'arm': visual mesh 'package://unknownpkg/meshes/arm.stl': package 'unknownpkg' not found
robot:
  urdf: urdf/mesh_unknown_package.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
