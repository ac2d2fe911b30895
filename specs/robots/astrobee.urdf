<?xml version="1.0"?>
<!-- Astrobee free flyer, simplified: one rigid link "body" with the ISS flight mass properties
     and the three collision boxes (body core, port and starboard propulsion modules). No meshes.
     numbers from NASA Astrobee flight software (Apache-2.0):
     mass, CoM, inertia from astrobee/config/worlds/iss.config (world_inertia_*);
     boxes from description/description/urdf/model.urdf.xacro.
     Body frame: x forward, y starboard, z down; the inertial origin is the CoM, inertia about the CoM. -->
<robot name="astrobee">
  <link name="body">
    <inertial>
      <origin xyz="0.003713818 -0.000326347 -0.002532192" rpy="0 0 0"/>
      <mass value="9.583788668"/>
      <inertia ixx="0.153427995" ixy="0.0" ixz="0.0" iyy="0.14271405" iyz="0.0" izz="0.162302759"/>
    </inertial>
    <visual name="body_core">
      <origin xyz="-0.000794 0.000229 -0.003907" rpy="0 0 0"/>
      <geometry><box size="0.290513 0.151942 0.281129"/></geometry>
    </visual>
    <collision name="body_core">
      <origin xyz="-0.000794 0.000229 -0.003907" rpy="0 0 0"/>
      <geometry><box size="0.290513 0.151942 0.281129"/></geometry>
    </collision>
    <visual name="pmc_port">
      <origin xyz="0.0 -0.117546 0.0" rpy="0 0 0"/>
      <geometry><box size="0.319199 0.083962 0.319588"/></geometry>
    </visual>
    <collision name="pmc_port">
      <origin xyz="0.0 -0.117546 0.0" rpy="0 0 0"/>
      <geometry><box size="0.319199 0.083962 0.319588"/></geometry>
    </collision>
    <visual name="pmc_stbd">
      <origin xyz="0.0 0.117546 0.0" rpy="0 0 0"/>
      <geometry><box size="0.319199 0.083962 0.319588"/></geometry>
    </visual>
    <collision name="pmc_stbd">
      <origin xyz="0.0 0.117546 0.0" rpy="0 0 0"/>
      <geometry><box size="0.319199 0.083962 0.319588"/></geometry>
    </collision>
  </link>
</robot>
