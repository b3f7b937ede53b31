<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="oscillator" guid="{60a2fb94-0953-9e13-f9ec-8b6724925e12}" description="Damped harmonic oscillator load: m x&apos;&apos; = k (x0 - x) - b x&apos; - F, integrated exactly (matrix exponential) over each communication step" author="muscle-mass project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="oscillator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="2" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/N">
      <BaseUnit m="-1" s="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes, resets and state restores"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logCalls" description="A trace of every FMI function call"/>
    <Category name="logAll" description="All categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="force" valueReference="0" description="Force applied to the mass by the muscle (tension positive, pulls towards smaller position)" causality="input" variability="continuous">
      <Real unit="N" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="position" valueReference="1" description="Position of the mass = the muscle length it imposes" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="velocity" valueReference="2" description="Velocity of the mass" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="acceleration" valueReference="3" description="Acceleration (k (x0 - x) - b v - F) / m (direct feedthrough of force)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="mass" valueReference="10" description="Oscillator mass m; used unless use_scaling" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="1e-9" max="1000000.0" start="0.005579692391252041"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="stiffness" valueReference="11" description="Spring stiffness k; used unless use_scaling" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/m" min="0.0" max="1000000000000.0" start="0.19499268108549628"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="damping" valueReference="12" description="Damping coefficient b; used unless use_scaling" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" min="0.0" max="1000000000.0" start="0.06596966511973756"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="rest_length" valueReference="13" description="Position x0 at which the spring is unloaded; used unless use_scaling" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="-1000.0" max="1000.0" start="0.026123"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="initial_position" valueReference="14" description="Position at the start time (absolute, not scaled)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-1000.0" max="1000.0" start="0.02"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="initial_velocity" valueReference="15" description="Velocity at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="use_scaling" valueReference="20" description="If true, m, k, b and x0 are computed from scale, c1, c2, c3, f_d, optimal_length and max_isometric_force (spec section 4) and mass/stiffness/damping/rest_length are ignored" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="scale" valueReference="21" description="Geometric length scale s: m, k, b and x0 scale with s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="c1" valueReference="22" description="Frequency factor c1 (Table 2.3): k = m (2 pi c1 f_d)^2, b = 4 pi m c1 f_d" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="1.0941"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="c2" valueReference="23" description="Mass factor c2 (Table 2.3): m = c2 F0_root s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/N" min="1e-6" max="1000000.0" start="0.789365"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="c3" valueReference="24" description="Rest-length factor c3 (Table 2.3): x0 = c3 l0_root s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-1000.0" max="1000.0" start="1.30615"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="f_d" valueReference="25" description="Design frequency f_d (Table 2.3); tunes k and b only" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0.0" max="1000000.0" start="0.859938"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="optimal_length" valueReference="26" description="Root-scale muscle optimal length l0 used by use_scaling" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-6" max="10.0" start="0.02"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="max_isometric_force" valueReference="27" description="Root-scale maximum isometric force F0 used by use_scaling" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="1e-6" max="1000000000.0" start="0.007068583470577035"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="effective_mass" valueReference="30" description="Mass in use" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="effective_stiffness" valueReference="31" description="Stiffness in use" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="N/m"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="effective_damping" valueReference="32" description="Damping in use" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="N.s/m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="effective_rest_length" valueReference="33" description="Rest length in use" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="" dependenciesKind=""/>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="1" dependenciesKind="dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
