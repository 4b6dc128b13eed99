<?xml version="1.0"?>
<!-- A small tree for the comparison with Pinocchio: a mounted base (dropped), a joint axis off the
     coordinate axes, a fixed link between two moving joints, a fixed side branch of two links,
     inertial origins with rpy, a prismatic and a continuous joint, a locked joint (held at 0) and
     a tool flange. -->
<robot name="Branched Test-Arm">
  <link name="world"/>
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="mount" type="fixed">
    <origin xyz="0.1 -0.2 0.3" rpy="0.1 0.2 0.3"/><parent link="world"/><child link="base"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.01 0.02 0.15" rpy="0.3 -0.4 1.1"/><mass value="2.5"/>
      <inertia ixx="0.03" ixy="0.001" ixz="-0.002" iyy="0.025" iyz="0.0005" izz="0.012"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0.5"/><parent link="base"/><child link="l1"/>
    <axis xyz="0.3 -0.5 0.8"/><limit lower="-3" upper="3" effort="10" velocity="1"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="l1b">
    <inertial><origin xyz="0.05 0 0" rpy="1.570796325 0 0"/><mass value="0.4"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="l1_to_l1b" type="fixed">
    <origin xyz="0.1 0 0.3" rpy="-1.570796327 0.25 0"/><parent link="l1"/><child link="l1b"/>
  </joint>
  <link name="side"><inertial><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="side_mount" type="fixed">
    <origin xyz="0 0.1 0.1" rpy="0 0.7 0"/><parent link="l1"/><child link="side"/>
  </joint>
  <link name="side2"><inertial><origin xyz="0.02 0.01 0" rpy="0.5 0.5 0.5"/><mass value="0.2"/>
    <inertia ixx="0.0004" ixy="0.0001" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/></inertial></link>
  <joint name="side_tip" type="fixed">
    <origin xyz="0.05 0 0" rpy="0 0 -0.3"/><parent link="side"/><child link="side2"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0 0 0.1" rpy="0 0.2 0"/><mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="j2" type="prismatic">
    <origin xyz="0 0.05 0.1" rpy="0 0 0"/><parent link="l1b"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="-0.1" upper="0.1" effort="10" velocity="1"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0.03 0 0.02"/><mass value="0.8"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="j3" type="continuous">
    <origin xyz="0 0 0.25" rpy="0.4 0 0"/><parent link="l2"/><child link="l3"/><axis xyz="1 0 0"/>
  </joint>
  <link name="finger">
    <inertial><origin xyz="0.01 0 0.03" rpy="0 0 0.9"/><mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00015"/></inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <origin xyz="0.04 0.01 0.05" rpy="0 0.3 0"/><parent link="l3"/><child link="finger"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <origin xyz="0 0 0.07" rpy="3.14159265359 0 1.2"/><parent link="l3"/><child link="flange"/>
  </joint>
</robot>
