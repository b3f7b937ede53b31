<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="oscillator" instantiationToken="{8ed56444-b22a-0a7a-0dfa-d42a41ce2694}" description="Damped harmonic oscillator load: m x&apos;&apos; = k (x0 - x) - b x&apos; - F, integrated exactly (matrix exponential) over each communication step" author="muscle-mass project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi3-slave 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="oscillator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000.0"/>
    </Unit>
    <Unit name="kg/N">
      <BaseUnit m="-1" s="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
      <DisplayUnit name="cm" factor="100.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000.0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes, resets and state restores"/>
    <Category name="logStatusWarning" description="Messages with status fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi3Discard"/>
    <Category name="logStatusError" description="Messages with status fmi3Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi3Fatal"/>
    <Category name="logCalls" description="A trace of every FMI function call"/>
    <Category name="logAll" description="All categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="34" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="force" valueReference="0" description="Force applied to the mass by the muscle (tension positive, pulls towards smaller position)" causality="input" variability="continuous" unit="N" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    <Float64 name="position" valueReference="1" description="Position of the mass = the muscle length it imposes" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="velocity" valueReference="2" description="Velocity of the mass" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="acceleration" valueReference="3" description="Acceleration (k (x0 - x) - b v - F) / m (direct feedthrough of force)" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="mass" valueReference="10" description="Oscillator mass m; used unless use_scaling" causality="parameter" variability="tunable" initial="exact" unit="kg" min="1e-9" max="1000000.0" start="0.005579692391252041"/>
    <Float64 name="stiffness" valueReference="11" description="Spring stiffness k; used unless use_scaling" causality="parameter" variability="tunable" initial="exact" unit="N/m" min="0.0" max="1000000000000.0" start="0.19499268108549628"/>
    <Float64 name="damping" valueReference="12" description="Damping coefficient b; used unless use_scaling" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" min="0.0" max="1000000000.0" start="0.06596966511973756"/>
    <Float64 name="rest_length" valueReference="13" description="Position x0 at which the spring is unloaded; used unless use_scaling" causality="parameter" variability="tunable" initial="exact" unit="m" min="-1000.0" max="1000.0" start="0.026123"/>
    <Float64 name="initial_position" valueReference="14" description="Position at the start time (absolute, not scaled)" causality="parameter" variability="fixed" initial="exact" unit="m" min="-1000.0" max="1000.0" start="0.02"/>
    <Float64 name="initial_velocity" valueReference="15" description="Velocity at the start time" causality="parameter" variability="fixed" initial="exact" unit="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    <Boolean name="use_scaling" valueReference="20" description="If true, m, k, b and x0 are computed from scale, c1, c2, c3, f_d, optimal_length and max_isometric_force (spec section 4) and mass/stiffness/damping/rest_length are ignored" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="scale" valueReference="21" description="Geometric length scale s: m, k, b and x0 scale with s" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.001" max="1000.0" start="1.0"/>
    <Float64 name="c1" valueReference="22" description="Frequency factor c1 (Table 2.3): k = m (2 pi c1 f_d)^2, b = 4 pi m c1 f_d" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1000.0" start="1.0941"/>
    <Float64 name="c2" valueReference="23" description="Mass factor c2 (Table 2.3): m = c2 F0_root s" causality="parameter" variability="fixed" initial="exact" unit="kg/N" min="1e-6" max="1000000.0" start="0.789365"/>
    <Float64 name="c3" valueReference="24" description="Rest-length factor c3 (Table 2.3): x0 = c3 l0_root s" causality="parameter" variability="fixed" initial="exact" unit="1" min="-1000.0" max="1000.0" start="1.30615"/>
    <Float64 name="f_d" valueReference="25" description="Design frequency f_d (Table 2.3); tunes k and b only" causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0.0" max="1000000.0" start="0.859938"/>
    <Float64 name="optimal_length" valueReference="26" description="Root-scale muscle optimal length l0 used by use_scaling" causality="parameter" variability="fixed" initial="exact" unit="m" min="1e-6" max="10.0" start="0.02"/>
    <Float64 name="max_isometric_force" valueReference="27" description="Root-scale maximum isometric force F0 used by use_scaling" causality="parameter" variability="fixed" initial="exact" unit="N" min="1e-6" max="1000000000.0" start="0.007068583470577035"/>
    <Float64 name="effective_mass" valueReference="30" description="Mass in use" causality="calculatedParameter" variability="tunable" initial="calculated" unit="kg"/>
    <Float64 name="effective_stiffness" valueReference="31" description="Stiffness in use" causality="calculatedParameter" variability="tunable" initial="calculated" unit="N/m"/>
    <Float64 name="effective_damping" valueReference="32" description="Damping in use" causality="calculatedParameter" variability="tunable" initial="calculated" unit="N.s/m"/>
    <Float64 name="effective_rest_length" valueReference="33" description="Rest length in use" causality="calculatedParameter" variability="tunable" initial="calculated" unit="m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies="0" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
  </ModelStructure>
</fmiModelDescription>
