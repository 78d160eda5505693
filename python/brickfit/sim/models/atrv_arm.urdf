<?xml version="1.0"?>
<!-- An ATRV-like skid-steer base with a 6-DoF arm, an electromagnet and an eye-in-hand
     RGB-D camera, in simple shapes. Kinematics: python/brickfit/sim/robot.py (docstring). -->
<robot name="atrv_arm">
  <material name="body"><color rgba="0.85 0.75 0.15 1"/></material>
  <material name="tyre"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="arm"><color rgba="0.35 0.35 0.40 1"/></material>
  <material name="magnet"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="camera"><color rgba="0.1 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial><mass value="60"/><inertia ixx="1.7" iyy="3.4" izz="4.7" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.80 0.55 0.20"/></geometry><material name="body"/></visual>
    <collision><geometry><box size="0.80 0.55 0.20"/></geometry></collision>
  </link>
  
  <link name="wheel_front_left">
    <inertial><mass value="2.0"/><inertia ixx="0.012" iyy="0.0225" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry><material name="tyre"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry></collision>
  </link>
  <joint name="wheel_front_left_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_front_left"/><origin xyz="0.27 0.33 -0.10"/><axis xyz="0 1 0"/>
  </joint>
  <link name="wheel_rear_left">
    <inertial><mass value="2.0"/><inertia ixx="0.012" iyy="0.0225" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry><material name="tyre"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry></collision>
  </link>
  <joint name="wheel_rear_left_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_rear_left"/><origin xyz="-0.27 0.33 -0.10"/><axis xyz="0 1 0"/>
  </joint>
  
  <link name="wheel_front_right">
    <inertial><mass value="2.0"/><inertia ixx="0.012" iyy="0.0225" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry><material name="tyre"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry></collision>
  </link>
  <joint name="wheel_front_right_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_front_right"/><origin xyz="0.27 -0.33 -0.10"/><axis xyz="0 1 0"/>
  </joint>
  <link name="wheel_rear_right">
    <inertial><mass value="2.0"/><inertia ixx="0.012" iyy="0.0225" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry><material name="tyre"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.10"/></geometry></collision>
  </link>
  <joint name="wheel_rear_right_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_rear_right"/><origin xyz="-0.27 -0.33 -0.10"/><axis xyz="0 1 0"/>
  </joint>
  
  <link name="arm_link1">
    <inertial><origin xyz="0.0 0 0"/><mass value="3.0"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.07"/></geometry><material name="arm"/></visual>
    <collision><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  
  <joint name="arm_joint1" type="revolute">
    <parent link="base_link"/><child link="arm_link1"/><origin xyz="0.22 0 0.20"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="300" velocity="1.5"/>
  </joint>
  
  <link name="arm_link2">
    <inertial><origin xyz="0.225 0 0"/><mass value="3.0"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.225 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.045" length="0.45"/></geometry><material name="arm"/></visual>
    <collision><origin xyz="0.225 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.045" length="0.45"/></geometry></collision>
  </link>
  
  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1"/><child link="arm_link2"/><origin xyz="0 0 0.12"/><axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.9" effort="300" velocity="1.5"/>
  </joint>
  
  <link name="arm_link3">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.2 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.04" length="0.4"/></geometry><material name="arm"/></visual>
    <collision><origin xyz="0.2 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.04" length="0.4"/></geometry></collision>
  </link>
  
  <joint name="arm_joint3" type="revolute">
    <parent link="arm_link2"/><child link="arm_link3"/><origin xyz="0.45 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="2.8" effort="300" velocity="1.8"/>
  </joint>
  
  <link name="arm_link4">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.8"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.03 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.06"/></geometry><material name="arm"/></visual>
    <collision><origin xyz="0.03 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.06"/></geometry></collision>
  </link>
  
  <joint name="arm_joint4" type="revolute">
    <parent link="arm_link3"/><child link="arm_link4"/><origin xyz="0.40 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="300" velocity="2.5"/>
  </joint>
  
  <link name="arm_link5">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.6"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.03 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.06"/></geometry><material name="arm"/></visual>
    <collision><origin xyz="0.03 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.06"/></geometry></collision>
  </link>
  
  <joint name="arm_joint5" type="revolute">
    <parent link="arm_link4"/><child link="arm_link5"/><origin xyz="0.06 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.2" upper="2.2" effort="300" velocity="2.5"/>
  </joint>
  
  <link name="arm_link6">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.4"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.02 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.03" length="0.04"/></geometry><material name="arm"/></visual>
    <collision><origin xyz="0.02 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.03" length="0.04"/></geometry></collision>
  </link>
  
  <joint name="arm_joint6" type="revolute">
    <parent link="arm_link5"/><child link="arm_link6"/><origin xyz="0.06 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="300" velocity="3.0"/>
  </joint>
  <link name="magnet">
    <inertial><origin xyz="0.01 0 0"/><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.01 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.06" length="0.02"/></geometry><material name="magnet"/></visual>
    <collision><origin xyz="0.01 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.06" length="0.02"/></geometry></collision>
  </link>
  <joint name="magnet_joint" type="fixed"><parent link="arm_link6"/><child link="magnet"/><origin xyz="0.04 0 0"/></joint>
  <link name="magnet_face"><inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="magnet_face_joint" type="fixed"><parent link="magnet"/><child link="magnet_face"/><origin xyz="0.02 0 0"/></joint>
  <link name="camera_link">
    <inertial><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.04 0.16 0.04"/></geometry><material name="camera"/></visual>
  </link>
  <joint name="camera_joint" type="fixed"><parent link="arm_link5"/><child link="camera_link"/><origin xyz="-0.02 0 0.13"/></joint>
</robot>
