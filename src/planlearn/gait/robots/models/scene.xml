<!-- The gait arena: floor, light, and a visual line at x = 0.5 m marking the 50 cm target. -->
<mujoco model="biped_scene">
  <include file="biped.xml"/>

  <!-- 5 ms step with the implicit-in-velocity integrator: the servo damping and armature make the joints
       stiff-but-slow, which implicitfast integrates stably; tests/test_biped_model.py checks it. -->
  <option timestep="0.005" integrator="implicitfast" cone="pyramidal" iterations="30" ls_iterations="10"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3"/>
    <global azimuth="120" elevation="-20"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.8 0.8 0.8" rgb2="0.7 0.7 0.7" width="300"
             height="300" mark="edge" markrgb="0.5 0.5 0.5"/>
    <material name="grid" texture="grid" texrepeat="20 20" texuniform="true"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 2" dir="0 0 -1" directional="true"/>
    <!-- floor: contact bit 1, touches both legs (2, 4) and the upper body (8); friction of a rubber pad
         on a hard floor -->
    <geom name="floor" type="plane" size="3 3 0.05" material="grid" contype="1" conaffinity="14"
          friction="0.9 0.005 0.0001"/>
    <!-- the 50 cm target: visual only -->
    <geom name="target_line" type="box" size="0.002 0.3 0.0005" pos="0.5 0 0.0005" rgba="0.9 0.1 0.1 1"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
