<!--
  A desk lamp on a table: a turning base, two hinged arms and a tilting shade. A second,
  simpler articulated scene that keeps the code general (the paper's teaser is a lamp).
  MuJoCo world frame, metres, z up. Ranges in degrees.
-->
<mujoco model="desk_lamp">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <visual>
    <global offwidth="1920" offheight="1440" azimuth="135" elevation="-20"/>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <material name="wood" rgba="0.62 0.45 0.30 1"/>
    <material name="metal" rgba="0.15 0.35 0.55 1" specular="0.6"/>
    <material name="joint" rgba="0.2 0.2 0.2 1"/>
    <material name="bulb" rgba="1 0.95 0.7 1" emission="0.8"/>
  </asset>
  <default>
    <joint type="hinge" armature="0.005" damping="0.5" limited="true"/>
    <geom contype="0" conaffinity="1"/>
    <site size="0.006" group="4"/>
    <position kp="20" kv="2"/>
  </default>
  <worldbody>
    <light name="key" pos="0.6 -0.6 1.5" dir="-0.4 0.4 -0.8" directional="true"/>
    <geom name="table" type="box" pos="0 0 -0.02" size="0.6 0.4 0.02" material="wood"
          contype="1" conaffinity="0"/>
    <camera name="front" pos="1.1 -0.9 0.7" xyaxes="0.633 0.774 0 -0.35 0.286 0.892" fovy="45"/>
    <body name="base" pos="0 0 0">
      <geom name="base" type="cylinder" pos="0 0 0.012" size="0.09 0.012" mass="1.2" material="metal"/>
      <body name="turntable" pos="0 0 0.024">
        <!-- base yaw: -170..170 -->
        <joint name="base_yaw" axis="0 0 1" range="-170 170"/>
        <geom name="turntable" type="cylinder" pos="0 0 0.01" size="0.035 0.01" mass="0.2" material="joint"/>
        <site name="shoulder" pos="0 0 0.03"/>
        <body name="lower_arm" pos="0 0 0.03">
          <!-- shoulder pitch: -80..80 (0 = upright) -->
          <joint name="shoulder_pitch" axis="0 1 0" range="-80 80"/>
          <geom name="lower_arm" type="capsule" fromto="0 0 0  0 0 0.30" size="0.012" mass="0.25" material="metal"/>
          <site name="elbow" pos="0 0 0.30"/>
          <body name="upper_arm" pos="0 0 0.30">
            <!-- elbow pitch: -150..20 -->
            <joint name="elbow_pitch" axis="0 1 0" range="-150 20"/>
            <geom name="elbow_knuckle" type="sphere" size="0.02" mass="0.05" material="joint"/>
            <geom name="upper_arm" type="capsule" fromto="0 0 0  0 0 0.28" size="0.011" mass="0.2" material="metal"/>
            <site name="wrist" pos="0 0 0.28"/>
            <body name="shade" pos="0 0 0.28">
              <!-- shade pitch: -120..60 -->
              <joint name="shade_pitch" axis="0 1 0" range="-120 60"/>
              <geom name="wrist_knuckle" type="sphere" size="0.018" mass="0.04" material="joint"/>
              <geom name="shade" type="cylinder" pos="0.06 0 -0.02" euler="0 60 0" size="0.06 0.05"
                    mass="0.3" material="metal"/>
              <geom name="bulb" type="sphere" pos="0.09 0 -0.05" size="0.025" mass="0.02" material="bulb"/>
              <site name="shade_tip" pos="0.11 0 -0.07"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="base_yaw" joint="base_yaw" ctrlrange="-170 170"/>
    <position name="shoulder_pitch" joint="shoulder_pitch" ctrlrange="-80 80"/>
    <position name="elbow_pitch" joint="elbow_pitch" ctrlrange="-150 20"/>
    <position name="shade_pitch" joint="shade_pitch" ctrlrange="-120 60"/>
  </actuator>
  <keyframe>
    <key name="rest" qpos="0 0.35 -1.6 0.2" ctrl="0 0.35 -1.6 0.2"/>
    <key name="reading" qpos="0.6 0.7 -1.9 0.5" ctrl="0.6 0.7 -1.9 0.5"/>
  </keyframe>
</mujoco>
