<!--
  A small quadruped in the manner of a Robotis Bioloid four-legged build, from MJCF primitives (robot only;
  quadruped_scene.xml adds the floor). Twelve AX-12-class servos, three per leg: hip roll, hip pitch, knee.
  Frames: x forward, y left, z up. Every leg has the same axes:
    hip roll > 0 = the foot moves toward +y relative to the hip (with the feet planted, the body moves right),
    hip pitch > 0 = thigh forward, knee > 0 = bent (shank swings back).
  Thigh and shank are equal (0.06 m joint to joint, then the foot sphere's centre), so a foot is straight below
  its hip when hip = knee / 2, ahead of it when hip > knee / 2. docs/own-robot.md gives every figure.
-->
<mujoco model="ax12_quadruped">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="quadruped">
      <!-- AX-12: 254:1 gear train. armature = reflected rotor inertia, damping = back-EMF
           (stall torque / no-load speed = 1.5 / 6.2), frictionloss = gear-train friction. -->
      <joint type="hinge" armature="0.005" damping="0.24" frictionloss="0.02"/>
      <!-- Position servo: the AX-12's P law (the description's compliance slope sets kp at run time), torque
           clipped at the stall torque. -->
      <position kp="36.6" forcerange="-1.5 1.5" inheritrange="1"/>
      <geom contype="0" conaffinity="0" group="1" rgba="0.25 0.25 0.3 1"/>
      <site group="3" rgba="1 0.5 0 0.3"/>
      <!-- Contact bits: 1 floor, 2 legs, 4 body. Legs and body touch only the floor (the legs are far apart). -->
      <default class="leg">
        <geom contype="2" conaffinity="1" group="0" rgba="0.2 0.3 0.7 1"/>
      </default>
      <default class="body">
        <geom contype="4" conaffinity="1" group="0" rgba="0.6 0.6 0.65 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Torso origin at hip-joint height (0.1225 m in the "stand" keyframe). Body: frame plate, controller,
         battery and the four hip-roll servos. -->
    <body name="torso" pos="0 0 0.12253" childclass="quadruped">
      <freejoint name="root"/>
      <geom name="body" class="body" type="box" size="0.10 0.05 0.02" pos="0 0 0.01" mass="0.48"/>
      <site name="torso_site" pos="0 0 0.01" size="0.01"/>

      <!-- FRONT LEFT LEG (FL) -->
      <body name="fl_hip" pos="0.08 0.055 0">
        <joint name="fl_hip_roll" axis="1 0 0" range="-0.5 0.5"/>
        <geom type="box" size="0.016 0.012 0.012" mass="0.065"/>
        <body name="fl_thigh">
          <joint name="fl_hip_pitch" axis="0 -1 0" range="-0.8 1.4"/>
          <geom name="fl_thigh" class="leg" type="capsule" fromto="0 0 -0.01 0 0 -0.05" size="0.012" mass="0.070"/>
          <body name="fl_shank" pos="0 0 -0.06">
            <joint name="fl_knee" axis="0 1 0" range="-0.05 2.2"/>
            <geom name="fl_shank" class="leg" type="capsule" fromto="0 0 -0.008 0 0 -0.048" size="0.009"
                  mass="0.015"/>
            <body name="fl_foot" pos="0 0 -0.06">
              <geom name="fl_sole" class="leg" type="sphere" size="0.012" mass="0.005"/>
              <site name="fl_touch" type="sphere" size="0.016"/>
            </body>
          </body>
        </body>
      </body>
      <!-- FRONT RIGHT LEG (FR) -->
      <body name="fr_hip" pos="0.08 -0.055 0">
        <joint name="fr_hip_roll" axis="1 0 0" range="-0.5 0.5"/>
        <geom type="box" size="0.016 0.012 0.012" mass="0.065"/>
        <body name="fr_thigh">
          <joint name="fr_hip_pitch" axis="0 -1 0" range="-0.8 1.4"/>
          <geom name="fr_thigh" class="leg" type="capsule" fromto="0 0 -0.01 0 0 -0.05" size="0.012" mass="0.070"/>
          <body name="fr_shank" pos="0 0 -0.06">
            <joint name="fr_knee" axis="0 1 0" range="-0.05 2.2"/>
            <geom name="fr_shank" class="leg" type="capsule" fromto="0 0 -0.008 0 0 -0.048" size="0.009"
                  mass="0.015"/>
            <body name="fr_foot" pos="0 0 -0.06">
              <geom name="fr_sole" class="leg" type="sphere" size="0.012" mass="0.005"/>
              <site name="fr_touch" type="sphere" size="0.016"/>
            </body>
          </body>
        </body>
      </body>
      <!-- HIND LEFT LEG (HL) -->
      <body name="hl_hip" pos="-0.08 0.055 0">
        <joint name="hl_hip_roll" axis="1 0 0" range="-0.5 0.5"/>
        <geom type="box" size="0.016 0.012 0.012" mass="0.065"/>
        <body name="hl_thigh">
          <joint name="hl_hip_pitch" axis="0 -1 0" range="-0.8 1.4"/>
          <geom name="hl_thigh" class="leg" type="capsule" fromto="0 0 -0.01 0 0 -0.05" size="0.012" mass="0.070"/>
          <body name="hl_shank" pos="0 0 -0.06">
            <joint name="hl_knee" axis="0 1 0" range="-0.05 2.2"/>
            <geom name="hl_shank" class="leg" type="capsule" fromto="0 0 -0.008 0 0 -0.048" size="0.009"
                  mass="0.015"/>
            <body name="hl_foot" pos="0 0 -0.06">
              <geom name="hl_sole" class="leg" type="sphere" size="0.012" mass="0.005"/>
              <site name="hl_touch" type="sphere" size="0.016"/>
            </body>
          </body>
        </body>
      </body>
      <!-- HIND RIGHT LEG (HR) -->
      <body name="hr_hip" pos="-0.08 -0.055 0">
        <joint name="hr_hip_roll" axis="1 0 0" range="-0.5 0.5"/>
        <geom type="box" size="0.016 0.012 0.012" mass="0.065"/>
        <body name="hr_thigh">
          <joint name="hr_hip_pitch" axis="0 -1 0" range="-0.8 1.4"/>
          <geom name="hr_thigh" class="leg" type="capsule" fromto="0 0 -0.01 0 0 -0.05" size="0.012" mass="0.070"/>
          <body name="hr_shank" pos="0 0 -0.06">
            <joint name="hr_knee" axis="0 1 0" range="-0.05 2.2"/>
            <geom name="hr_shank" class="leg" type="capsule" fromto="0 0 -0.008 0 0 -0.048" size="0.009"
                  mass="0.015"/>
            <body name="hr_foot" pos="0 0 -0.06">
              <geom name="hr_sole" class="leg" type="sphere" size="0.012" mass="0.005"/>
              <site name="hr_touch" type="sphere" size="0.016"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position class="quadruped" name="fl_hip_roll" joint="fl_hip_roll"/>
    <position class="quadruped" name="fl_hip_pitch" joint="fl_hip_pitch"/>
    <position class="quadruped" name="fl_knee" joint="fl_knee"/>
    <position class="quadruped" name="fr_hip_roll" joint="fr_hip_roll"/>
    <position class="quadruped" name="fr_hip_pitch" joint="fr_hip_pitch"/>
    <position class="quadruped" name="fr_knee" joint="fr_knee"/>
    <position class="quadruped" name="hl_hip_roll" joint="hl_hip_roll"/>
    <position class="quadruped" name="hl_hip_pitch" joint="hl_hip_pitch"/>
    <position class="quadruped" name="hl_knee" joint="hl_knee"/>
    <position class="quadruped" name="hr_hip_roll" joint="hr_hip_roll"/>
    <position class="quadruped" name="hr_hip_pitch" joint="hr_hip_pitch"/>
    <position class="quadruped" name="hr_knee" joint="hr_knee"/>
  </actuator>

  <sensor>
    <!-- touch = sum of contact normal forces inside the site's zone (the foot sphere), in N -->
    <touch name="fl_touch" site="fl_touch"/>
    <touch name="fr_touch" site="fr_touch"/>
    <touch name="hl_touch" site="hl_touch"/>
    <touch name="hr_touch" site="hr_touch"/>
  </sensor>

  <keyframe>
    <!-- crouched stand: hip 0.4, knee 0.8, each foot straight below its hip; torso height = foot radius
         0.012 + 2 * 0.06 * cos(0.4) -->
    <key name="stand" qpos="0 0 0.12253 1 0 0 0  0 0.4 0.8  0 0.4 0.8  0 0.4 0.8  0 0.4 0.8"
         ctrl="0 0.4 0.8  0 0.4 0.8  0 0.4 0.8  0 0.4 0.8"/>
  </keyframe>
</mujoco>
