<?xml version="1.0"?>
<!-- A six-joint arm built from primitives for cmaplan's tests, in the proportions of a UR5 (shoulder
     0.089 m up, upper arm 0.425 m, forearm 0.392 m, three wrist joints), with a parallel gripper. -->
<robot name="arm6">
  <material name="Grey">
    <color rgba="0.6 0.6 0.65 1" />
  </material>
  <link name="arm6_base">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <mass value="4.0" />
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.075" length="0.08" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.075" length="0.08" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_joint_1" type="revolute">
    <parent link="arm6_base" />
    <child link="arm6_shoulder" />
    <origin xyz="0 0 0.089" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit effort="150" lower="-3.14159" upper="3.14159" velocity="3.14" />
  </joint>
  <link name="arm6_shoulder">
    <inertial>
      <origin xyz="0 0 0.0" rpy="0 0 0" />
      <mass value="3.7" />
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0.06 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.06" length="0.12" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0.06 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.06" length="0.12" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_joint_2" type="revolute">
    <parent link="arm6_shoulder" />
    <child link="arm6_upper_arm" />
    <origin xyz="0 0.136 0" rpy="0 1.5707963267948966 0" />
    <axis xyz="0 1 0" />
    <limit effort="150" lower="-3.14159" upper="3.14159" velocity="3.14" />
  </joint>
  <link name="arm6_upper_arm">
    <inertial>
      <origin xyz="0 0 0.21" rpy="0 0 0" />
      <mass value="8.4" />
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0.2125" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.05" length="0.31" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.2125" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.05" length="0.31" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_joint_3" type="revolute">
    <parent link="arm6_upper_arm" />
    <child link="arm6_forearm" />
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit effort="150" lower="-3.14159" upper="3.14159" velocity="3.14" />
  </joint>
  <link name="arm6_forearm">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0" />
      <mass value="2.3" />
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0.196" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.3" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.196" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.3" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_joint_4" type="revolute">
    <parent link="arm6_forearm" />
    <child link="arm6_wrist_1" />
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0" />
    <axis xyz="0 1 0" />
    <limit effort="150" lower="-3.14159" upper="3.14159" velocity="3.14" />
  </joint>
  <link name="arm6_wrist_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="1.2" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0.05 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.09" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0.05 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.09" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_joint_5" type="revolute">
    <parent link="arm6_wrist_1" />
    <child link="arm6_wrist_2" />
    <origin xyz="0 0.093 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit effort="150" lower="-3.14159" upper="3.14159" velocity="3.14" />
  </joint>
  <link name="arm6_wrist_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="1.2" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0.055" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.08" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.055" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.08" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_joint_6" type="revolute">
    <parent link="arm6_wrist_2" />
    <child link="arm6_wrist_3" />
    <origin xyz="0 0 0.09465" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit effort="150" lower="-3.14159" upper="3.14159" velocity="3.14" />
  </joint>
  <link name="arm6_wrist_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.2" />
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005" />
    </inertial>
    <visual name="body">
      <origin xyz="0 0.065 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.035" length="0.03" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="body">
      <origin xyz="0 0.065 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.035" length="0.03" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_flange_joint" type="fixed">
    <parent link="arm6_wrist_3" />
    <child link="arm6_flange" />
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0" />
  </joint>
  <link name="arm6_flange">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001" />
    </inertial>
  </link>
  <joint name="arm6_gripper_joint" type="fixed">
    <parent link="arm6_flange" />
    <child link="arm6_gripper" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="arm6_gripper">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0" />
      <mass value="0.5" />
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005" />
    </inertial>
    <visual name="adapter">
      <origin xyz="0 0 0.01" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.035" length="0.02" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="adapter">
      <origin xyz="0 0 0.01" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.035" length="0.02" />
      </geometry>
    </collision>
    <visual name="palm">
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.16 0.04" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="palm">
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.16 0.04" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_finger_joint_left" type="prismatic">
    <parent link="arm6_gripper" />
    <child link="arm6_leftfinger" />
    <origin xyz="0 0 0.06" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit effort="40" lower="0.0" upper="0.06" velocity="0.2" />
  </joint>
  <link name="arm6_leftfinger">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="5e-05" iyz="0" izz="5e-05" />
    </inertial>
    <visual name="finger">
      <origin xyz="0 0.006 0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.02 0.012 0.06" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="finger">
      <origin xyz="0 0.006 0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.02 0.012 0.06" />
      </geometry>
    </collision>
  </link>
  <joint name="arm6_finger_joint_right" type="prismatic">
    <parent link="arm6_gripper" />
    <child link="arm6_rightfinger" />
    <origin xyz="0 0 0.06" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit effort="40" lower="0.0" upper="0.06" velocity="0.2" />
  </joint>
  <link name="arm6_rightfinger">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="5e-05" iyz="0" izz="5e-05" />
    </inertial>
    <visual name="finger">
      <origin xyz="0 -0.006 0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.02 0.012 0.06" />
      </geometry>
      <material name="Grey" />
    </visual>
    <collision name="finger">
      <origin xyz="0 -0.006 0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.02 0.012 0.06" />
      </geometry>
    </collision>
  </link>
</robot>
