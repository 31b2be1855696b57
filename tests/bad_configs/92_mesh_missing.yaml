# expect: robot.urdf: mesh_missing.urdf: link 'arm': collision mesh 'meshes/arm.stl': mesh not found:
# also: bad_configs/urdf/meshes/arm.stl
robot:
  urdf: urdf/mesh_missing.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
