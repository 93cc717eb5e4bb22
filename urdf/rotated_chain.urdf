<?xml version="1.0"?>
<!-- Two-link chain with rotated joint origins (rpy), joint axes that are not
     coordinate axes, and offset, rotated inertial frames with products of
     inertia: the reference case for URDF conventions (tests/urdf_conventions.rs). -->
<robot name="chain">
  <link name="world"/>
  <link name="l1"><inertial><origin xyz="0.2 0.1 -0.05" rpy="0.3 -0.2 0.5"/><mass value="3"/>
    <inertia ixx="0.05" ixy="0.004" ixz="-0.002" iyy="0.08" iyz="0.003" izz="0.1"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.05 -0.1 0.2" rpy="-0.4 0.1 0.2"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="l1"/>
    <origin xyz="0.1 -0.3 1.0" rpy="0.2 0.4 -0.6"/><axis xyz="0.3 1 0.2"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0.2 -0.1" rpy="-0.3 0.1 0.7"/><axis xyz="1 -0.5 0.3"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
