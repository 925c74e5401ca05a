<?xml version="1.0"?>
<!-- Generated from hand model 'shadow' (sila_core.model.hands); do not edit by hand. -->
<robot name="shadow_hand_right">
  <material name="skin"><color rgba="0.93 0.76 0.64 1"/></material>
  <material name="nail"><color rgba="0.98 0.86 0.82 1"/></material>
  <material name="palm"><color rgba="0.88 0.70 0.58 1"/></material>
  <link name="forearm">
    <visual>
      <origin xyz="0 0 0.10651" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.21301"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0.10651" rpy="0 0 0"/>
      <mass value="0.6625"/>
      <inertia ixx="0.002654" ixy="0" ixz="0" iyy="0.002654" iyz="0" izz="0.00029812"/>
    </inertial>
  </link>
  <link name="carpus">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0135"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.011337"/>
      <inertia ixx="8.2644e-07" ixy="0" ixz="0" iyy="8.2644e-07" iyz="0" izz="8.2644e-07"/>
    </inertial>
  </link>
  <joint name="wrist_j2" type="revolute">
    <parent link="forearm"/>
    <child link="carpus"/>
    <origin xyz="0 -0.01 0.21301" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="0.174533" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="palm">
    <visual>
      <origin xyz="0 0 0.044" rpy="0 0 0"/>
      <geometry><box size="0.084 0.024 0.088"/></geometry>
      <material name="palm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.044" rpy="0 0 0"/>
      <geometry><box size="0.084 0.024 0.088"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003581" ixy="0" ixz="0" iyy="0.0005287" iyz="0" izz="0.000191"/>
    </inertial>
  </link>
  <joint name="wrist_j1" type="revolute">
    <parent link="carpus"/>
    <child link="palm"/>
    <origin xyz="0 0 0.034" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.698132" upper="0.488692" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0065"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0012654"/>
      <inertia ixx="2.1385e-08" ixy="0" ixz="0" iyy="2.1385e-08" iyz="0" izz="2.1385e-08"/>
    </inertial>
  </link>
  <joint name="thumb_j5" type="revolute">
    <parent link="palm"/>
    <child link="thumb_base"/>
    <origin xyz="0.034 -0.00858 0.029" rpy="0 0.7854 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.0472" upper="1.0472" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_proximal">
    <visual>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0105" length="0.038"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0105"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <geometry><capsule radius="0.0105" length="0.038"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <mass value="0.014478"/>
      <inertia ixx="2.1412e-06" ixy="0" ixz="0" iyy="2.1412e-06" iyz="0" izz="7.9809e-07"/>
    </inertial>
  </link>
  <joint name="thumb_j4" type="revolute">
    <parent link="thumb_base"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.22173" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_hub">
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
  <joint name="thumb_j3" type="revolute">
    <parent link="thumb_proximal"/>
    <child link="thumb_hub"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.20944" upper="0.20944" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_middle">
    <visual>
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.032"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.032"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.016" rpy="0 0 0"/>
      <mass value="0.0089573"/>
      <inertia ixx="9.4574e-07" ixy="0" ixz="0" iyy="9.4574e-07" iyz="0" izz="3.6277e-07"/>
    </inertial>
  </link>
  <joint name="thumb_j2" type="revolute">
    <parent link="thumb_hub"/>
    <child link="thumb_middle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.698132" upper="0.698132" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_distal">
    <visual>
      <origin xyz="0 0 0.01375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.0275"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.00925" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.0185"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01375" rpy="0 0 0"/>
      <mass value="0.0076977"/>
      <inertia ixx="6.4099e-07" ixy="0" ixz="0" iyy="6.4099e-07" iyz="0" izz="3.1176e-07"/>
    </inertial>
  </link>
  <joint name="thumb_j1" type="revolute">
    <parent link="thumb_middle"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0 0.032" rpy="0 0 -1.5708"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.261799" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="thumb_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0072"/></geometry>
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
    <origin xyz="0 0 0.0275" rpy="0 0 0"/>
  </joint>
  <link name="index_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0045"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00041987"/>
      <inertia ixx="3.401e-09" ixy="0" ixz="0" iyy="3.401e-09" iyz="0" izz="3.401e-09"/>
    </inertial>
  </link>
  <joint name="index_j4" type="revolute">
    <parent link="palm"/>
    <child link="index_knuckle"/>
    <origin xyz="0.033 0 0.095" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_proximal">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.045"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.012596"/>
      <inertia ixx="2.3807e-06" ixy="0" ixz="0" iyy="2.3807e-06" iyz="0" izz="5.1015e-07"/>
    </inertial>
  </link>
  <joint name="index_j3" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.261799" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_middle">
    <visual>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.025"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.025"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.0069979"/>
      <inertia ixx="5.0618e-07" ixy="0" ixz="0" iyy="5.0618e-07" iyz="0" izz="2.8341e-07"/>
    </inertial>
  </link>
  <joint name="index_j2" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="index_distal">
    <visual>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.026"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0085" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.017"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <mass value="0.0072778"/>
      <inertia ixx="5.5736e-07" ixy="0" ixz="0" iyy="5.5736e-07" iyz="0" izz="2.9475e-07"/>
    </inertial>
  </link>
  <joint name="index_j1" type="revolute">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
    <mimic joint="index_j2" multiplier="1" offset="0"/>
  </joint>
  <link name="index_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0072"/></geometry>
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
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="middle_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0045"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00041987"/>
      <inertia ixx="3.401e-09" ixy="0" ixz="0" iyy="3.401e-09" iyz="0" izz="3.401e-09"/>
    </inertial>
  </link>
  <joint name="middle_j4" type="revolute">
    <parent link="palm"/>
    <child link="middle_knuckle"/>
    <origin xyz="0.011 0 0.099" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_proximal">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.045"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.012596"/>
      <inertia ixx="2.3807e-06" ixy="0" ixz="0" iyy="2.3807e-06" iyz="0" izz="5.1015e-07"/>
    </inertial>
  </link>
  <joint name="middle_j3" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.261799" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_middle">
    <visual>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.025"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.025"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.0069979"/>
      <inertia ixx="5.0618e-07" ixy="0" ixz="0" iyy="5.0618e-07" iyz="0" izz="2.8341e-07"/>
    </inertial>
  </link>
  <joint name="middle_j2" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="middle_distal">
    <visual>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.026"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0085" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.017"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <mass value="0.0072778"/>
      <inertia ixx="5.5736e-07" ixy="0" ixz="0" iyy="5.5736e-07" iyz="0" izz="2.9475e-07"/>
    </inertial>
  </link>
  <joint name="middle_j1" type="revolute">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
    <mimic joint="middle_j2" multiplier="1" offset="0"/>
  </joint>
  <link name="middle_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0072"/></geometry>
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
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="ring_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0045"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00041987"/>
      <inertia ixx="3.401e-09" ixy="0" ixz="0" iyy="3.401e-09" iyz="0" izz="3.401e-09"/>
    </inertial>
  </link>
  <joint name="ring_j4" type="revolute">
    <parent link="palm"/>
    <child link="ring_knuckle"/>
    <origin xyz="-0.011 0 0.095" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_proximal">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.045"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.012596"/>
      <inertia ixx="2.3807e-06" ixy="0" ixz="0" iyy="2.3807e-06" iyz="0" izz="5.1015e-07"/>
    </inertial>
  </link>
  <joint name="ring_j3" type="revolute">
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.261799" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_middle">
    <visual>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.025"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.025"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.0069979"/>
      <inertia ixx="5.0618e-07" ixy="0" ixz="0" iyy="5.0618e-07" iyz="0" izz="2.8341e-07"/>
    </inertial>
  </link>
  <joint name="ring_j2" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ring_distal">
    <visual>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.026"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0085" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.017"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <mass value="0.0072778"/>
      <inertia ixx="5.5736e-07" ixy="0" ixz="0" iyy="5.5736e-07" iyz="0" izz="2.9475e-07"/>
    </inertial>
  </link>
  <joint name="ring_j1" type="revolute">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
    <mimic joint="ring_j2" multiplier="1" offset="0"/>
  </joint>
  <link name="ring_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0072"/></geometry>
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
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="pinky_metacarpal">
    <visual>
      <origin xyz="0 0 0.032895" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.06579"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0.032895" rpy="0 0 0"/>
      <mass value="0.02751"/>
      <inertia ixx="1.0755e-05" ixy="0" ixz="0" iyy="1.0755e-05" iyz="0" izz="1.6643e-06"/>
    </inertial>
  </link>
  <joint name="pinky_j5" type="revolute">
    <parent link="palm"/>
    <child link="pinky_metacarpal"/>
    <origin xyz="-0.033 0 0.02071" rpy="0 0 0"/>
    <axis xyz="0.57358 0 0.81915"/>
    <limit lower="0" upper="0.785398" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0045"/></geometry>
      <material name="skin"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00041987"/>
      <inertia ixx="3.401e-09" ixy="0" ixz="0" iyy="3.401e-09" iyz="0" izz="3.401e-09"/>
    </inertial>
  </link>
  <joint name="pinky_j4" type="revolute">
    <parent link="pinky_metacarpal"/>
    <child link="pinky_knuckle"/>
    <origin xyz="0 0 0.06579" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_proximal">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.045"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.012596"/>
      <inertia ixx="2.3807e-06" ixy="0" ixz="0" iyy="2.3807e-06" iyz="0" izz="5.1015e-07"/>
    </inertial>
  </link>
  <joint name="pinky_j3" type="revolute">
    <parent link="pinky_knuckle"/>
    <child link="pinky_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.261799" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_middle">
    <visual>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.025"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.025"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.0069979"/>
      <inertia ixx="5.0618e-07" ixy="0" ixz="0" iyy="5.0618e-07" iyz="0" izz="2.8341e-07"/>
    </inertial>
  </link>
  <joint name="pinky_j2" type="revolute">
    <parent link="pinky_proximal"/>
    <child link="pinky_middle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="pinky_distal">
    <visual>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.026"/></geometry>
      <material name="skin"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.009"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0085" rpy="0 0 0"/>
      <geometry><capsule radius="0.009" length="0.017"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.013" rpy="0 0 0"/>
      <mass value="0.0072778"/>
      <inertia ixx="5.5736e-07" ixy="0" ixz="0" iyy="5.5736e-07" iyz="0" izz="2.9475e-07"/>
    </inertial>
  </link>
  <joint name="pinky_j1" type="revolute">
    <parent link="pinky_middle"/>
    <child link="pinky_distal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="20"/>
    <dynamics damping="0" friction="0"/>
    <mimic joint="pinky_j2" multiplier="1" offset="0"/>
  </joint>
  <link name="pinky_tip">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0072"/></geometry>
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
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
</robot>
