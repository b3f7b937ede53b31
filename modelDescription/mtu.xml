<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="mtu" guid="{bb9ef79c-0cdb-228d-687a-32cadc37d21c}" description="Mass-enhanced Hill-type muscle-tendon unit (Ross thesis, MODEL_SPEC sections 5-8) with a prescribed MTU length: N point masses and Hill segments, optional series tendon and history element, energy bookkeeping and six metabolic cost models; error-controlled integration (parameter integrator: auto, radau5, rodas4, dopri5)" author="muscle-mass project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="mtu" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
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
    <Unit name="s">
      <BaseUnit s="1"/>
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
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="excitation" valueReference="0" description="Neural excitation u in [0, 1], held constant over a step (a change restarts the integrator)" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="mtu_length" valueReference="1" description="Position of the moving end = MTU length (the muscle length without a tendon); interpolated with input derivatives up to order 2, or from the last three values without them" causality="input" variability="continuous">
      <Real unit="m" min="0.0" max="100.0" start="0.0403"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="force" valueReference="10" description="Tension at the moving end F_end (spec section 5; the tendon force with a tendon)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="muscle_length" valueReference="11" description="Length of the muscle belly (position of mass N, sum of the segments)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="muscle_velocity" valueReference="12" description="Velocity of the muscle belly&apos;s end (negative when shortening)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tendon_length" valueReference="13" description="Tendon length (0 without a tendon)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="activation" valueReference="14" description="Activation a" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="work" valueReference="15" description="Cumulative mechanical work done by the MTU on its end, integral of -F dl" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="kinetic_energy" valueReference="16" description="Kinetic energy of the point masses" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="elastic_energy" valueReference="17" description="Elastic energy: passive elements plus the tendon" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="dissipated_energy" valueReference="18" description="Cumulative energy dissipated by damping" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="ce_work" valueReference="19" description="Cumulative work of the contractile elements (W_CE = work + dK + dU + dissipated)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="probe_position" valueReference="20" description="Position of point mass probe_index from the fixed end" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="probe_velocity" valueReference="21" description="Velocity of point mass probe_index" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="probe_acceleration" valueReference="22" description="Acceleration of point mass probe_index" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="heat_rate_b04" valueReference="100" description="heat rate H of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="metabolic_rate_b04" valueReference="101" description="metabolic rate E = H + Wdot of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="metabolic_rate_abs_b04" valueReference="102" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="metabolic_energy_b04" valueReference="103" description="cumulative metabolic energy, integral of E of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="metabolic_energy_abs_b04" valueReference="104" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="heat_rate_h06" valueReference="110" description="heat rate H of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="metabolic_rate_h06" valueReference="111" description="metabolic rate E = H + Wdot of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="metabolic_rate_abs_h06" valueReference="112" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="metabolic_energy_h06" valueReference="113" description="cumulative metabolic energy, integral of E of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="metabolic_energy_abs_h06" valueReference="114" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="heat_rate_lw05" valueReference="120" description="heat rate H of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="metabolic_rate_lw05" valueReference="121" description="metabolic rate E = H + Wdot of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="metabolic_rate_abs_lw05" valueReference="122" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="metabolic_energy_lw05" valueReference="123" description="cumulative metabolic energy, integral of E of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="metabolic_energy_abs_lw05" valueReference="124" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="heat_rate_ma97" valueReference="130" description="heat rate H of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="metabolic_rate_ma97" valueReference="131" description="metabolic rate E = H + Wdot of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="metabolic_rate_abs_ma97" valueReference="132" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="metabolic_energy_ma97" valueReference="133" description="cumulative metabolic energy, integral of E of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="metabolic_energy_abs_ma97" valueReference="134" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="heat_rate_u03" valueReference="140" description="heat rate H of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="metabolic_rate_u03" valueReference="141" description="metabolic rate E = H + Wdot of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="metabolic_rate_abs_u03" valueReference="142" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="metabolic_energy_u03" valueReference="143" description="cumulative metabolic energy, integral of E of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="metabolic_energy_abs_u03" valueReference="144" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="heat_rate_u10" valueReference="150" description="heat rate H of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="metabolic_rate_u10" valueReference="151" description="metabolic rate E = H + Wdot of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="metabolic_rate_abs_u10" valueReference="152" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="metabolic_energy_u10" valueReference="153" description="cumulative metabolic energy, integral of E of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="metabolic_energy_abs_u10" valueReference="154" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="preset" valueReference="200" description="Name of a TOML preset in resources/presets/ (fibre_bundle_fast, fibre_bundle_slow, rat_plantaris); parameters set by the master override it" causality="parameter" variability="fixed" initial="exact">
      <String start="rat_plantaris"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="curves" valueReference="201" description="TOML curve set: empty = the thesis curves; a file in resources/curves/ (e.g. thesis.toml); or an absolute path" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="fibre_type" valueReference="202" description="Fibre type &quot;fast&quot; or &quot;slow&quot; (selects the metabolic constants)" causality="parameter" variability="fixed" initial="exact">
      <String start="fast"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="integrator" valueReference="203" description="Integration method: auto (the default; under the prescribed MTU length it is Radau IIA), radau5 (Radau IIA, the reference), rodas4 (Rosenbrock RODAS4, one LU per step) or dopri5 (explicit Dormand-Prince 5(4), for the massless model only: it crawls on a stiff chain)" causality="parameter" variability="fixed" initial="exact">
      <String start="auto"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="n_masses" valueReference="210" description="Number of point masses N; 0 = massless root model" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="256" start="16"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="scale" valueReference="211" description="Geometric length scale s (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="optimal_length" valueReference="212" description="Optimal length l0 at the root scale (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="10.0" start="0.0403"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="max_isometric_stress" valueReference="213" description="Maximum isometric stress sigma0 (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="1000.0" max="10000000.0" start="365833.6602451839"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="density" valueReference="214" description="Muscle density rho (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="100.0" max="100000.0" start="1060.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="aspect_ratio" valueReference="215" description="Aspect ratio l0 / diameter (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.1" max="10000.0" start="9.7687138541293"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="max_strain_rate" valueReference="216" description="Maximum strain rate edot0 (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.01" max="1000.0" start="5.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="tau_act" valueReference="217" description="Activation time constant tau_act (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0001" max="10.0" start="0.033"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="beta" valueReference="218" description="Deactivation ratio beta in (0, 1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1.0" start="0.6"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="damping" valueReference="219" description="Non-dimensional parallel damping d" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="tendon" valueReference="220" description="Series tendon (spec section 6; needs n_masses &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="tendon_slack_length" valueReference="221" description="Tendon slack length at the root scale (&gt; 0; scales with s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="10.0" start="0.02"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="tendon_stiffness_factor" valueReference="222" description="Tendon stiffness factor k_t (&gt; 0; scales the strain axis)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="history_effects" valueReference="223" description="History-dependent force enhancement and depression (spec section 7; massless model only)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="added_mass" valueReference="224" description="Added mass (Chapter 4), absolute" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="added_mass_index" valueReference="225" description="Point mass carrying lumped added mass, 1-based from the fixed end (9 of 16 = 56 %)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="256" start="9"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="added_mass_distributed" valueReference="226" description="Spread the added mass evenly over all point masses" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="probe_index" valueReference="230" description="Point mass followed by the probe outputs, 1-based from the fixed end; 0 = mass N (the muscle&apos;s moving end)" causality="parameter" variability="tunable" initial="exact">
      <Integer min="0" max="256" start="0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="initial_activation" valueReference="231" description="Activation at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="metabolics" valueReference="232" description="Integrate the six metabolic cost models (false: faster, metabolic outputs NaN)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="metabolic_heat_floor" valueReference="233" description="OpenSim&apos;s 1 W/kg minimum heat rate (off = the thesis)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="metabolic_no_negative_power" valueReference="234" description="Raise the heat rate so that E &gt;= 0 (OpenSim option; off = the thesis)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="muscle_mass" valueReference="300" description="Muscle mass m_m at the scale (without added mass)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="max_isometric_force" valueReference="301" description="Maximum isometric force F0 at the scale" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="scaled_optimal_length" valueReference="302" description="Optimal length at the scale, s l0" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="scaled_tendon_slack_length" valueReference="303" description="Tendon slack length at the scale" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="" dependenciesKind=""/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
      <Unknown index="7" dependencies="" dependenciesKind=""/>
      <Unknown index="8" dependencies="" dependenciesKind=""/>
      <Unknown index="9" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
      <Unknown index="13" dependencies="" dependenciesKind=""/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
      <Unknown index="25" dependencies="" dependenciesKind=""/>
      <Unknown index="26" dependencies="" dependenciesKind=""/>
      <Unknown index="27" dependencies="" dependenciesKind=""/>
      <Unknown index="28" dependencies="" dependenciesKind=""/>
      <Unknown index="29" dependencies="" dependenciesKind=""/>
      <Unknown index="30" dependencies="" dependenciesKind=""/>
      <Unknown index="31" dependencies="" dependenciesKind=""/>
      <Unknown index="32" dependencies="" dependenciesKind=""/>
      <Unknown index="33" dependencies="" dependenciesKind=""/>
      <Unknown index="34" dependencies="" dependenciesKind=""/>
      <Unknown index="35" dependencies="" dependenciesKind=""/>
      <Unknown index="36" dependencies="" dependenciesKind=""/>
      <Unknown index="37" dependencies="" dependenciesKind=""/>
      <Unknown index="38" dependencies="" dependenciesKind=""/>
      <Unknown index="39" dependencies="" dependenciesKind=""/>
      <Unknown index="40" dependencies="" dependenciesKind=""/>
      <Unknown index="41" dependencies="" dependenciesKind=""/>
      <Unknown index="42" dependencies="" dependenciesKind=""/>
      <Unknown index="43" dependencies="" dependenciesKind=""/>
      <Unknown index="44" dependencies="" dependenciesKind=""/>
      <Unknown index="45" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
