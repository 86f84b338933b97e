<mujoco model="spring_on_y">
  <option timestep="0.0002"><flag contact="disable"/></option>
  <worldbody>
    <body name="y_carriage">
      <joint name="y" type="slide" axis="0 1 0" range="-0.045 0.465" limited="true" damping="16" frictionloss="4.6" stiffness="100"/>
      <inertial pos="0 0 0" mass="20" diaginertia="1 1 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="y_motor" joint="y" gear="31"/>
  </actuator>
</mujoco>
