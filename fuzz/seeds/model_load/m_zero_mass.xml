<mujoco model="tiny">
  <option timestep="0.0002"><flag contact="disable"/></option>
  <worldbody>
    <body name="x_carriage">
      <joint name="x" type="slide" axis="1 0 0" range="-0.045 0.465" limited="true"/>
      <inertial pos="0 0 0" mass="25" diaginertia="1 1 1"/>
      <body name="y_carriage">
        <joint name="y" type="slide" axis="0 1 0" range="-0.045 0.465" limited="true" damping="16" frictionloss="4.6"/>
        <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="x_motor" joint="x" gear="54"/>
    <motor name="y_motor" joint="y" gear="31"/>
  </actuator>
</mujoco>
