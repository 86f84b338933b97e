<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="pd3"
  instantiationToken="{0c5e8d27-91a4-4f3b-b6d2-7e4a19c05f83}"
  description="A PD with acceleration feed-forward (rust-ctrl's PD): the gantry suite's FMI 3.0 test FMU"
  generationTool="gantry-suite (examples/fmu/pd3)"
  variableNamingConvention="flat">
  <CoSimulation
    modelIdentifier="pd3"
    canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="false"
    canSerializeFMUState="false"
    providesIntermediateUpdate="false"
    hasEventMode="false"/>
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.0002"/>
  <ModelVariables>
    <Float64 name="time" valueReference="12" causality="independent" variability="continuous" description="simulation time (s)"/>
    <Float64 name="x_d" valueReference="0" causality="input" variability="continuous" start="0.0" description="desired position (m)"/>
    <Float64 name="v_d" valueReference="1" causality="input" variability="continuous" start="0.0" description="desired velocity (m/s)"/>
    <Float64 name="a_d" valueReference="2" causality="input" variability="continuous" start="0.0" description="desired acceleration (m/s2)"/>
    <Float64 name="x" valueReference="3" causality="input" variability="continuous" start="0.0" description="measured position (m)"/>
    <Float64 name="v" valueReference="4" causality="input" variability="continuous" start="0.0" description="measured velocity (m/s)"/>
    <Float64 name="u" valueReference="5" causality="output" variability="continuous" initial="calculated" description="command (V)"/>
    <Float64 name="k_p" valueReference="6" causality="parameter" variability="fixed" start="10000.0" description="proportional gain (1/s2)"/>
    <Float64 name="k_d" valueReference="7" causality="parameter" variability="fixed" start="200.0" description="derivative gain (1/s)"/>
    <Float64 name="k_ff" valueReference="8" causality="parameter" variability="fixed" start="1.0" description="acceleration feed-forward (1)"/>
    <Float64 name="e_n" valueReference="9" causality="parameter" variability="fixed" start="1.55" description="nominal input gain (m/s2/V)"/>
    <Float64 name="fail_at" valueReference="10" causality="parameter" variability="fixed" start="-1.0" description="test: doStep fails from this time on (s; -1 never)"/>
    <Float64 name="nan_at" valueReference="11" causality="parameter" variability="fixed" start="-1.0" description="test: the output is NaN from this time on (s; -1 never)"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="5" dependencies="0 1 2 3 4" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="5"/>
  </ModelStructure>
</fmiModelDescription>
