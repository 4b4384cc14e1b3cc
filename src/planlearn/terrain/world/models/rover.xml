<!--
  A four-wheel-drive skid-steer rescue rover of the kind in Sammut, Sheh & Yik §2 (UNSW's "Emu"-class RoboCup
  Rescue robots): a box chassis, four driven wheels, a mast carrying a 3D range imager tilted down at the terrain
  ahead, an attitude sensor (IMU) and a tracker target on top. Dimensions, masses and their sources: docs/terrain.md.

  Frames: x forward, y left, z up (REP 103). The chassis body is the robot frame; its free joint's initial pose is
  set by planlearn.terrain.rover (start position before row 0 of the field).
  Groups: every rover geom is in group 1, the terrain in group 0: the range imager casts against both, so the
  rover occludes what is behind it, and drops the returns that hit the rover.
  Collisions: rover geoms have contype 0 / conaffinity 1 and terrain contype 1 / conaffinity 0, so the rover
  collides with the terrain and never with itself.
-->
<mujoco model="rover">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="rover">
      <geom group="1" contype="0" conaffinity="1" condim="3" friction="0.5 0.005 0.0001" rgba="0.85 0.45 0.1 1"/>
      <default class="wheel">
        <!-- rubber tyre on wood: the pair takes the larger friction of the two geoms (MuJoCo's default rule) -->
        <geom type="cylinder" size="0.10 0.04" mass="0.6" friction="1.0 0.005 0.0001" rgba="0.12 0.12 0.12 1"/>
        <!-- armature: the gearbox's reflected rotor inertia; damping: bearing and gear losses -->
        <joint type="hinge" axis="0 1 0" armature="0.01" damping="0.02"/>
      </default>
      <default class="drive">
        <!-- a speed-controlled geared DC motor: kv is the speed loop's gain, forcerange its stall torque -->
        <velocity kv="6" forcerange="-5 5" ctrlrange="-10 10"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="chassis" pos="0 0 0.14" childclass="rover">
      <freejoint name="root"/>
      <geom name="chassis" type="box" size="0.19 0.15 0.06" mass="3.5"/>
      <!-- batteries and electronics low in the nose: the front wheels must carry load to pull the rear ones up
           a step, and a rear-heavy rover lifts its nose (wheelie) instead -->
      <geom name="battery" type="box" pos="0.14 0 -0.02" size="0.04 0.1 0.03" mass="6.0" rgba="0.3 0.3 0.3 1"
            contype="0" conaffinity="0"/>
      <!-- mast at the rear carrying the range imager's head. Neither collides: above 0.2 m they can only touch
           the terrain after the rover is past the flip limit, and every collision pair costs time -->
      <geom name="mast" type="capsule" fromto="-0.16 0 0.06 -0.16 0 0.52" size="0.015" mass="0.3"
            rgba="0.6 0.6 0.6 1" contype="0" conaffinity="0"/>
      <geom name="imager_head" type="box" pos="-0.14 0 0.55" size="0.03 0.05 0.03" mass="0.7"
            rgba="0.2 0.3 0.8 1" contype="0" conaffinity="0"/>
      <!-- optical axis = site +x, tilted 45° below the horizon (a rotation about +y), 0.69 m above the floor -->
      <site name="range_imager" pos="-0.10 0 0.55" euler="0 0.7854 0" size="0.01" group="1"/>
      <site name="imu" pos="0 0 0" size="0.01" group="1"/>
      <site name="tracker" pos="0 0 0.06" size="0.02" group="1"/>

      <body name="wheel_fl" pos="0.16 0.20 -0.04">
        <joint name="wheel_fl" class="wheel"/>
        <geom name="wheel_fl" class="wheel" zaxis="0 1 0"/>
      </body>
      <body name="wheel_rl" pos="-0.16 0.20 -0.04">
        <joint name="wheel_rl" class="wheel"/>
        <geom name="wheel_rl" class="wheel" zaxis="0 1 0"/>
      </body>
      <body name="wheel_fr" pos="0.16 -0.20 -0.04">
        <joint name="wheel_fr" class="wheel"/>
        <geom name="wheel_fr" class="wheel" zaxis="0 1 0"/>
      </body>
      <body name="wheel_rr" pos="-0.16 -0.20 -0.04">
        <joint name="wheel_rr" class="wheel"/>
        <geom name="wheel_rr" class="wheel" zaxis="0 1 0"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="drive_fl" class="drive" joint="wheel_fl"/>
    <velocity name="drive_rl" class="drive" joint="wheel_rl"/>
    <velocity name="drive_fr" class="drive" joint="wheel_fr"/>
    <velocity name="drive_rr" class="drive" joint="wheel_rr"/>
  </actuator>

  <sensor>
    <!-- the laser tracker's target and the attitude sensor -->
    <framepos name="tracker_pos" objtype="site" objname="tracker"/>
    <framequat name="tracker_quat" objtype="site" objname="tracker"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu"/>
  </sensor>
</mujoco>
