<!--
  squidgets3d flagship scene: an adult (1.75 m, 70 kg) chopping wood with a two-handed axe.

  Frames: MuJoCo world, metres, z up. The character faces +x, its left is +y; the origin is
  on the ground between the feet of the neutral pose. Every hinge is signed so that a positive
  angle is the anatomical motion named by the joint (flexion, abduction, inversion, ...);
  ranges are realistic human ranges of motion, given in degrees in the comments.

  Segment masses follow de Leva's (1996) male segment fractions for 70 kg; inertias come from
  the geoms (MuJoCo computes them from shape and mass).

  Collision filtering: the environment (ground, stump, log) has contype=1 conaffinity=0,
  everything that moves (character, axe) contype=0 conaffinity=1. So the character's own
  touching segments never collide with each other, the axe never fights the hands holding it,
  and feet, hands and axe collide with ground, stump and log.

  The axe is a free body held by both hands through equality constraints (the grips):
  grip_left welds the left hand to the handle's end, grip_right connects the right hand to a
  point higher up the handle. They are constraints a solver must keep, not a kinematic child.
-->
<mujoco model="axe_chopper">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <size memory="20M"/>

  <visual>
    <global offwidth="1920" offheight="1440" azimuth="150" elevation="-15"/>
    <quality shadowsize="4096" offsamples="8"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <map znear="0.02"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.47 0.38" rgb2="0.38 0.43 0.34"
             width="512" height="512"/>
    <material name="ground" texture="grid" texrepeat="8 8"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.85 0.95" rgb2="0.95 0.95 0.97"
             width="512" height="512"/>
    <material name="skin" rgba="0.87 0.70 0.58 1"/>
    <material name="shirt" rgba="0.72 0.20 0.18 1"/>
    <material name="trousers" rgba="0.22 0.27 0.40 1"/>
    <material name="boots" rgba="0.28 0.20 0.14 1"/>
    <material name="hair" rgba="0.25 0.17 0.11 1"/>
    <material name="bark" rgba="0.40 0.28 0.17 1"/>
    <material name="endgrain" rgba="0.80 0.66 0.45 1"/>
    <material name="hickory" rgba="0.78 0.60 0.38 1"/>
    <material name="steel" rgba="0.55 0.57 0.60 1" specular="0.8" shininess="0.8"/>
    <!-- Axe head in the axe body's frame (handle along +z, blade toward +x): the eye around
         the handle, cheeks tapering to a thin, slightly curved blade edge at x = 0.135. -->
    <mesh name="axe_head"
          vertex="-0.045 -0.021 0.670  -0.045 0.021 0.670  -0.045 -0.021 0.760  -0.045 0.021 0.760
                   0.030 -0.019 0.670   0.030 0.019 0.670   0.030 -0.019 0.760   0.030 0.019 0.760
                   0.135 -0.0015 0.630  0.135 0.0015 0.630  0.135 -0.0015 0.800  0.135 0.0015 0.800
                   0.142 -0.0015 0.690  0.142 0.0015 0.690  0.142 -0.0015 0.740  0.142 0.0015 0.740"/>
  </asset>

  <default>
    <joint type="hinge" armature="0.02" damping="2" limited="true" solreflimit="0.01 1"/>
    <geom contype="0" conaffinity="1" condim="3" friction="0.9 0.01 0.001" solref="0.005 1"/>
    <site size="0.012" rgba="0.9 0.9 0.2 1" group="4"/>
    <position kp="200" kv="20" ctrllimited="true" forcelimited="true" forcerange="-300 300"/>
    <default class="env">
      <geom contype="1" conaffinity="0" condim="3" friction="1 0.01 0.001"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" density="0" mass="0" group="1"/>
    </default>
    <default class="spine"><position kp="600" kv="60"/></default>
    <default class="leg"><position kp="800" kv="80" forcerange="-500 500"/></default>
    <default class="arm"><position kp="150" kv="15" forcerange="-150 150"/></default>
    <default class="wrist"><position kp="40" kv="4" forcerange="-40 40"/></default>
  </default>

  <worldbody>
    <light name="sun" pos="2 -1.5 4" dir="-0.45 0.35 -0.8" directional="true" castshadow="true"
           diffuse="0.6 0.6 0.58"/>
    <geom name="ground" class="env" type="plane" size="6 6 0.1" material="ground"/>

    <!-- Chopping block: a stump, with a log standing on it (top of the log at z = 0.70). -->
    <body name="stump" pos="0.95 0 0">
      <geom name="stump" class="env" type="cylinder" pos="0 0 0.2" size="0.25 0.2" material="bark"/>
      <geom name="stump_top" class="visual" type="cylinder" pos="0 0 0.401" size="0.235 0.0015"
            material="endgrain"/>
      <body name="log" pos="0 0 0.4">
        <geom name="log" class="env" type="cylinder" pos="0 0 0.15" size="0.12 0.15" material="bark"/>
        <geom name="log_top" class="visual" type="cylinder" pos="0 0 0.3005" size="0.11 0.001"
              material="endgrain"/>
        <site name="log_top_centre" pos="0 0 0.30"/>
      </body>
    </body>

    <camera name="front" pos="3.6 -2.4 1.7" xyaxes="0.555 0.832 0 -0.2 0.133 0.971" fovy="45"/>
    <camera name="side" pos="0.45 -4.2 1.25" xyaxes="1 0 0 0 0.05 1" fovy="45"/>
    <camera name="behind" pos="-2.6 -1.5 1.9" xyaxes="0.5 -0.866 0 0.25 0.144 0.958" fovy="45"/>
    <camera name="top" pos="0.4 0 4.5" xyaxes="0 -1 0 1 0 0" fovy="45"/>

    <!-- The character. The pelvis origin is the midpoint of the hip joints. -->
    <body name="pelvis" pos="0 0 0.96">
      <freejoint name="root"/>
      <site name="pelvis_centre" pos="0 0 0"/>
      <geom name="pelvis" type="capsule" fromto="0 -0.075 0.02  0 0.075 0.02" size="0.105"
            mass="7.8" material="trousers"/>

      <body name="abdomen" pos="0 0 0.08">
        <!-- lumbar spine: flexion -25..60, lateral bend -25..25, twist -15..15 -->
        <joint name="lumbar_flex" axis="0 1 0" range="-25 60"/>
        <joint name="lumbar_bend" axis="1 0 0" range="-25 25"/>
        <joint name="lumbar_twist" axis="0 0 1" range="-15 15"/>
        <geom name="abdomen" type="ellipsoid" pos="0 0 0.07" size="0.10 0.135 0.11" mass="11.4"
              material="shirt"/>
        <site name="lumbar" pos="0 0 0"/>

        <body name="thorax" pos="0 0 0.18">
          <!-- thoracic spine: flexion -20..40, lateral bend -20..20, twist -35..35 -->
          <joint name="thoracic_flex" axis="0 1 0" range="-20 40"/>
          <joint name="thoracic_bend" axis="1 0 0" range="-20 20"/>
          <joint name="thoracic_twist" axis="0 0 1" range="-35 35"/>
          <geom name="thorax" type="ellipsoid" pos="0 0 0.12" size="0.105 0.165 0.15" mass="11.1"
                material="shirt"/>
          <site name="chest" pos="0 0 0.14"/>

          <body name="head" pos="0 0 0.30">
            <!-- neck: flexion -50..60, lateral bend -40..40, twist -70..70 -->
            <joint name="neck_flex" axis="0 1 0" range="-50 60"/>
            <joint name="neck_bend" axis="1 0 0" range="-40 40"/>
            <joint name="neck_twist" axis="0 0 1" range="-70 70"/>
            <geom name="neck" type="capsule" fromto="0 0 -0.02  0 0 0.07" size="0.048" mass="0.8"
                  material="skin"/>
            <geom name="head" type="ellipsoid" pos="0.01 0 0.125" size="0.095 0.078 0.115" mass="4.0"
                  material="skin"/>
            <geom name="hair" class="visual" type="ellipsoid" pos="-0.005 0 0.16" size="0.092 0.08 0.085"
                  material="hair"/>
            <geom name="nose" class="visual" type="capsule" fromto="0.098 0 0.13  0.112 0 0.115"
                  size="0.012" material="skin"/>
            <site name="head_centre" pos="0.01 0 0.125"/>
            <site name="eyes" pos="0.085 0 0.14"/>
            <site name="head_top" pos="0.01 0 0.24"/>
          </body>

          <body name="right_upper_arm" pos="0 -0.19 0.22">
            <!-- shoulder: flexion -60..180, abduction -30..170, internal rotation -90..80 -->
            <joint name="right_shoulder_flex" axis="0 -1 0" range="-60 180"/>
            <joint name="right_shoulder_abd" axis="-1 0 0" range="-30 170"/>
            <joint name="right_shoulder_rot" axis="0 0 1" range="-90 80"/>
            <geom name="right_upper_arm" type="capsule" fromto="0 0 0  0 0 -0.27" size="0.045"
                  mass="1.9" material="shirt"/>
            <site name="right_shoulder" pos="0 0 0"/>
            <body name="right_forearm" pos="0 0 -0.29">
              <!-- elbow: flexion 0..150; forearm pronation -80..80 -->
              <joint name="right_elbow" axis="0 -1 0" range="0 150"/>
              <joint name="right_forearm_twist" axis="0 0 1" range="-80 80"/>
              <geom name="right_forearm" type="capsule" fromto="0 0 0  0 0 -0.24" size="0.036"
                    mass="1.1" material="skin"/>
              <site name="right_elbow" pos="0 0 0"/>
              <body name="right_hand" pos="0 0 -0.26">
                <!-- wrist: flexion -70..80, radial deviation -35 (ulnar) .. 20 -->
                <joint name="right_wrist_flex" axis="1 0 0" range="-70 80"/>
                <joint name="right_wrist_dev" axis="0 -1 0" range="-35 20"/>
                <geom name="right_hand" type="box" pos="0 0 -0.065" size="0.045 0.022 0.055"
                      mass="0.42" material="skin"/>
                <site name="right_wrist" pos="0 0 0"/>
                <!-- grip frame: the handle runs along this site's z, through the fist -->
                <site name="right_grip" pos="0 0 -0.075" quat="0.7071068 0 0.7071068 0"/>
              </body>
            </body>
          </body>

          <body name="left_upper_arm" pos="0 0.19 0.22">
            <!-- shoulder: flexion -60..180, abduction -30..170, internal rotation -90..80 -->
            <joint name="left_shoulder_flex" axis="0 -1 0" range="-60 180"/>
            <joint name="left_shoulder_abd" axis="1 0 0" range="-30 170"/>
            <joint name="left_shoulder_rot" axis="0 0 -1" range="-90 80"/>
            <geom name="left_upper_arm" type="capsule" fromto="0 0 0  0 0 -0.27" size="0.045"
                  mass="1.9" material="shirt"/>
            <site name="left_shoulder" pos="0 0 0"/>
            <body name="left_forearm" pos="0 0 -0.29">
              <!-- elbow: flexion 0..150; forearm pronation -80..80 -->
              <joint name="left_elbow" axis="0 -1 0" range="0 150"/>
              <joint name="left_forearm_twist" axis="0 0 -1" range="-80 80"/>
              <geom name="left_forearm" type="capsule" fromto="0 0 0  0 0 -0.24" size="0.036"
                    mass="1.1" material="skin"/>
              <site name="left_elbow" pos="0 0 0"/>
              <body name="left_hand" pos="0 0 -0.26">
                <!-- wrist: flexion -70..80, radial deviation -35 (ulnar) .. 20 -->
                <joint name="left_wrist_flex" axis="-1 0 0" range="-70 80"/>
                <joint name="left_wrist_dev" axis="0 -1 0" range="-35 20"/>
                <geom name="left_hand" type="box" pos="0 0 -0.065" size="0.045 0.022 0.055"
                      mass="0.42" material="skin"/>
                <site name="left_wrist" pos="0 0 0"/>
                <site name="left_grip" pos="0 0 -0.075" quat="0.7071068 0 0.7071068 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="right_thigh" pos="0 -0.09 0">
        <!-- hip: flexion -20..120, abduction -30..45, internal rotation -45..45 -->
        <joint name="right_hip_flex" axis="0 -1 0" range="-20 120"/>
        <joint name="right_hip_abd" axis="-1 0 0" range="-30 45"/>
        <joint name="right_hip_rot" axis="0 0 1" range="-45 45"/>
        <geom name="right_thigh" type="capsule" fromto="0 0 -0.02  0 0 -0.40" size="0.068"
              mass="9.9" material="trousers"/>
        <site name="right_hip" pos="0 0 0"/>
        <body name="right_shank" pos="0 0 -0.43">
          <!-- knee: flexion 0..150 -->
          <joint name="right_knee" axis="0 1 0" range="0 150"/>
          <geom name="right_shank" type="capsule" fromto="0 0 -0.02  0 0 -0.40" size="0.05"
                mass="3.0" material="trousers"/>
          <site name="right_knee" pos="0 0 0"/>
          <body name="right_foot" pos="0 0 -0.44">
            <!-- ankle: dorsiflexion -50 (plantar) .. 25, inversion -20..30 -->
            <joint name="right_ankle_flex" axis="0 -1 0" range="-50 25"/>
            <joint name="right_ankle_inv" axis="1 0 0" range="-20 30"/>
            <geom name="right_foot" type="box" pos="0.05 0 -0.06" size="0.13 0.05 0.03" mass="1.0"
                  material="boots"/>
            <site name="right_ankle" pos="0 0 0"/>
            <site name="right_toe" pos="0.17 0 -0.09"/>
            <site name="right_heel" pos="-0.07 0 -0.09"/>
          </body>
        </body>
      </body>

      <body name="left_thigh" pos="0 0.09 0">
        <!-- hip: flexion -20..120, abduction -30..45, internal rotation -45..45 -->
        <joint name="left_hip_flex" axis="0 -1 0" range="-20 120"/>
        <joint name="left_hip_abd" axis="1 0 0" range="-30 45"/>
        <joint name="left_hip_rot" axis="0 0 -1" range="-45 45"/>
        <geom name="left_thigh" type="capsule" fromto="0 0 -0.02  0 0 -0.40" size="0.068"
              mass="9.9" material="trousers"/>
        <site name="left_hip" pos="0 0 0"/>
        <body name="left_shank" pos="0 0 -0.43">
          <!-- knee: flexion 0..150 -->
          <joint name="left_knee" axis="0 1 0" range="0 150"/>
          <geom name="left_shank" type="capsule" fromto="0 0 -0.02  0 0 -0.40" size="0.05"
                mass="3.0" material="trousers"/>
          <site name="left_knee" pos="0 0 0"/>
          <body name="left_foot" pos="0 0 -0.44">
            <!-- ankle: dorsiflexion -50 (plantar) .. 25, inversion -20..30 -->
            <joint name="left_ankle_flex" axis="0 -1 0" range="-50 25"/>
            <joint name="left_ankle_inv" axis="-1 0 0" range="-20 30"/>
            <geom name="left_foot" type="box" pos="0.05 0 -0.06" size="0.13 0.05 0.03" mass="1.0"
                  material="boots"/>
            <site name="left_ankle" pos="0 0 0"/>
            <site name="left_toe" pos="0.17 0 -0.09"/>
            <site name="left_heel" pos="-0.07 0 -0.09"/>
          </body>
        </body>
      </body>
    </body>

    <!-- The axe: a free body (handle along its z, blade toward its x), ~2.3 kg in all. -->
    <!-- At qpos0 (every hinge 0: standing, arms at the sides) the handle runs between the
         hands, blade forward, each grip 5 cm from its hand: the grips close in a few
         steps and the character stands (no pose of the axe satisfies both grips with the
         arms at zero). The keyframes set the axe where they want it. -->
    <body name="axe" pos="0 0.19 0.815" quat="0.7071068 0.7071068 0 0">
      <freejoint name="axe_root"/>
      <geom name="axe_handle" type="capsule" fromto="0 0 0.0  0 0 0.745" size="0.016" mass="0.7"
            material="hickory"/>
      <geom name="axe_knob" type="ellipsoid" pos="0 0 0.005" size="0.022 0.02 0.018" mass="0.05"
            material="hickory"/>
      <geom name="axe_head" type="mesh" mesh="axe_head" mass="1.6" material="steel"/>
      <site name="axe_grip_low" pos="0 0 0.05"/>
      <site name="axe_grip_high" pos="0 0 0.33"/>
      <site name="axe_head_centre" pos="0 0 0.715"/>
      <site name="axe_blade_edge" pos="0.142 0 0.715"/>
      <site name="axe_blade_toe" pos="0.135 0 0.800"/>
      <site name="axe_blade_heel" pos="0.135 0 0.630"/>
      <site name="axe_knob_end" pos="0 0 -0.013"/>
    </body>
  </worldbody>

  <equality>
    <!-- The grips: the left hand holds the knob end rigidly, the right hand holds a point
         higher up the handle (a connect: the handle may turn in that fist). -->
    <weld name="grip_left" site1="left_grip" site2="axe_grip_low" solref="0.004 1"/>
    <connect name="grip_right" site1="right_grip" site2="axe_grip_high" solref="0.004 1"/>
  </equality>

  <actuator>
    <!-- Joint-space PD servos that hold (or track) a pose in simulation. -->
    <position name="lumbar_flex" joint="lumbar_flex" class="spine" ctrlrange="-25 60"/>
    <position name="lumbar_bend" joint="lumbar_bend" class="spine" ctrlrange="-25 25"/>
    <position name="lumbar_twist" joint="lumbar_twist" class="spine" ctrlrange="-15 15"/>
    <position name="thoracic_flex" joint="thoracic_flex" class="spine" ctrlrange="-20 40"/>
    <position name="thoracic_bend" joint="thoracic_bend" class="spine" ctrlrange="-20 20"/>
    <position name="thoracic_twist" joint="thoracic_twist" class="spine" ctrlrange="-35 35"/>
    <position name="neck_flex" joint="neck_flex" class="arm" ctrlrange="-50 60"/>
    <position name="neck_bend" joint="neck_bend" class="arm" ctrlrange="-40 40"/>
    <position name="neck_twist" joint="neck_twist" class="arm" ctrlrange="-70 70"/>
    <position name="right_shoulder_flex" joint="right_shoulder_flex" class="arm" ctrlrange="-60 180"/>
    <position name="right_shoulder_abd" joint="right_shoulder_abd" class="arm" ctrlrange="-30 170"/>
    <position name="right_shoulder_rot" joint="right_shoulder_rot" class="arm" ctrlrange="-90 80"/>
    <position name="right_elbow" joint="right_elbow" class="arm" ctrlrange="0 150"/>
    <position name="right_forearm_twist" joint="right_forearm_twist" class="wrist" ctrlrange="-80 80"/>
    <position name="right_wrist_flex" joint="right_wrist_flex" class="wrist" ctrlrange="-70 80"/>
    <position name="right_wrist_dev" joint="right_wrist_dev" class="wrist" ctrlrange="-35 20"/>
    <position name="left_shoulder_flex" joint="left_shoulder_flex" class="arm" ctrlrange="-60 180"/>
    <position name="left_shoulder_abd" joint="left_shoulder_abd" class="arm" ctrlrange="-30 170"/>
    <position name="left_shoulder_rot" joint="left_shoulder_rot" class="arm" ctrlrange="-90 80"/>
    <position name="left_elbow" joint="left_elbow" class="arm" ctrlrange="0 150"/>
    <position name="left_forearm_twist" joint="left_forearm_twist" class="wrist" ctrlrange="-80 80"/>
    <position name="left_wrist_flex" joint="left_wrist_flex" class="wrist" ctrlrange="-70 80"/>
    <position name="left_wrist_dev" joint="left_wrist_dev" class="wrist" ctrlrange="-35 20"/>
    <position name="right_hip_flex" joint="right_hip_flex" class="leg" ctrlrange="-20 120"/>
    <position name="right_hip_abd" joint="right_hip_abd" class="leg" ctrlrange="-30 45"/>
    <position name="right_hip_rot" joint="right_hip_rot" class="leg" ctrlrange="-45 45"/>
    <position name="right_knee" joint="right_knee" class="leg" ctrlrange="0 150"/>
    <position name="right_ankle_flex" joint="right_ankle_flex" class="leg" ctrlrange="-50 25"/>
    <position name="right_ankle_inv" joint="right_ankle_inv" class="leg" ctrlrange="-20 30"/>
    <position name="left_hip_flex" joint="left_hip_flex" class="leg" ctrlrange="-20 120"/>
    <position name="left_hip_abd" joint="left_hip_abd" class="leg" ctrlrange="-30 45"/>
    <position name="left_hip_rot" joint="left_hip_rot" class="leg" ctrlrange="-45 45"/>
    <position name="left_knee" joint="left_knee" class="leg" ctrlrange="0 150"/>
    <position name="left_ankle_flex" joint="left_ankle_flex" class="leg" ctrlrange="-50 25"/>
    <position name="left_ankle_inv" joint="left_ankle_inv" class="leg" ctrlrange="-20 30"/>
  </actuator>

  <include file="axe_chopper_keyframes.xml"/>
</mujoco>
