<!--
  A Cycloid-II-like small humanoid built from MJCF primitives (robot only; scene.xml adds the floor).
  Frames: x forward, y left, z up. Every sagittal joint axis is chosen so that
    hip pitch > 0  = thigh forward,   knee > 0 = bent,   ankle pitch = knee - hip keeps the foot level;
  every lateral joint (hip roll, ankle roll) turns about -x, so both hip rolls +t with both ankle rolls -t
  shifts the body toward the left foot with both soles flat. docs/biped.md gives every figure and its source.
-->
<mujoco model="cycloid_like_biped">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="biped">
      <!-- AX-12: 254:1 gear train. armature = reflected rotor inertia, damping = back-EMF
           (stall torque / no-load speed = 1.5 / 6.2), frictionloss = gear-train friction. -->
      <joint type="hinge" armature="0.005" damping="0.24" frictionloss="0.02"/>
      <!-- Position servo: the AX-12's P law at compliance slope 8 (full torque 1.5 N m at 8 x 0.293 deg
           of error = 36.6 N m/rad), torque clipped at the stall torque. -->
      <position kp="36.6" forcerange="-1.5 1.5" inheritrange="1"/>
      <geom contype="0" conaffinity="0" group="1" rgba="0.25 0.25 0.3 1"/>
      <site group="3" rgba="1 0.5 0 0.3"/>
      <!-- Contact bits: 1 floor, 2 left leg, 4 right leg, 8 upper body. Legs touch the floor and each
           other; the upper body only touches the floor (when it falls). -->
      <default class="left_leg">
        <geom contype="2" conaffinity="5" group="0" rgba="0.2 0.3 0.7 1"/>
      </default>
      <default class="right_leg">
        <geom contype="4" conaffinity="3" group="0" rgba="0.7 0.3 0.2 1"/>
      </default>
      <default class="upper">
        <geom contype="8" conaffinity="1" group="0" rgba="0.6 0.6 0.65 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Torso origin sits at hip-joint height: 0.182 m with straight legs (head top at 0.400 m), 0.177 m in
         the crouched "stand" keyframe. The pose here is the straight one. -->
    <body name="torso" pos="0 0 0.182" childclass="biped">
      <freejoint name="root"/>
      <!-- pelvis, chest (controller, battery, arm servos), head, fixed arms -->
      <geom name="pelvis" class="upper" type="box" size="0.03 0.065 0.015" pos="0 0 0.02" mass="0.15"/>
      <geom name="chest" class="upper" type="box" size="0.04 0.055 0.06" pos="0 0 0.095" mass="0.70"/>
      <geom name="head" class="upper" type="box" size="0.03 0.03 0.03" pos="0 0 0.188" mass="0.06"/>
      <geom name="l_arm" class="upper" type="capsule" fromto="0 0.075 0.14 0 0.08 0.04" size="0.015"
            mass="0.11"/>
      <geom name="r_arm" class="upper" type="capsule" fromto="0 -0.075 0.14 0 -0.08 0.04" size="0.015"
            mass="0.11"/>
      <site name="torso_site" pos="0 0 0.09" size="0.01"/>

      <!-- LEFT LEG -->
      <body name="l_hip_yaw_link" pos="0 0.04 0">
        <joint name="l_hip_yaw" axis="0 0 1" range="-0.5 0.5"/>
        <geom type="box" size="0.012 0.016 0.01" pos="0 0 0.005" mass="0.055"/>
        <body name="l_hip_roll_link">
          <!-- roll: + moves the left foot toward the right leg; inward travel is the smaller one -->
          <joint name="l_hip_roll" axis="-1 0 0" range="-0.8 0.5"/>
          <geom type="box" size="0.016 0.012 0.012" mass="0.055"/>
          <body name="l_thigh">
            <joint name="l_hip_pitch" axis="0 -1 0" range="-1.0 1.6"/>
            <geom name="l_thigh" class="left_leg" type="capsule" fromto="0 0 -0.012 0 0 -0.063"
                  size="0.016" mass="0.10"/>
            <body name="l_shank" pos="0 0 -0.075">
              <joint name="l_knee" axis="0 1 0" range="-0.05 2.3"/>
              <geom name="l_shank" class="left_leg" type="capsule" fromto="0 0 -0.01 0 0 -0.062"
                    size="0.016" mass="0.09"/>
              <body name="l_ankle" pos="0 0 -0.075">
                <joint name="l_ankle_pitch" axis="0 -1 0" range="-1.2 1.2"/>
                <geom type="box" size="0.012 0.016 0.012" mass="0.055"/>
                <body name="l_foot">
                  <joint name="l_ankle_roll" axis="-1 0 0" range="-0.6 0.6"/>
                  <geom name="l_pad" class="left_leg" type="box" size="0.05 0.03 0.002" pos="0 0 -0.028"
                        mass="0.07"/>
                  <!-- the four pressure sensors: bumps under the pad corners carry the weight -->
                  <geom name="l_bump_fl" class="left_leg" type="sphere" size="0.004" pos="0.045 0.025 -0.028"
                        mass="0.002"/>
                  <geom name="l_bump_fr" class="left_leg" type="sphere" size="0.004" pos="0.045 -0.025 -0.028"
                        mass="0.002"/>
                  <geom name="l_bump_bl" class="left_leg" type="sphere" size="0.004" pos="-0.045 0.025 -0.028"
                        mass="0.002"/>
                  <geom name="l_bump_br" class="left_leg" type="sphere" size="0.004" pos="-0.045 -0.025 -0.028"
                        mass="0.002"/>
                  <!-- each sensing zone covers one quadrant of the sole, so no contact goes unmeasured -->
                  <site name="l_fl" type="box" size="0.027 0.017 0.006" pos="0.026 0.016 -0.029"/>
                  <site name="l_fr" type="box" size="0.027 0.017 0.006" pos="0.026 -0.016 -0.029"/>
                  <site name="l_bl" type="box" size="0.027 0.017 0.006" pos="-0.026 0.016 -0.029"/>
                  <site name="l_br" type="box" size="0.027 0.017 0.006" pos="-0.026 -0.016 -0.029"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- RIGHT LEG (same axes as the left: a lateral angle means the same body motion for both legs) -->
      <body name="r_hip_yaw_link" pos="0 -0.04 0">
        <joint name="r_hip_yaw" axis="0 0 1" range="-0.5 0.5"/>
        <geom type="box" size="0.012 0.016 0.01" pos="0 0 0.005" mass="0.055"/>
        <body name="r_hip_roll_link">
          <!-- roll: + moves the right foot away from the left leg -->
          <joint name="r_hip_roll" axis="-1 0 0" range="-0.5 0.8"/>
          <geom type="box" size="0.016 0.012 0.012" mass="0.055"/>
          <body name="r_thigh">
            <joint name="r_hip_pitch" axis="0 -1 0" range="-1.0 1.6"/>
            <geom name="r_thigh" class="right_leg" type="capsule" fromto="0 0 -0.012 0 0 -0.063"
                  size="0.016" mass="0.10"/>
            <body name="r_shank" pos="0 0 -0.075">
              <joint name="r_knee" axis="0 1 0" range="-0.05 2.3"/>
              <geom name="r_shank" class="right_leg" type="capsule" fromto="0 0 -0.01 0 0 -0.062"
                    size="0.016" mass="0.09"/>
              <body name="r_ankle" pos="0 0 -0.075">
                <joint name="r_ankle_pitch" axis="0 -1 0" range="-1.2 1.2"/>
                <geom type="box" size="0.012 0.016 0.012" mass="0.055"/>
                <body name="r_foot">
                  <joint name="r_ankle_roll" axis="-1 0 0" range="-0.6 0.6"/>
                  <geom name="r_pad" class="right_leg" type="box" size="0.05 0.03 0.002" pos="0 0 -0.028"
                        mass="0.07"/>
                  <geom name="r_bump_fl" class="right_leg" type="sphere" size="0.004" pos="0.045 0.025 -0.028"
                        mass="0.002"/>
                  <geom name="r_bump_fr" class="right_leg" type="sphere" size="0.004" pos="0.045 -0.025 -0.028"
                        mass="0.002"/>
                  <geom name="r_bump_bl" class="right_leg" type="sphere" size="0.004" pos="-0.045 0.025 -0.028"
                        mass="0.002"/>
                  <geom name="r_bump_br" class="right_leg" type="sphere" size="0.004" pos="-0.045 -0.025 -0.028"
                        mass="0.002"/>
                  <site name="r_fl" type="box" size="0.027 0.017 0.006" pos="0.026 0.016 -0.029"/>
                  <site name="r_fr" type="box" size="0.027 0.017 0.006" pos="0.026 -0.016 -0.029"/>
                  <site name="r_bl" type="box" size="0.027 0.017 0.006" pos="-0.026 0.016 -0.029"/>
                  <site name="r_br" type="box" size="0.027 0.017 0.006" pos="-0.026 -0.016 -0.029"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position class="biped" name="l_hip_yaw" joint="l_hip_yaw"/>
    <position class="biped" name="l_hip_roll" joint="l_hip_roll"/>
    <position class="biped" name="l_hip_pitch" joint="l_hip_pitch"/>
    <position class="biped" name="l_knee" joint="l_knee"/>
    <position class="biped" name="l_ankle_pitch" joint="l_ankle_pitch"/>
    <position class="biped" name="l_ankle_roll" joint="l_ankle_roll"/>
    <position class="biped" name="r_hip_yaw" joint="r_hip_yaw"/>
    <position class="biped" name="r_hip_roll" joint="r_hip_roll"/>
    <position class="biped" name="r_hip_pitch" joint="r_hip_pitch"/>
    <position class="biped" name="r_knee" joint="r_knee"/>
    <position class="biped" name="r_ankle_pitch" joint="r_ankle_pitch"/>
    <position class="biped" name="r_ankle_roll" joint="r_ankle_roll"/>
  </actuator>

  <sensor>
    <!-- touch = sum of contact normal forces inside the site's zone, in N -->
    <touch name="l_fl" site="l_fl"/>
    <touch name="l_fr" site="l_fr"/>
    <touch name="l_bl" site="l_bl"/>
    <touch name="l_br" site="l_br"/>
    <touch name="r_fl" site="r_fl"/>
    <touch name="r_fr" site="r_fr"/>
    <touch name="r_bl" site="r_bl"/>
    <touch name="r_br" site="r_br"/>
  </sensor>

  <keyframe>
    <!-- slightly crouched stand: hip 0.25, knee 0.5, ankle 0.25 (= knee - hip, soles level), each foot
         straight below its hip; torso height = ankle height 0.032 + 2 * 0.075 * cos(0.25) -->
    <key name="stand" qpos="0 0 0.17732 1 0 0 0  0 0 0.25 0.5 0.25 0  0 0 0.25 0.5 0.25 0"
         ctrl="0 0 0.25 0.5 0.25 0  0 0 0.25 0.5 0.25 0"/>
    <!-- straight-legged stand (every joint 0), soles exactly on the floor -->
    <key name="stand_straight" qpos="0 0 0.182 1 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0"
         ctrl="0 0 0 0 0 0  0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
