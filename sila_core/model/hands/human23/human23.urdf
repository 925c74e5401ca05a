<?xml version="1.0"?>
<!-- Generated from hand model 'human23' (sila_core.model.hands); do not edit by hand. -->
<robot name="human23">
  <material name="skin"><color rgba="0.93 0.76 0.64 1"/></material>
  <material name="nail"><color rgba="0.98 0.86 0.82 1"/></material>
  <material name="palm"><color rgba="0.88 0.70 0.58 1"/></material>
  <link name="elbow">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.012643"/>
      <inertia ixx="9.9125e-07" ixy="0" ixz="0" iyy="9.9125e-07" iyz="0" izz="9.9125e-07"/>
    </inertial>
  </link>
  <link name="forearm">
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.028" length="0.25"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.028"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="0.67733"/>
      <inertia ixx="0.0036605" ixy="0" ixz="0" iyy="0.0036605" iyz="0" izz="0.00026551"/>
    </inertial>
  </link>
  <joint name="forearm_rot" type="revolute">
    <parent link="elbow"/>
    <child link="forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079633" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="carpus">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0079621"/>
      <inertia ixx="4.5861e-07" ixy="0" ixz="0" iyy="4.5861e-07" iyz="0" izz="4.5861e-07"/>
    </inertial>
  </link>
  <joint name="wrist_flex" type="revolute">
    <parent link="forearm"/>
    <child link="carpus"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.22173048" upper="1.3962634" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="palm">
    <visual>
      <origin xyz="0 0 0.0425" rpy="0 0 0"/>
      <geometry><box size="0.08 0.024 0.085"/></geometry>
      <material name="palm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0425" rpy="0 0 0"/>
      <geometry><box size="0.08 0.024 0.085"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0425" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00026" ixy="0" ixz="0" iyy="0.00045" iyz="0" izz="0.00023"/>
    </inertial>
  </link>
  <joint name="wrist_dev" type="revolute">
    <parent link="carpus"/>
    <child link="palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.523598776" upper="0.34906585" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.00525"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00066674"/>
      <inertia ixx="7.3509e-09" ixy="0" ixz="0" iyy="7.3509e-09" iyz="0" izz="7.3509e-09"/>
    </inertial>
  </link>
  <joint name="thumb_cmc_abd" type="revolute">
    <parent link="palm"/>
    <child link="thumb_knuckle"/>
    <origin xyz="0.03 -0.012 0.025" rpy="0 0.8 -0.6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.34906585" upper="1.22173048" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_metacarpal">
    <visual>
      <origin xyz="0 0 0.023845" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0105" length="0.04769"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0105"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.023845" rpy="0 0 0"/>
      <geometry><capsule radius="0.0105" length="0.04769"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.023845" rpy="0 0 0"/>
      <mass value="0.01817"/>
      <inertia ixx="3.9445e-06" ixy="0" ixz="0" iyy="3.9445e-06" iyz="0" izz="1.0016e-06"/>
    </inertial>
  </link>
  <joint name="thumb_cmc_flex" type="revolute">
    <parent link="thumb_knuckle"/>
    <child link="thumb_metacarpal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.34906585" upper="2.00712864" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_proximal">
    <visual>
      <origin xyz="0 0 0.01862" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0105" length="0.03724"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0105"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01862" rpy="0 0 0"/>
      <geometry><capsule radius="0.0105" length="0.03724"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01862" rpy="0 0 0"/>
      <mass value="0.014188"/>
      <inertia ixx="2.0308e-06" ixy="0" ixz="0" iyy="2.0308e-06" iyz="0" izz="7.8213e-07"/>
    </inertial>
  </link>
  <joint name="thumb_mcp" type="revolute">
    <parent link="thumb_metacarpal"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0 0.04769" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="0.872664626" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_distal">
    <visual>
      <origin xyz="0 0 0.01501" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0105" length="0.03002"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0105"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.00976" rpy="0 0 0"/>
      <geometry><capsule radius="0.0105" length="0.01952"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01501" rpy="0 0 0"/>
      <mass value="0.011438"/>
      <inertia ixx="1.1742e-06" ixy="0" ixz="0" iyy="1.1742e-06" iyz="0" izz="6.3049e-07"/>
    </inertial>
  </link>
  <joint name="thumb_ip" type="revolute">
    <parent link="thumb_proximal"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0 0.03724" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.34906585" upper="1.3962634" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0084"/></geometry>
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
    <origin xyz="0 0 0.03002" rpy="0 0 0"/>
  </joint>
  <link name="index_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.00425"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00035371"/>
      <inertia ixx="2.5556e-09" ixy="0" ixz="0" iyy="2.5556e-09" iyz="0" izz="2.5556e-09"/>
    </inertial>
  </link>
  <joint name="index_mcp_abd" type="revolute">
    <parent link="palm"/>
    <child link="index_knuckle"/>
    <origin xyz="0.027 0 0.08797" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.34906585" upper="0.34906585" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_proximal">
    <visual>
      <origin xyz="0 0 0.023275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.04655"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0085"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.023275" rpy="0 0 0"/>
      <geometry><capsule radius="0.0085" length="0.04655"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.023275" rpy="0 0 0"/>
      <mass value="0.011623"/>
      <inertia ixx="2.3087e-06" ixy="0" ixz="0" iyy="2.3087e-06" iyz="0" izz="4.1986e-07"/>
    </inertial>
  </link>
  <joint name="index_mcp" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_middle">
    <visual>
      <origin xyz="0 0 0.013585" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.02717"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0085"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.013585" rpy="0 0 0"/>
      <geometry><capsule radius="0.0085" length="0.02717"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.013585" rpy="0 0 0"/>
      <mass value="0.0067838"/>
      <inertia ixx="5.3985e-07" ixy="0" ixz="0" iyy="5.3985e-07" iyz="0" izz="2.4506e-07"/>
    </inertial>
  </link>
  <joint name="index_pip" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0 0.04655" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.74532925" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_distal">
    <visual>
      <origin xyz="0 0 0.009215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.01843"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0085"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.004965" rpy="0 0 0"/>
      <geometry><capsule radius="0.0085" length="0.00993"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.009215" rpy="0 0 0"/>
      <mass value="0.0046016"/>
      <inertia ixx="2.1337e-07" ixy="0" ixz="0" iyy="2.1337e-07" iyz="0" izz="1.6623e-07"/>
    </inertial>
  </link>
  <joint name="index_dip" type="revolute">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0 0.02717" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0068"/></geometry>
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
    <origin xyz="0 0 0.01843" rpy="0 0 0"/>
  </joint>
  <link name="middle_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0044"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0003925"/>
      <inertia ixx="3.0395e-09" ixy="0" ixz="0" iyy="3.0395e-09" iyz="0" izz="3.0395e-09"/>
    </inertial>
  </link>
  <joint name="middle_mcp_abd" type="revolute">
    <parent link="palm"/>
    <child link="middle_knuckle"/>
    <origin xyz="0.009 0 0.08474" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.34906585" upper="0.34906585" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_proximal">
    <visual>
      <origin xyz="0 0 0.02527" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0088" length="0.05054"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.02527" rpy="0 0 0"/>
      <geometry><capsule radius="0.0088" length="0.05054"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.02527" rpy="0 0 0"/>
      <mass value="0.013525"/>
      <inertia ixx="3.1408e-06" ixy="0" ixz="0" iyy="3.1408e-06" iyz="0" izz="5.237e-07"/>
    </inertial>
  </link>
  <joint name="middle_mcp" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_middle">
    <visual>
      <origin xyz="0 0 0.01615" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0088" length="0.0323"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01615" rpy="0 0 0"/>
      <geometry><capsule radius="0.0088" length="0.0323"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01615" rpy="0 0 0"/>
      <mass value="0.0086439"/>
      <inertia ixx="9.1886e-07" ixy="0" ixz="0" iyy="9.1886e-07" iyz="0" izz="3.3469e-07"/>
    </inertial>
  </link>
  <joint name="middle_pip" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0 0.05054" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.74532925" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_distal">
    <visual>
      <origin xyz="0 0 0.01026" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0088" length="0.02052"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0088"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.00586" rpy="0 0 0"/>
      <geometry><capsule radius="0.0088" length="0.01172"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01026" rpy="0 0 0"/>
      <mass value="0.0054914"/>
      <inertia ixx="2.99e-07" ixy="0" ixz="0" iyy="2.99e-07" iyz="0" izz="2.1263e-07"/>
    </inertial>
  </link>
  <joint name="middle_dip" type="revolute">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0 0.0323" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.00704"/></geometry>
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
    <origin xyz="0 0 0.02052" rpy="0 0 0"/>
  </joint>
  <link name="ring_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.00415"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00032933"/>
      <inertia ixx="2.2687e-09" ixy="0" ixz="0" iyy="2.2687e-09" iyz="0" izz="2.2687e-09"/>
    </inertial>
  </link>
  <joint name="ring_mcp_abd" type="revolute">
    <parent link="palm"/>
    <child link="ring_knuckle"/>
    <origin xyz="-0.009 0 0.07999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.34906585" upper="0.34906585" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_proximal">
    <visual>
      <origin xyz="0 0 0.02318" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0083" length="0.04636"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0083"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.02318" rpy="0 0 0"/>
      <geometry><capsule radius="0.0083" length="0.04636"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.02318" rpy="0 0 0"/>
      <mass value="0.011037"/>
      <inertia ixx="2.1668e-06" ixy="0" ixz="0" iyy="2.1668e-06" iyz="0" izz="3.8016e-07"/>
    </inertial>
  </link>
  <joint name="ring_mcp" type="revolute">
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_middle">
    <visual>
      <origin xyz="0 0 0.015675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0083" length="0.03135"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0083"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.015675" rpy="0 0 0"/>
      <geometry><capsule radius="0.0083" length="0.03135"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.015675" rpy="0 0 0"/>
      <mass value="0.0074634"/>
      <inertia ixx="7.398e-07" ixy="0" ixz="0" iyy="7.398e-07" iyz="0" izz="2.5708e-07"/>
    </inertial>
  </link>
  <joint name="ring_pip" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0 0.04636" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.74532925" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_distal">
    <visual>
      <origin xyz="0 0 0.010165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0083" length="0.02033"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0083"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.006015" rpy="0 0 0"/>
      <geometry><capsule radius="0.0083" length="0.01203"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.010165" rpy="0 0 0"/>
      <mass value="0.0048399"/>
      <inertia ixx="2.5005e-07" ixy="0" ixz="0" iyy="2.5005e-07" iyz="0" izz="1.6671e-07"/>
    </inertial>
  </link>
  <joint name="ring_dip" type="revolute">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0 0.03135" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.00664"/></geometry>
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
    <origin xyz="0 0 0.02033" rpy="0 0 0"/>
  </joint>
  <link name="pinky_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.00375"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00024298"/>
      <inertia ixx="1.3668e-09" ixy="0" ixz="0" iyy="1.3668e-09" iyz="0" izz="1.3668e-09"/>
    </inertial>
  </link>
  <joint name="pinky_mcp_abd" type="revolute">
    <parent link="palm"/>
    <child link="pinky_knuckle"/>
    <origin xyz="-0.027 0 0.07866" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.34906585" upper="0.34906585" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_proximal">
    <visual>
      <origin xyz="0 0 0.01938" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.03876"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0075"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01938" rpy="0 0 0"/>
      <geometry><capsule radius="0.0075" length="0.03876"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01938" rpy="0 0 0"/>
      <mass value="0.0075344"/>
      <inertia ixx="1.0492e-06" ixy="0" ixz="0" iyy="1.0492e-06" iyz="0" izz="2.1191e-07"/>
    </inertial>
  </link>
  <joint name="pinky_mcp" type="revolute">
    <parent link="pinky_knuckle"/>
    <child link="pinky_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398163" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_middle">
    <visual>
      <origin xyz="0 0 0.011115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.02223"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0075"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.011115" rpy="0 0 0"/>
      <geometry><capsule radius="0.0075" length="0.02223"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.011115" rpy="0 0 0"/>
      <mass value="0.0043212"/>
      <inertia ixx="2.3872e-07" ixy="0" ixz="0" iyy="2.3872e-07" iyz="0" izz="1.2153e-07"/>
    </inertial>
  </link>
  <joint name="pinky_pip" type="revolute">
    <parent link="pinky_proximal"/>
    <child link="pinky_middle"/>
    <origin xyz="0 0 0.03876" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.74532925" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_distal">
    <visual>
      <origin xyz="0 0 0.008835" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.01767"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0075"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.005085" rpy="0 0 0"/>
      <geometry><capsule radius="0.0075" length="0.01017"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.008835" rpy="0 0 0"/>
      <mass value="0.0034348"/>
      <inertia ixx="1.3767e-07" ixy="0" ixz="0" iyy="1.3767e-07" iyz="0" izz="9.6604e-08"/>
    </inertial>
  </link>
  <joint name="pinky_dip" type="revolute">
    <parent link="pinky_middle"/>
    <child link="pinky_distal"/>
    <origin xyz="0 0 0.02223" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="1.57079633" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.006"/></geometry>
      <material name="nail"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="pinky_tip_joint" type="fixed">
    <parent link="pinky_distal"/>
    <child link="pinky_tip"/>
    <origin xyz="0 0 0.01767" rpy="0 0 0"/>
  </joint>
</robot>
