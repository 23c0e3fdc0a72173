<?xml version="1.0"?>
<robot name="abb_irb6600_225_255">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.80 0.80 0.30"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision>
      <origin xyz="0 0 -0.255" rpy="0 0 0"/>
      <geometry><cylinder radius="0.36" length="0.45"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.31 -0.03 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.52 0.84 0.55"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <collision>
      <origin xyz="0 -0.17 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.20" length="0.34"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.235 0.55" rpy="0.13552771 0 0"/>
      <geometry><box size="0.38 0.22 1.34"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>
      <origin xyz="-0.035 0.03 0.09" rpy="0 0 0"/>
      <geometry><box size="0.50 0.58 0.56"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>
      <origin xyz="0.41 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.12" length="0.38"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.77 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.15" length="0.34"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.10 0.15 0" rpy="0 0 0"/>
      <geometry><box size="0.32 0.07 0.24"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.10 -0.15 0" rpy="0 0 0"/>
      <geometry><box size="0.32 0.07 0.24"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.105" length="0.19"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0825 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.09" length="0.165"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>
      <origin xyz="-0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.10" length="0.035"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.780" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" velocity="1.74532925" effort="0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.320 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.13446401" upper="1.39626340" velocity="1.57079633" effort="0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 1.075" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="1.04719755" velocity="1.57079633" effort="0"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.200" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5.23598776" upper="5.23598776" velocity="2.61799388" effort="0"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="1.142 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09439510" upper="2.09439510" velocity="2.09439510" effort="0"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.200 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5.23598776" upper="5.23598776" velocity="3.31612558" effort="0"/>
  </joint>
  <joint name="joint_6_tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.57079633 0"/>
  </joint>
</robot>
