# expect: robot.urdf: mesh_fake_stl.urdf: link 'arm': visual mesh 'fake_mesh.stl':
# also: not an STL file (neither 'solid' text nor a binary STL of its size)
robot:
  urdf: urdf/mesh_fake_stl.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
