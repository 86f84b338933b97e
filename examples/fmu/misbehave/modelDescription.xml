<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="misbehave"
  guid="{0c7e5d2a-91b4-4f3e-8a6d-5e2b7c9f1a30}"
  description="A PD with acceleration feed-forward (rust-ctrl's PD): the gantry suite's test FMU that misbehaves on purpose"
  generationTool="gantry-suite (examples/fmu/misbehave)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="misbehave"
    canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"/>
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.0002"/>
  <ModelVariables>
    <ScalarVariable name="x_d" valueReference="0" causality="input" variability="continuous" description="desired position (m)"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="v_d" valueReference="1" causality="input" variability="continuous" description="desired velocity (m/s)"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="a_d" valueReference="2" causality="input" variability="continuous" description="desired acceleration (m/s2)"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="3" causality="input" variability="continuous" description="measured position (m)"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="4" causality="input" variability="continuous" description="measured velocity (m/s)"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="5" causality="output" variability="continuous" initial="calculated" description="command (V)"><Real/></ScalarVariable>
    <ScalarVariable name="k_p" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="proportional gain (1/s2)"><Real start="10000.0"/></ScalarVariable>
    <ScalarVariable name="k_d" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="derivative gain (1/s)"><Real start="200.0"/></ScalarVariable>
    <ScalarVariable name="k_ff" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="acceleration feed-forward (1)"><Real start="1.0"/></ScalarVariable>
    <ScalarVariable name="e_n" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="nominal input gain (m/s2/V)"><Real start="1.55"/></ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="test: doStep fails from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
    <ScalarVariable name="nan_at" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="test: the output is NaN from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
    <ScalarVariable name="crash_at" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="test: doStep dereferences NULL from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
    <ScalarVariable name="hang_at" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="test: doStep loops forever from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
    <ScalarVariable name="alloc_at" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="test: doStep allocates without bound from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
    <ScalarVariable name="net_at" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="test: doStep opens a TCP socket from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
    <ScalarVariable name="write_at" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="test: doStep writes outside its folders from this time on (s; -1 never)"><Real start="-1.0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1 2 3 4 5" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
