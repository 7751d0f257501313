<?xml version="1.0"?>
<!--
  The Argus Mini of App. A (Amundsen et al.) written the way uuv_simulator
  users write their vehicles (xacro output of a uuv_descriptions-style
  package): namespaced link names, the UnderwaterObjectPlugin with a
  <hydrodynamic_model> of type fossen, uuv thruster plugins whose thrusters
  point along the thruster link's x axis.

  Written for seaband's tests; it must load to the model of argus_mini.urdf.
  Conventions of uuv_simulator (HydrodynamicModel.cc): the matrices are in
  the body FRD frame ("NED"), added mass positive, damping negative (Fossen);
  rows/columns u v w p q r. Roll and pitch entries are placeholders (the
  4-DOF model locks those DOFs).

  B - W = -0.91 N: W = 90 kg x 9.81 m/s^2 = 882.9 N, B = rho g V with
  rho = 1000 kg/m^3 and V = 881.99 N / (1000 x 9.81) m^3.

  Thrusters: limits [-85, 117.5] N (App. A) through three conversion
  functions (Basic, Bessa, LinearInterp); the rate limit 176.25 N/s is the
  seaband extension element. The plugins are written out of ID order.
-->
<robot name="argus_mini">
  <link name="argus/base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="90"/>
      <inertia ixx="5.04375" ixy="0" ixz="0" iyy="7.95" iyz="0" izz="13"/>
    </inertial>
    <collision name="hull">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.9 0.65 0.5"/>
      </geometry>
    </collision>
  </link>

  <gazebo>
    <plugin name="uuv_plugin" filename="libuuv_underwater_object_ros_plugin.so">
      <fluid_density>1000.0</fluid_density>
      <flow_velocity_topic>hydrodynamics/current_velocity</flow_velocity_topic>
      <debug>0</debug>
      <link name="argus/base_link">
        <neutrally_buoyant>0</neutrally_buoyant>
        <volume>0.0899072375127421</volume>
        <box>
          <width>0.65</width>
          <length>0.9</length>
          <height>0.5</height>
        </box>
        <center_of_buoyancy>0 0 0.05</center_of_buoyancy>
        <hydrodynamic_model>
          <type>fossen</type>
          <added_mass>
            54 0 0 0 0 0
            0 72 0 0 0 0
            0 0 360 0 0 0
            0 0 0 3 0 0
            0 0 0 0 4 0
            0 0 0 0 0 5.2
          </added_mass>
          <linear_damping>-250 -200 -175 -20 -20 -15</linear_damping>
          <quadratic_damping>-350 -350 -400 -40 -40 -75</quadratic_damping>
        </hydrodynamic_model>
      </link>
    </plugin>
  </gazebo>

  <joint name="argus/thruster_1_joint" type="continuous">
    <origin xyz="0.202 0.216 0.1" rpy="0 0 -0.6108652381980153"/>
    <axis xyz="1 0 0"/>
    <parent link="argus/base_link"/>
    <child link="argus/thruster_1"/>
  </joint>
  <link name="argus/thruster_1">
    <visual>
      <geometry><mesh filename="file:///opt/uuv/meshes/prop.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <gazebo reference="argus/thruster_1">
    <selfCollide>false</selfCollide>
  </gazebo>
  <joint name="argus/thruster_2_joint" type="continuous">
    <origin xyz="-0.202 -0.216 0.1" rpy="0 0 0.6108652381980153"/>
    <axis xyz="1 0 0"/>
    <parent link="argus/base_link"/>
    <child link="argus/thruster_2"/>
  </joint>
  <link name="argus/thruster_2">
    <visual>
      <geometry><mesh filename="file:///opt/uuv/meshes/prop.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <gazebo reference="argus/thruster_2">
    <selfCollide>false</selfCollide>
  </gazebo>
  <joint name="argus/thruster_3_joint" type="continuous">
    <origin xyz="0.195 0.265 -0.1" rpy="0 0 0.6108652381980153"/>
    <axis xyz="1 0 0"/>
    <parent link="argus/base_link"/>
    <child link="argus/thruster_3"/>
  </joint>
  <link name="argus/thruster_3">
    <visual>
      <geometry><mesh filename="file:///opt/uuv/meshes/prop.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <gazebo reference="argus/thruster_3">
    <selfCollide>false</selfCollide>
  </gazebo>
  <joint name="argus/thruster_4_joint" type="continuous">
    <origin xyz="-0.195 -0.265 -0.1" rpy="0 0 -0.6108652381980153"/>
    <axis xyz="1 0 0"/>
    <parent link="argus/base_link"/>
    <child link="argus/thruster_4"/>
  </joint>
  <link name="argus/thruster_4">
    <visual>
      <geometry><mesh filename="file:///opt/uuv/meshes/prop.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <gazebo reference="argus/thruster_4">
    <selfCollide>false</selfCollide>
  </gazebo>
  <joint name="argus/thruster_5_joint" type="continuous">
    <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
    <parent link="argus/base_link"/>
    <child link="argus/thruster_5"/>
  </joint>
  <link name="argus/thruster_5">
    <visual>
      <geometry><mesh filename="file:///opt/uuv/meshes/prop.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <gazebo reference="argus/thruster_5">
    <selfCollide>false</selfCollide>
  </gazebo>
  <joint name="argus/thruster_6_joint" type="continuous">
    <origin xyz="-0.15 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
    <parent link="argus/base_link"/>
    <child link="argus/thruster_6"/>
  </joint>
  <link name="argus/thruster_6">
    <visual>
      <geometry><mesh filename="file:///opt/uuv/meshes/prop.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <gazebo reference="argus/thruster_6">
    <selfCollide>false</selfCollide>
  </gazebo>
  <gazebo>
    <plugin name="argus_3_thruster_model" filename="libuuv_thruster_ros_plugin.so">
        <linkName>argus/thruster_4</linkName>
        <jointName>argus/thruster_4_joint</jointName>
        <thrusterID>3</thrusterID>
        <dynamics>
          <type>FirstOrder</type>
          <timeConstant>0.05</timeConstant>
        </dynamics>
        <conversion>
          <type>LinearInterp</type>
          <inputValues>-1 -0.5 0 0.5 1</inputValues>
          <outputValues>-85 -30 0 40 117.5</outputValues>
        </conversion>
        <seaband_rate_limit_n_per_s>176.25</seaband_rate_limit_n_per_s>
    </plugin>
  </gazebo>
  <gazebo>
    <plugin name="argus_0_thruster_model" filename="libuuv_thruster_ros_plugin.so">
        <linkName>argus/thruster_1</linkName>
        <jointName>argus/thruster_1_joint</jointName>
        <thrusterID>0</thrusterID>
        <dynamics>
          <type>FirstOrder</type>
          <timeConstant>0.05</timeConstant>
        </dynamics>
        <conversion>
          <type>Basic</type>
          <rotorConstant>0.0049</rotorConstant>
        </conversion>
        <thrustMin>-85</thrustMin>
        <thrustMax>117.5</thrustMax>
        <seaband_rate_limit_n_per_s>176.25</seaband_rate_limit_n_per_s>
    </plugin>
  </gazebo>
  <gazebo>
    <plugin name="argus_5_thruster_model" filename="libuuv_thruster_ros_plugin.so">
        <linkName>argus/thruster_6</linkName>
        <jointName>argus/thruster_6_joint</jointName>
        <thrusterID>5</thrusterID>
        <dynamics>
          <type>FirstOrder</type>
          <timeConstant>0.05</timeConstant>
        </dynamics>
        <conversion>
          <type>Basic</type>
          <rotorConstant>0.0049</rotorConstant>
        </conversion>
        <thrustMin>-85</thrustMin>
        <thrustMax>117.5</thrustMax>
        <seaband_rate_limit_n_per_s>176.25</seaband_rate_limit_n_per_s>
    </plugin>
  </gazebo>
  <gazebo>
    <plugin name="argus_1_thruster_model" filename="libuuv_thruster_ros_plugin.so">
        <linkName>argus/thruster_2</linkName>
        <jointName>argus/thruster_2_joint</jointName>
        <thrusterID>1</thrusterID>
        <dynamics>
          <type>FirstOrder</type>
          <timeConstant>0.05</timeConstant>
        </dynamics>
        <conversion>
          <type>Basic</type>
          <rotorConstant>0.0049</rotorConstant>
        </conversion>
        <thrustMin>-85</thrustMin>
        <thrustMax>117.5</thrustMax>
        <seaband_rate_limit_n_per_s>176.25</seaband_rate_limit_n_per_s>
    </plugin>
  </gazebo>
  <gazebo>
    <plugin name="argus_4_thruster_model" filename="libuuv_thruster_ros_plugin.so">
        <linkName>argus/thruster_5</linkName>
        <jointName>argus/thruster_5_joint</jointName>
        <thrusterID>4</thrusterID>
        <dynamics>
          <type>FirstOrder</type>
          <timeConstant>0.05</timeConstant>
        </dynamics>
        <conversion>
          <type>Basic</type>
          <rotorConstant>0.0049</rotorConstant>
        </conversion>
        <thrustMin>-85</thrustMin>
        <thrustMax>117.5</thrustMax>
        <seaband_rate_limit_n_per_s>176.25</seaband_rate_limit_n_per_s>
    </plugin>
  </gazebo>
  <gazebo>
    <plugin name="argus_2_thruster_model" filename="libuuv_thruster_ros_plugin.so">
        <linkName>argus/thruster_3</linkName>
        <jointName>argus/thruster_3_joint</jointName>
        <thrusterID>2</thrusterID>
        <dynamics>
          <type>FirstOrder</type>
          <timeConstant>0.05</timeConstant>
        </dynamics>
        <conversion>
          <type>Bessa</type>
          <rotorConstantL>0.0045</rotorConstantL>
          <rotorConstantR>0.0052</rotorConstantR>
          <deltaL>-20</deltaL>
          <deltaR>25</deltaR>
        </conversion>
        <clampMin>-500</clampMin>
        <clampMax>500</clampMax>
        <thrustMin>-85</thrustMin>
        <thrustMax>117.5</thrustMax>
        <seaband_rate_limit_n_per_s>176.25</seaband_rate_limit_n_per_s>
    </plugin>
  </gazebo>
  <gazebo>
    <plugin name="uuv_joint_state_publisher" filename="libuuv_joint_state_publisher.so">
      <robotNamespace>argus</robotNamespace>
      <updateRate>50</updateRate>
    </plugin>
  </gazebo>
</robot>
