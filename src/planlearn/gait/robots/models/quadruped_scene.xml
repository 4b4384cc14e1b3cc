<!-- The quadruped's arena: floor, light, and a visual line at x = 0.3 m marking its 30 cm target. -->
<mujoco model="quadruped_scene">
  <include file="quadruped.xml"/>

  <!-- the biped's numerics (scene.xml): 5 ms step, implicitfast for the stiff-but-slow servo joints -->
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
    <!-- floor: contact bit 1, touches the legs (2) and the body (4); rubber feet on a hard floor -->
    <geom name="floor" type="plane" size="3 3 0.05" material="grid" contype="1" conaffinity="6"
          friction="0.9 0.005 0.0001"/>
    <geom name="target_line" type="box" size="0.002 0.3 0.0005" pos="0.3 0 0.0005" rgba="0.9 0.1 0.1 1"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
