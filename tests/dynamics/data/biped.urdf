<?xml version="1.0"?>
<!-- A small floating-base biped in URDF for the robot loader's test: the floating joint to the
     "world" link becomes MuJoCo's free joint; feet are points on the shank bodies (URDF has no
     sites). Joint origins carry rotations so that frames are not all aligned. -->
<robot name="biped">
  <link name="world"/>
  <joint name="root" type="floating">
    <parent link="world"/>
    <child link="pelvis"/>
  </joint>
  <link name="pelvis">
    <inertial><origin xyz="0.01 0 0.05"/><mass value="8"/>
      <inertia ixx="0.12" iyy="0.09" izz="0.1" ixy="0.001" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="l_thigh">
    <inertial><origin xyz="0 0 -0.15" rpy="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="l_hip" type="revolute">
    <parent link="pelvis"/><child link="l_thigh"/>
    <origin xyz="0 0.1 -0.05" rpy="0.2 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="10"/>
  </joint>
  <link name="l_shank">
    <inertial><origin xyz="0 0 -0.15"/><mass value="1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/><child link="l_shank"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="2.5" effort="50" velocity="10"/>
  </joint>
  <link name="r_thigh">
    <inertial><origin xyz="0 0 -0.15"/><mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_hip" type="revolute">
    <parent link="pelvis"/><child link="r_thigh"/>
    <origin xyz="0 -0.1 -0.05" rpy="-0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="10"/>
  </joint>
  <link name="r_shank">
    <inertial><origin xyz="0 0 -0.15"/><mass value="1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/><child link="r_shank"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="2.5" effort="50" velocity="10"/>
  </joint>
</robot>
