<?xml version="1.0"?>
<!-- Only fixed joints: nothing can move. -->
<robot name="fixed_only">
  <link name="base">
    <inertial>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="hand_tip"/>
  <joint name="shoulder" type="fixed">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
  </joint>
  <joint name="hand" type="fixed">
    <parent link="arm"/>
    <child link="hand_tip"/>
    <origin xyz="0 0.4 0"/>
  </joint>
</robot>
