<?xml version="1.0"?>
<!-- Four-hub-motor electric vehicle (EV paper: "Analysis of longitudinal-vertical
     coupling vibration of four hub motors driven electric vehicle under unsteady
     condition", Table 1). Structure, masses, inertias and geometry only; springs,
     dampers, bearings, tyres, motors and resistance are force elements in
     models/four_hub_ev.toml, which documents every value chosen here.

     Frames (ISO 8855, x forward, y left, z up; URDF pose = design position with
     the suspensions at their static length):
       world -x_slide (prismatic x)-> x_carrier -z_slide (prismatic z, origin at
       the pitch/roll pivot, h_g - h_s = 0.032 m above the road)-> z_carrier
       -pitch (revolute y)-> pitch_carrier -roll (revolute x)-> body.
       The three carriers are massless connectors: the body moves longitudinally,
       vertically, in pitch and in roll about a pivot h_s = 0.488 m below its
       centre of mass (Table 1), with lateral motion and yaw held.
     body: sprung mass 1103 kg, centre of mass 0.488 m above the pivot
       (h_g = 0.52 m above the road), directly above it (a = 1.158 m behind the
       front axle, b = 1.147 m ahead of the rear axle). Table 1's I_xx = 620 and
       I_yy = 1480 kg m^2 are read as moments of inertia about the roll and pitch
       axes through the pivot (the form of eqs. 2-3, which have no m5 h_s^2 term),
       so the inertia about the centre of mass is I - m5 h_s^2 = I - 262.673:
       I_xx,cm = 357.327, I_yy,cm = 1217.327 kg m^2. I_zz = 1500 kg m^2 is a
       placeholder (yaw is held; it enters no equation).
     stator_XX (XX = fl, fr, rl, rr): hub-motor stator and shaft, 20 kg, on the
       suspension slide susp_XX (prismatic along the body z axis) at the wheel
       centre (+-a, +-B/2, r_w = 0.29 m above the road, i.e. 0.258 m above the
       pivot), track B = 1.398 m.
     rotor_XX: hub-motor rotor and tyre, 40 kg, a free body (floating joint) held
       only by the bearing, tyre and motor elements. Spin inertia 1.2 kg m^2
       (radius of gyration 0.173 m), diametral 0.75 kg m^2.
     road: a fixed visual of the road surface (no physics: the road heights come
       from the [road] profile of the description). -->
<robot name="four_hub_ev">
  <link name="world"/>
  <link name="road">
    <visual><origin xyz="60 0 -0.011" rpy="0 0 0"/><geometry><box size="150 3.6 0.02"/></geometry>
      <material name="asphalt"><color rgba="0.32 0.32 0.34 1"/></material></visual>
    <visual><origin xyz="-12 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="-3 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="6 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="15 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="24 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="33 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="42 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="51 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="60 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="69 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="78 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="87 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="96 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="105 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="114 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
    <visual><origin xyz="123 0 0.0005" rpy="0 0 0"/><geometry><box size="3 0.12 0.002"/></geometry>
      <material name="marking"><color rgba="0.95 0.95 0.9 1"/></material></visual>
  </link>
  <joint name="road_fixed" type="fixed"><parent link="world"/><child link="road"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="x_carrier"/>
  <link name="z_carrier"/>
  <link name="pitch_carrier"/>
  <link name="body">
    <inertial><origin xyz="0 0 0.488" rpy="0 0 0"/><mass value="1103.0"/>
      <inertia ixx="357.327168" ixy="0" ixz="0" iyy="1217.327168" iyz="0" izz="1500.0"/></inertial>
    <visual><origin xyz="0.05 0 0.598" rpy="0 0 0"/><geometry><box size="3.9 1.72 0.74"/></geometry>
      <material name="paint"><color rgba="0.2 0.45 0.75 0.85"/></material></visual>
    <visual><origin xyz="-0.15 0 1.218" rpy="0 0 0"/><geometry><box size="2.2 1.55 0.5"/></geometry>
      <material name="glass"><color rgba="0.55 0.7 0.85 0.6"/></material></visual>
  </link>
  <joint name="x_slide" type="prismatic"><parent link="world"/><child link="x_carrier"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="z_slide" type="prismatic"><parent link="x_carrier"/><child link="z_carrier"/>
    <origin xyz="0 0 0.032" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="pitch" type="revolute"><parent link="z_carrier"/><child link="pitch_carrier"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="roll" type="revolute"><parent link="pitch_carrier"/><child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1e9" velocity="1e9"/>
  </joint>
  <link name="stator_fl">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="20"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.14" iyz="0" izz="0.08"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.11" length="0.26"/></geometry>
      <material name="stator"><color rgba="0.8 0.55 0.2 1"/></material></visual>
  </link>
  <link name="rotor_fl">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="40"/>
      <inertia ixx="0.75" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="0.75"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.29" length="0.2"/></geometry>
      <material name="tyre"><color rgba="0.12 0.12 0.12 1"/></material></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.5 0.21 0.06"/></geometry>
      <material name="spoke"><color rgba="0.85 0.85 0.85 1"/></material></visual>
  </link>
  <joint name="susp_fl" type="prismatic"><parent link="body"/><child link="stator_fl"/>
    <origin xyz="1.158 0.699 0.258" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="hub_fl" type="floating"><parent link="stator_fl"/><child link="rotor_fl"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="stator_fr">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="20"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.14" iyz="0" izz="0.08"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.11" length="0.26"/></geometry>
      <material name="stator"><color rgba="0.8 0.55 0.2 1"/></material></visual>
  </link>
  <link name="rotor_fr">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="40"/>
      <inertia ixx="0.75" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="0.75"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.29" length="0.2"/></geometry>
      <material name="tyre"><color rgba="0.12 0.12 0.12 1"/></material></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.5 0.21 0.06"/></geometry>
      <material name="spoke"><color rgba="0.85 0.85 0.85 1"/></material></visual>
  </link>
  <joint name="susp_fr" type="prismatic"><parent link="body"/><child link="stator_fr"/>
    <origin xyz="1.158 -0.699 0.258" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="hub_fr" type="floating"><parent link="stator_fr"/><child link="rotor_fr"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="stator_rl">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="20"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.14" iyz="0" izz="0.08"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.11" length="0.26"/></geometry>
      <material name="stator"><color rgba="0.8 0.55 0.2 1"/></material></visual>
  </link>
  <link name="rotor_rl">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="40"/>
      <inertia ixx="0.75" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="0.75"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.29" length="0.2"/></geometry>
      <material name="tyre"><color rgba="0.12 0.12 0.12 1"/></material></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.5 0.21 0.06"/></geometry>
      <material name="spoke"><color rgba="0.85 0.85 0.85 1"/></material></visual>
  </link>
  <joint name="susp_rl" type="prismatic"><parent link="body"/><child link="stator_rl"/>
    <origin xyz="-1.147 0.699 0.258" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="hub_rl" type="floating"><parent link="stator_rl"/><child link="rotor_rl"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="stator_rr">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="20"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.14" iyz="0" izz="0.08"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.11" length="0.26"/></geometry>
      <material name="stator"><color rgba="0.8 0.55 0.2 1"/></material></visual>
  </link>
  <link name="rotor_rr">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="40"/>
      <inertia ixx="0.75" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="0.75"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.29" length="0.2"/></geometry>
      <material name="tyre"><color rgba="0.12 0.12 0.12 1"/></material></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.5 0.21 0.06"/></geometry>
      <material name="spoke"><color rgba="0.85 0.85 0.85 1"/></material></visual>
  </link>
  <joint name="susp_rr" type="prismatic"><parent link="body"/><child link="stator_rr"/>
    <origin xyz="-1.147 -0.699 0.258" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="1e9" velocity="1e9"/>
  </joint>
  <joint name="hub_rr" type="floating"><parent link="stator_rr"/><child link="rotor_rr"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
</robot>
