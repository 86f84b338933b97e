<!--
  A vertical (Z) axis of one's own: a slide along world z with gravity acting on it, its
  weight 97 % counterbalanced (MuJoCo's body gravcomp = 0.97, as an air cylinder or a
  counterweight does on a real Z stage), so gravity leaves g_a = -0.03 * 9.81 = -0.2943 m/s^2 along
  the axis. The harness reads g_a from the model (summary.json's plant.y.gravity) and puts
  it in the truth: the dead-zone intercepts m_r*b_r and m_l*b_l shift by -g_a, f_N is g_a.

  Carriage 4 kg + tool 1 kg = M = 5 kg; damping 5 N s/m (B = 1.0 /s); dry friction 1.25 N
  (A = 0.25 m/s^2); gear 8 N/V (E = 1.6 m/s^2/V). Travel [-0.05, 0.47] m.
-->
<mujoco model="stage_vertical">
  <option timestep="0.0002" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <compiler angle="radian" inertiafromgeom="false"/>
  <default>
    <geom contype="0" conaffinity="0" mass="0"/>
    <joint solreffriction="0.0004 1"/>
  </default>
  <worldbody>
    <geom name="column" type="box" pos="0.05 0 0.21" size="0.02 0.05 0.3" rgba="0.35 0.35 0.38 1"/>
    <body name="z_carriage" pos="0 0 0" gravcomp="0.97">
      <joint name="z" type="slide" axis="0 0 1" limited="true" range="-0.05 0.47"
             damping="5" frictionloss="1.25"/>
      <inertial pos="0 0 0" mass="4" diaginertia="0.01 0.01 0.01"/>
      <geom name="z_plate" type="box" size="0.04 0.04 0.01" rgba="0.2 0.5 0.7 1"/>
      <body name="spindle" pos="-0.03 0 0" gravcomp="0.97">
        <inertial pos="0 0 0" mass="1" diaginertia="0.002 0.002 0.002"/>
        <geom name="spindle_body" type="cylinder" size="0.015 0.04" rgba="0.8 0.6 0.2 1"/>
        <site name="tip" pos="0 0 -0.05" size="0.003"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="z_drive" joint="z" gear="8" ctrllimited="false"/>
  </actuator>
</mujoco>
