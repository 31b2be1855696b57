# The planar 7-joint body of Morasso (2025), "Coordinating the Redundant DOFs of Humanoid Robots",
# Tables 1 and 2. The printed Table 1 is misaligned: its 7 masses and inertias belong to the 7
# *moving* links (leg..hand), not to foot..forearm; check I = m L^2 / 12 (leg: 7.6 * 0.505^2 / 12
# = 0.1615). Total mass 75.5 kg. Each link's CoM is at its midpoint (eq. 9).
#
# This file is the single source of urdf/planar7.urdf: run `python tools/generate_planar7.py`.
name: planar7
joint_axis: [1.0, 0.0, 0.0]     # every joint rotates about world x: the body moves in the y-z plane
link_axis: [0.0, 1.0, 0.0]      # at q = 0 every link points along +y (forward)
foot:
  length: 0.300                 # [m] Table 1, segment 1
  support: [-0.05, 0.25]        # [m] along y: the CoM ground projection must stay inside (section 2.2)
  height: 0.03                  # [m] visual thickness, below the ankle
links:   # [m], [kg], [kg m^2] about the CoM, [deg]; width is only for the visuals
  - {name: leg,     joint: ankle,    length: 0.505, mass: 7.6,  inertia: 0.1615, rom_deg: [45, 100],   width: 0.10}
  - {name: thigh,   joint: knee,     length: 0.411, mass: 19.6, inertia: 0.2759, rom_deg: [-10, 120],  width: 0.14}
  - {name: pelvis,  joint: hip,      length: 0.153, mass: 11.8, inertia: 0.0230, rom_deg: [-30, 45],   width: 0.20}
  - {name: trunk,   joint: lumbar,   length: 0.432, mass: 27.3, inertia: 0.4236, rom_deg: [-140, 15],  width: 0.22}
  - {name: arm,     joint: shoulder, length: 0.332, mass: 4.2,  inertia: 0.0367, rom_deg: [-210, 10],  width: 0.08}
  - {name: forearm, joint: elbow,    length: 0.271, mass: 2.8,  inertia: 0.0171, rom_deg: [0, 120],    width: 0.07}
  - {name: hand,    joint: wrist,    length: 0.192, mass: 2.2,  inertia: 0.0061, rom_deg: [-15, 45],   width: 0.06}
frames:   # extra frames, each a fixed child of a link, at a fraction of that link's length
  - {name: pelvis_center, link: pelvis, at: 0.5}   # where the balance force acts (eq. 11)
  - {name: hand_tip,      link: hand,   at: 1.0}   # the end-effector
joint_effort: 1000.0            # [Nm] nominal, not used by the method
joint_velocity: 20.0            # [rad/s] nominal, not used by the method
