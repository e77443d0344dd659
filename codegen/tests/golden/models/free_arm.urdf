<?xml version="1.0"?>
<!-- Golden-file model of fxt-codegen (codegen/tests/golden.rs): a spatial two-joint arm
     on a free-floating base, written for the test. The shoulder frame is turned by a
     quarter turn, the elbow frame by a general angle, and the elbow axis is off the
     coordinate axes. -->
<robot name="free_arm">
  <link name="base">
    <inertial>
      <origin xyz="0.02 -0.01 0.03" rpy="0 0 0"/>
      <mass value="60"/>
      <inertia ixx="9" ixy="0.3" ixz="-0.2" iyy="11" iyz="0.1" izz="10"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0.5 0.1 0.2" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.12" ixy="0" ixz="0" iyy="0.12" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0 0.6" rpy="0.3 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="20" velocity="2"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.004"/>
    </inertial>
  </link>
</robot>
