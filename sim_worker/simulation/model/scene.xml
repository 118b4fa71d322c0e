<!--
  StrideLab scene: the NAO of nao.xml on a flat floor (what every trial walks on). Physics options are
  the scene's; see README.md beside this file.
-->
<mujoco model="stridelab-nao-scene">
  <include file="nao.xml"/>

  <!-- dt 2 ms, implicitfast (back-EMF damping integrated implicitly), pyramidal friction cones -->
  <option timestep="0.002" integrator="implicitfast" cone="pyramidal"/>
  <size memory="4M"/>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.45 0.3" rgb2="0.25 0.4 0.25" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <!-- the floor meets every robot geom (contype 1 / conaffinity 1 against the robot's 2 / 1) -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="1"/>
  </worldbody>
</mujoco>
