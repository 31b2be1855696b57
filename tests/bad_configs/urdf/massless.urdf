<?xml version="1.0"?>
<!-- Every link is massless (no <inertial>): the model weighs nothing. -->
<robot name="massless">
  <link name="base"/>
  <link name="arm"/>
  <link name="hand_tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="1"/>
  </joint>
  <joint name="hand" type="fixed">
    <parent link="arm"/>
    <child link="hand_tip"/>
    <origin xyz="0 0.4 0"/>
  </joint>
</robot>
