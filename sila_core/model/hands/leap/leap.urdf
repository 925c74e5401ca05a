<?xml version="1.0"?>
<!-- Generated from hand model 'leap' (sila_core.model.hands); do not edit by hand. -->
<robot name="leap_hand_right">
  <material name="skin"><color rgba="0.93 0.76 0.64 1"/></material>
  <material name="nail"><color rgba="0.98 0.86 0.82 1"/></material>
  <material name="palm"><color rgba="0.88 0.70 0.58 1"/></material>
  <link name="palm">
    <visual>
      <origin xyz="0 0 0.044" rpy="0 0 0"/>
      <geometry><box size="0.116 0.046 0.088"/></geometry>
      <material name="palm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.044" rpy="0 0 0"/>
      <geometry><box size="0.116 0.046 0.088"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.044" rpy="0 0 0"/>
      <mass value="0.237"/>
      <inertia ixx="0.000407" ixy="0" ixz="0" iyy="0.000305" iyz="0" izz="0.000181"/>
    </inertial>
  </link>
  <link name="thumb_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0055"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0007666"/>
      <inertia ixx="9.2759e-09" ixy="0" ixz="0" iyy="9.2759e-09" iyz="0" izz="9.2759e-09"/>
    </inertial>
  </link>
  <joint name="thumb_cmc" type="revolute">
    <parent link="palm"/>
    <child link="thumb_knuckle"/>
    <origin xyz="0.0358 -0.0101 0.0177" rpy="-1.5708 -0 -1.5708"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349" upper="2.094" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_metacarpal">
    <visual>
      <origin xyz="0 0 0.01565" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0313"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01565" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0313"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01565" rpy="0 0 0"/>
      <mass value="0.013088"/>
      <inertia ixx="1.4644e-06" ixy="0" ixz="0" iyy="1.4644e-06" iyz="0" izz="7.9182e-07"/>
    </inertial>
  </link>
  <joint name="thumb_axl" type="revolute">
    <parent link="thumb_knuckle"/>
    <child link="thumb_metacarpal"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.349" upper="2.094" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_proximal">
    <visual>
      <origin xyz="0 0 0.0233" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0466"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0233" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0466"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0233" rpy="0 0 0"/>
      <mass value="0.019486"/>
      <inertia ixx="4.1156e-06" ixy="0" ixz="0" iyy="4.1156e-06" iyz="0" izz="1.1789e-06"/>
    </inertial>
  </link>
  <joint name="thumb_mcp" type="revolute">
    <parent link="thumb_metacarpal"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0 0.0313" rpy="0 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.47" upper="2.443" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_distal">
    <visual>
      <origin xyz="0 0 0.031" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.062"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0255" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.051"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.031" rpy="0 0 0"/>
      <mass value="0.025925"/>
      <inertia ixx="9.0889e-06" ixy="0" ixz="0" iyy="9.0889e-06" iyz="0" izz="1.5685e-06"/>
    </inertial>
  </link>
  <joint name="thumb_ipl" type="revolute">
    <parent link="thumb_proximal"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0 0.0466" rpy="0 -0.003226 0"/>
    <axis xyz="0.99999 0 -0.0032258"/>
    <limit lower="-1.34" upper="1.88" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="nail"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="thumb_distal"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0 0.062" rpy="0 0 0"/>
  </joint>
  <link name="index_base">
    <visual>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0381"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0381"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <mass value="0.015931"/>
      <inertia ixx="2.4091e-06" ixy="0" ixz="0" iyy="2.4091e-06" iyz="0" izz="9.6385e-07"/>
    </inertial>
  </link>
  <joint name="index_mcp" type="revolute">
    <parent link="palm"/>
    <child link="index_base"/>
    <origin xyz="0.0455 -0.0072 0.093" rpy="0 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.314" upper="2.23" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_proximal">
    <visual>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.015021"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.015021"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <mass value="0.006281"/>
      <inertia ixx="3.081e-07" ixy="0" ixz="0" iyy="3.081e-07" iyz="0" izz="3.8e-07"/>
    </inertial>
  </link>
  <joint name="index_rot" type="revolute">
    <parent link="index_base"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0.0381" rpy="0.053283 -0 0"/>
    <axis xyz="0 -0.99858 0.053258"/>
    <limit lower="-1.047" upper="1.047" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_middle">
    <visual>
      <origin xyz="0 0 0.01805" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0361"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01805" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0361"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01805" rpy="0 0 0"/>
      <mass value="0.015095"/>
      <inertia ixx="2.096e-06" ixy="0" ixz="0" iyy="2.096e-06" iyz="0" izz="9.1325e-07"/>
    </inertial>
  </link>
  <joint name="index_pip" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0 0.015021" rpy="-0.053283 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.506" upper="1.885" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_distal">
    <visual>
      <origin xyz="0 0 0.025001" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.050002"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.019501" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.039002"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.025001" rpy="0 0 0"/>
      <mass value="0.020908"/>
      <inertia ixx="4.9887e-06" ixy="0" ixz="0" iyy="4.9887e-06" iyz="0" izz="1.2649e-06"/>
    </inertial>
  </link>
  <joint name="index_dip" type="revolute">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0 0.0361" rpy="0 -0.008 0"/>
    <axis xyz="0.99997 0 -0.0079997"/>
    <limit lower="-0.366" upper="2.042" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="nail"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="index_tip_joint" type="fixed">
    <parent link="index_distal"/>
    <child link="index_tip"/>
    <origin xyz="-0 0 0.050002" rpy="0 0 0"/>
  </joint>
  <link name="middle_base">
    <visual>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0381"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0381"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <mass value="0.015931"/>
      <inertia ixx="2.4091e-06" ixy="0" ixz="0" iyy="2.4091e-06" iyz="0" izz="9.6385e-07"/>
    </inertial>
  </link>
  <joint name="middle_mcp" type="revolute">
    <parent link="palm"/>
    <child link="middle_base"/>
    <origin xyz="0.0001 -0.0072 0.0929" rpy="0 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.314" upper="2.23" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_proximal">
    <visual>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.015021"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.015021"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <mass value="0.006281"/>
      <inertia ixx="3.081e-07" ixy="0" ixz="0" iyy="3.081e-07" iyz="0" izz="3.8e-07"/>
    </inertial>
  </link>
  <joint name="middle_rot" type="revolute">
    <parent link="middle_base"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0.0381" rpy="0.053283 -0 0"/>
    <axis xyz="0 -0.99858 0.053258"/>
    <limit lower="-1.047" upper="1.047" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_middle">
    <visual>
      <origin xyz="0 0 0.01805" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0361"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01805" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0361"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01805" rpy="0 0 0"/>
      <mass value="0.015095"/>
      <inertia ixx="2.096e-06" ixy="0" ixz="0" iyy="2.096e-06" iyz="0" izz="9.1325e-07"/>
    </inertial>
  </link>
  <joint name="middle_pip" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0 0.015021" rpy="-0.053283 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.506" upper="1.885" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_distal">
    <visual>
      <origin xyz="0 0 0.025001" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.050002"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.019501" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.039002"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.025001" rpy="0 0 0"/>
      <mass value="0.020908"/>
      <inertia ixx="4.9887e-06" ixy="0" ixz="0" iyy="4.9887e-06" iyz="0" izz="1.2649e-06"/>
    </inertial>
  </link>
  <joint name="middle_dip" type="revolute">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0 0.0361" rpy="0 -0.008 0"/>
    <axis xyz="0.99997 0 -0.0079997"/>
    <limit lower="-0.366" upper="2.042" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="nail"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="middle_distal"/>
    <child link="middle_tip"/>
    <origin xyz="-0 0 0.050002" rpy="0 0 0"/>
  </joint>
  <link name="ring_base">
    <visual>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.0381"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.0381"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01905" rpy="0 0 0"/>
      <mass value="0.015931"/>
      <inertia ixx="2.4091e-06" ixy="0" ixz="0" iyy="2.4091e-06" iyz="0" izz="9.6385e-07"/>
    </inertial>
  </link>
  <joint name="ring_mcp" type="revolute">
    <parent link="palm"/>
    <child link="ring_base"/>
    <origin xyz="-0.0453 -0.0072 0.09291" rpy="0 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.314" upper="2.23" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_proximal">
    <visual>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.015021"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.015021"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0075105" rpy="0 0 0"/>
      <mass value="0.006281"/>
      <inertia ixx="3.081e-07" ixy="0" ixz="0" iyy="3.081e-07" iyz="0" izz="3.8e-07"/>
    </inertial>
  </link>
  <joint name="ring_rot" type="revolute">
    <parent link="ring_base"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0.0381" rpy="0.053283 -0 0"/>
    <axis xyz="0 -0.99858 0.053258"/>
    <limit lower="-1.047" upper="1.047" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_middle">
    <visual>
      <origin xyz="0 0 0.018045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.03609"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.018045" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.03609"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.018045" rpy="0 0 0"/>
      <mass value="0.015091"/>
      <inertia ixx="2.0945e-06" ixy="0" ixz="0" iyy="2.0945e-06" iyz="0" izz="9.13e-07"/>
    </inertial>
  </link>
  <joint name="ring_pip" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0 0.015021" rpy="-0.053283 -0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.506" upper="1.885" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_distal">
    <visual>
      <origin xyz="0 0 0.025001" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.050002"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.019501" rpy="0 0 0"/>
      <geometry><capsule radius="0.011" length="0.039002"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.025001" rpy="0 0 0"/>
      <mass value="0.020908"/>
      <inertia ixx="4.9887e-06" ixy="0" ixz="0" iyy="4.9887e-06" iyz="0" izz="1.2649e-06"/>
    </inertial>
  </link>
  <joint name="ring_dip" type="revolute">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0 0.03609" rpy="0 -0.008 0"/>
    <axis xyz="0.99997 0 -0.0079997"/>
    <limit lower="-0.366" upper="2.042" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="nail"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="ring_distal"/>
    <child link="ring_tip"/>
    <origin xyz="0 0 0.050002" rpy="0 0 0"/>
  </joint>
  <link name="pinky_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0055"/></geometry>
      <material name="palm"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="pinky_tip_joint" type="fixed">
    <parent link="palm"/>
    <child link="pinky_tip"/>
    <origin xyz="-0.058 0 0.09291" rpy="0 0 0"/>
  </joint>
</robot>
