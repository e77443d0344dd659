<?xml version="1.0"?>
<!-- The space robot of the FASMDOB/NFTSMC paper, Table 1, with joint 1 at Table 1's L0.
     Differs from paper_robot.urdf in one number only: joint1's origin is 1.0 m (L0, the
     base "length") from the base COM instead of 0.5 m (d0). With L0 the simulated steady
     mean torques of Case 1 match the paper's 10.104 / 8.081 / 8.007 N m; with d0 the base
     torque is 13 % low (docs/paper-reproduction.md, "The paper robot's geometry").
     Base: m0 = 40 kg, I0 = 16.67 kg m^2 about its centre of mass (the base frame origin).
     Joint 1 sits L0 = 1.0 m from the base COM along the base x axis.
     Link i: m = 4, 3 kg; Izz = 1.5 kg m^2; COM 0.5 m from its joint; link 1 is 1.0 m long.
     All joints rotate about z, so the model is planar (x, y, theta).
     Out-of-plane inertia components do not enter the planar dynamics; they are set to
     physically consistent values. -->
<robot name="paper_robot_l0">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="40.0"/>
      <inertia ixx="16.67" ixy="0" ixz="0" iyy="16.67" iyz="0" izz="16.67"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="500" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="1.5"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="500" velocity="10"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="1.5"/>
    </inertial>
  </link>
</robot>
