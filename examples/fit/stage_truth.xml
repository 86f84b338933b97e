<!--
  The example stage of examples/fit/: models/gantry.xml with another Y axis, the "hardware"
  whose recordings the fit is tried on (README, "Fit the twin to your stage"). Against the
  paper's gantry: Y carriage 17 kg (15), damping 19 N s/m (16), frictionloss 5.2 N (4.6).
  Its other non-default values (Stribeck friction, dead-zone, cogging, delay, noise) are
  in stage_truth.toml.
-->
<!--
  Biaxial Anorad HERC-510-510 X-Y gantry (the paper's Fig. 3), rigid-body model.

  Plant of the paper, eq. (1), per axis:  x'' = E*w - B*x' - A*S_f(x') + f_u,  w = motor voltage.
  In MuJoCo a slide joint of effective mass M with damping = B*M, frictionloss = A*M and a
  motor with gear = E*M and ctrl = w gives  M*x'' = gear*w - damping*x' - (dry friction)
  which is (1) divided by M. MuJoCo's dry friction is a constraint (sliding force exactly
  frictionloss, a soft stiction below breakaway), not the controller's assumed
  S_f = (2/pi)*atan(900 x'); the difference belongs to f_u, which is the point of validating.

  The ground truth theta = [B, A, m_r, m_r*b_r, m_l, m_l*b_l] is never typed in: the harness
  reads M (dof_M0), damping, frictionloss and gear from the compiled model and combines them
  with the scenario's dead-zone. For this file and dead-zone (36) it gives eq. (37).

  Names the harness resolves: joints "x", "y"; actuators "x_motor", "y_motor".
-->
<mujoco model="anorad_xy_gantry">
  <!-- The harness overrides timestep = Ts / substeps (Ts = 0.2 ms, the paper's dSPACE period);
       0.2 ms here is one substep per control period.
       Euler: MuJoCo's Euler integrates dof damping implicitly, which is exact enough for the
       linear viscous term at any step (B*dt = 1.6e-4 here), and it is the cheapest integrator
       (RK4 would evaluate the friction constraint four times per step, implicitfast adds
       actuator-velocity derivatives that a motor with fixed gain does not have).
       Gravity is along -z and does no work on the horizontal x and y slides. -->
  <option timestep="0.0002" integrator="Euler" gravity="0 0 -9.81">
    <!-- Contacts off: nothing touches in a gantry model, and contact detection is pure cost. -->
    <flag contact="disable"/>
  </option>

  <compiler angle="radian" inertiafromgeom="false"/>

  <default>
    <!-- Visual-only geoms: no collision, no mass (inertia comes from <inertial>). -->
    <geom contype="0" conaffinity="0" mass="0"/>
    <!-- solreffriction 0.4 ms: MuJoCo's dry friction is a soft constraint, so below breakaway a
         carriage creeps. Measured at 94 % of breakaway with a 0.2 ms step: 0.23 mm/s with the
         default solref, 46 um/s with 4 ms, 4.6 um/s with 0.4 ms. At um precision creep matters,
         so the stiffest value that stays stable is used: MuJoCo needs timeconst >= 2*timestep,
         and 0.4 ms = 2 x 0.2 ms at one substep (and more than that at 2 or 4 substeps).
         Travel 0.51 m per axis (HERC-510-510), centred on trajectory (35)'s midpoint
         0.21 m: range [0.21 - 0.255, 0.21 + 0.255]. -->
    <joint type="slide" limited="true" range="-0.045 0.465" armature="0" solreffriction="0.0004 1"/>
  </default>

  <worldbody>
    <!-- Granite base: fixed to the world. -->
    <geom name="base" type="box" pos="0.21 0.21 -0.05" size="0.45 0.45 0.04" rgba="0.3 0.3 0.32 1"/>

    <!-- X carriage: the cross beam that carries the Y axis. Moving mass of the X stage itself
         25 kg (assumption: beam, X forcers, bearings; the paper identifies only Y). -->
    <body name="x_carriage" pos="0 0 0">
      <joint name="x" axis="1 0 0"
             damping="45"
             frictionloss="9"/>
      <!-- X axis parameters (assumptions of the same kind as Y's, documented in the README):
           M_x = 25 + 20 = 45 kg (X stage + Y carriage + load); B_x = 1.0 /s -> damping 45 N s/m;
           A_x = 0.2 m/s^2 -> frictionloss 9 N; E_x = 1.2 m/s^2/V -> gear 54 N/V (motor below). -->
      <inertial pos="0 0.21 0" mass="25" diaginertia="0.6 0.05 0.6"/>
      <geom name="x_beam" type="box" pos="0 0.21 0" size="0.04 0.3 0.03" rgba="0.6 0.6 0.65 1"/>

      <!-- Y carriage: 17 kg here (the example stage: 2 kg heavier than the paper's). -->
      <body name="y_carriage" pos="0 0 0.06">
        <joint name="y" axis="0 1 0"
               damping="19"
               frictionloss="5.2"/>
        <!-- Y axis, from the paper's identified values with the 5 kg load on (Section IV):
             M_y = 15 + 5 = 20 kg; B = 0.8 /s -> damping 16 N s/m; A = 0.23 m/s^2 ->
             frictionloss 4.6 N; E = 1.55 m/s^2/V -> gear 31 N/V (motor below). -->
        <inertial pos="0 0 0" mass="17" diaginertia="0.08 0.08 0.12"/>
        <geom name="y_plate" type="box" size="0.08 0.08 0.02" rgba="0.2 0.45 0.8 1"/>

        <!-- The paper's 5 kg test load, its own body fixed on the Y carriage (no joint). -->
        <body name="load" pos="0 0 0.05">
          <inertial pos="0 0 0" mass="5" diaginertia="0.02 0.02 0.02"/>
          <geom name="load_block" type="box" size="0.05 0.05 0.03" rgba="0.8 0.5 0.2 1"/>
          <!-- Tool point: where contour and cross-axis errors are measured. -->
          <site name="tool" pos="0 0 0.03" size="0.005"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- ctrl = motor voltage w (V). gear = E*M: force = gear*ctrl (N). No ctrl limit: the
         paper's amplifier range is not stated and its inputs stay within a few volts. -->
    <motor name="x_motor" joint="x" gear="54" ctrllimited="false"/>
    <motor name="y_motor" joint="y" gear="31" ctrllimited="false"/>
  </actuator>
</mujoco>
