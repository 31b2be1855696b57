# expect: robot.urdf: mesh_url.urdf: link 'arm': visual mesh 'https://example.com/arm.stl': unsupported URI scheme 'https://' (use package://, file:// or a path)
robot:
  urdf: urdf/mesh_url.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
