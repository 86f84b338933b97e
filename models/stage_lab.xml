<!--
  A lab's linear stage as its own engineer would write the MJCF, knowing nothing of the suite:
  MuJoCo's default solver and friction settings (no solreffriction: frictionloss is MuJoCo's
  soft default constraint), a 1 ms timestep (MuJoCo's default is 2 ms), travel
  from 0 at the home switch to 0.3 m, the amplifier's +-10 V input range, and names of its
  own (axis "table_x", motor "table_amp", a part on a vacuum chuck, a camera site).

  The numbers are of a mid-size iron-core stage (assumptions): table 9 kg + chuck 2.5 kg +
  part 0.5 kg = M = 12 kg; viscous damping 18 N s/m (B = 1.5 /s); dry friction 4.8 N
  (A = 0.4 m/s^2); force constant with amplifier 48 N/V (E = 4.0 m/s^2/V, more than twice
  the paper's 1.55, so that the paper's trajectory asks for small commands).

  `gantry-suite init models/stage_lab.xml` reads all of it from the compiled model and
  writes a scenario that runs as it is (tests/any_stage.rs).
-->
<mujoco model="lab_stage">
  <option timestep="0.001"/>
  <worldbody>
    <geom name="granite" type="box" pos="0.15 0 -0.05" size="0.3 0.12 0.04" rgba="0.3 0.3 0.32 1"/>
    <body name="table" pos="0 0 0">
      <joint name="table_x" type="slide" axis="1 0 0" range="0 0.3" damping="18" frictionloss="4.8"/>
      <inertial pos="0 0 0" mass="9" diaginertia="0.05 0.05 0.08"/>
      <geom name="table_plate" type="box" size="0.08 0.07 0.012" contype="0" conaffinity="0" rgba="0.25 0.45 0.7 1"/>
      <body name="chuck" pos="0 0 0.022">
        <inertial pos="0 0 0" mass="2.5" diaginertia="0.004 0.004 0.006"/>
        <geom name="chuck_body" type="cylinder" size="0.05 0.01" contype="0" conaffinity="0" rgba="0.6 0.6 0.62 1"/>
        <body name="part" pos="0 0 0.015">
          <inertial pos="0 0 0" mass="0.5" diaginertia="0.0002 0.0002 0.0003"/>
          <geom name="part_blank" type="box" size="0.02 0.02 0.005" contype="0" conaffinity="0" rgba="0.8 0.7 0.3 1"/>
          <site name="camera_mark" pos="0 0 0.006" size="0.003"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="table_amp" joint="table_x" gear="48" ctrlrange="-10 10"/>
  </actuator>
</mujoco>
