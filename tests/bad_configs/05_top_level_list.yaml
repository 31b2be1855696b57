# expect: <top>: the file must hold a mapping of keys (robot:, task:, ...), got a list
- robot: {urdf: ../../urdf/planar7.urdf, end_effector: hand_tip}
- task: {offset: [0.1, -0.1]}
