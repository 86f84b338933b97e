<!--
  A single-axis linear stage of one's own: the worked example of the README's "Your own
  gantry". Nothing in it uses the suite's default names: the slide is "carriage_slide", its
  motor "linear_drive", the test load "fixture", and it has no X axis. A scenario names them
  in its [plant] table (`gantry-suite init models/stage_1axis.xml` writes one).

  The numbers are of a small ironless linear-motor stage (assumptions, chosen to differ from
  the Anorad gantry's): carriage 7 kg + fixture 3 kg = M = 10 kg; viscous damping 12 N s/m
  (B = 1.2 /s); dry friction 3.5 N (A = 0.35 m/s^2); force constant with amplifier
  20 N/V (E = 2.0 m/s^2/V). The harness reads them from the compiled model as it does for
  models/gantry.xml: with the paper's dead-zone (36),
    theta = [1.2, 0.35, 1.8, 2.16, 2.0, -2.0].
  Travel 0.52 m, [-0.05, 0.47], wide enough for trajectory (35)'s [-0.026, 0.446] m.
  The slide runs along world x (any direction works; a tilted one brings gravity in).
-->
<mujoco model="stage_1axis">
  <option timestep="0.0002" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <compiler angle="radian" inertiafromgeom="false"/>
  <default>
    <geom contype="0" conaffinity="0" mass="0"/>
    <joint solreffriction="0.0004 1"/>
  </default>
  <worldbody>
    <geom name="bed" type="box" pos="0.21 0 -0.03" size="0.35 0.06 0.02" rgba="0.35 0.35 0.38 1"/>
    <body name="carriage" pos="0 0 0">
      <joint name="carriage_slide" type="slide" axis="1 0 0" limited="true" range="-0.05 0.47"
             damping="12" frictionloss="3.5"/>
      <inertial pos="0 0 0" mass="7" diaginertia="0.02 0.02 0.03"/>
      <geom name="carriage_plate" type="box" size="0.06 0.05 0.01" rgba="0.2 0.5 0.7 1"/>
      <body name="fixture" pos="0 0 0.03">
        <inertial pos="0 0 0" mass="3" diaginertia="0.005 0.005 0.005"/>
        <geom name="fixture_block" type="box" size="0.03 0.03 0.02" rgba="0.8 0.6 0.2 1"/>
        <site name="probe" pos="0 0 0.02" size="0.004"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="linear_drive" joint="carriage_slide" gear="20" ctrllimited="false"/>
  </actuator>
</mujoco>
