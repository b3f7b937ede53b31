<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="mtu" instantiationToken="{c5def46c-3c69-5df9-a27c-fbae12f98a51}" description="Mass-enhanced Hill-type muscle-tendon unit (Ross thesis, MODEL_SPEC sections 5-8) with a prescribed MTU length: N point masses and Hill segments, optional series tendon and history element, energy bookkeeping and six metabolic cost models; error-controlled integration (parameter integrator: auto, radau5, rodas4, dopri5)" author="muscle-mass project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi3-slave 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="mtu" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
      <DisplayUnit name="mJ" factor="1000.0"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="kPa" factor="0.001"/>
      <DisplayUnit name="MPa" factor="1e-6"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="mW" factor="1000.0"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000.0"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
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
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="304" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="excitation" valueReference="0" description="Neural excitation u in [0, 1], held constant over a step (a change restarts the integrator)" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="mtu_length" valueReference="1" description="Position of the moving end = MTU length (the muscle length without a tendon); interpolated with input derivatives up to order 2, or from the last three values without them" causality="input" variability="continuous" unit="m" min="0.0" max="100.0" start="0.0403"/>
    <Float64 name="force" valueReference="10" description="Tension at the moving end F_end (spec section 5; the tendon force with a tendon)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="muscle_length" valueReference="11" description="Length of the muscle belly (position of mass N, sum of the segments)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="muscle_velocity" valueReference="12" description="Velocity of the muscle belly&apos;s end (negative when shortening)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="tendon_length" valueReference="13" description="Tendon length (0 without a tendon)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="activation" valueReference="14" description="Activation a" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="work" valueReference="15" description="Cumulative mechanical work done by the MTU on its end, integral of -F dl" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="kinetic_energy" valueReference="16" description="Kinetic energy of the point masses" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="elastic_energy" valueReference="17" description="Elastic energy: passive elements plus the tendon" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="dissipated_energy" valueReference="18" description="Cumulative energy dissipated by damping" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="ce_work" valueReference="19" description="Cumulative work of the contractile elements (W_CE = work + dK + dU + dissipated)" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="probe_position" valueReference="20" description="Position of point mass probe_index from the fixed end" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_velocity" valueReference="21" description="Velocity of point mass probe_index" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="probe_acceleration" valueReference="22" description="Acceleration of point mass probe_index" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="heat_rate_b04" valueReference="100" description="heat rate H of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_b04" valueReference="101" description="metabolic rate E = H + Wdot of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_abs_b04" valueReference="102" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_energy_b04" valueReference="103" description="cumulative metabolic energy, integral of E of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="metabolic_energy_abs_b04" valueReference="104" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model B04 (Bhargava et al. (2004)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="heat_rate_h06" valueReference="110" description="heat rate H of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_h06" valueReference="111" description="metabolic rate E = H + Wdot of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_abs_h06" valueReference="112" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_energy_h06" valueReference="113" description="cumulative metabolic energy, integral of E of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="metabolic_energy_abs_h06" valueReference="114" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model H06 (Houdijk et al. (2006)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="heat_rate_lw05" valueReference="120" description="heat rate H of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_lw05" valueReference="121" description="metabolic rate E = H + Wdot of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_abs_lw05" valueReference="122" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_energy_lw05" valueReference="123" description="cumulative metabolic energy, integral of E of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="metabolic_energy_abs_lw05" valueReference="124" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model LW05 (Lichtwark &amp; Wilson (2005b)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="heat_rate_ma97" valueReference="130" description="heat rate H of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_ma97" valueReference="131" description="metabolic rate E = H + Wdot of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_abs_ma97" valueReference="132" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_energy_ma97" valueReference="133" description="cumulative metabolic energy, integral of E of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="metabolic_energy_abs_ma97" valueReference="134" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model MA97 (Minetti &amp; Alexander (1997)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="heat_rate_u03" valueReference="140" description="heat rate H of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_u03" valueReference="141" description="metabolic rate E = H + Wdot of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_abs_u03" valueReference="142" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_energy_u03" valueReference="143" description="cumulative metabolic energy, integral of E of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="metabolic_energy_abs_u03" valueReference="144" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model U03 (Umberger et al. (2003)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="heat_rate_u10" valueReference="150" description="heat rate H of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_u10" valueReference="151" description="metabolic rate E = H + Wdot of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_rate_abs_u10" valueReference="152" description="metabolic rate E_abs = H + |Wdot| of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="metabolic_energy_u10" valueReference="153" description="cumulative metabolic energy, integral of E of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="metabolic_energy_abs_u10" valueReference="154" description="cumulative metabolic energy, integral of E_abs of the whole muscle, cost model U10 (Umberger (2010)); NaN when metabolics = false" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <String name="preset" valueReference="200" description="Name of a TOML preset in resources/presets/ (fibre_bundle_fast, fibre_bundle_slow, rat_plantaris); parameters set by the master override it" causality="parameter" variability="fixed" initial="exact">
      <Start value="rat_plantaris"/>
    </String>
    <String name="curves" valueReference="201" description="TOML curve set: empty = the thesis curves; a file in resources/curves/ (e.g. thesis.toml); or an absolute path" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
    <String name="fibre_type" valueReference="202" description="Fibre type &quot;fast&quot; or &quot;slow&quot; (selects the metabolic constants)" causality="parameter" variability="fixed" initial="exact">
      <Start value="fast"/>
    </String>
    <String name="integrator" valueReference="203" description="Integration method: auto (the default; under the prescribed MTU length it is Radau IIA), radau5 (Radau IIA, the reference), rodas4 (Rosenbrock RODAS4, one LU per step) or dopri5 (explicit Dormand-Prince 5(4), for the massless model only: it crawls on a stiff chain)" causality="parameter" variability="fixed" initial="exact">
      <Start value="auto"/>
    </String>
    <Int32 name="n_masses" valueReference="210" description="Number of point masses N; 0 = massless root model" causality="parameter" variability="fixed" initial="exact" min="0" max="256" start="16"/>
    <Float64 name="scale" valueReference="211" description="Geometric length scale s (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.001" max="1000.0" start="1.0"/>
    <Float64 name="optimal_length" valueReference="212" description="Optimal length l0 at the root scale (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0001" max="10.0" start="0.0403"/>
    <Float64 name="max_isometric_stress" valueReference="213" description="Maximum isometric stress sigma0 (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="Pa" min="1000.0" max="10000000.0" start="365833.6602451839"/>
    <Float64 name="density" valueReference="214" description="Muscle density rho (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="kg/m3" min="100.0" max="100000.0" start="1060.0"/>
    <Float64 name="aspect_ratio" valueReference="215" description="Aspect ratio l0 / diameter (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.1" max="10000.0" start="9.7687138541293"/>
    <Float64 name="max_strain_rate" valueReference="216" description="Maximum strain rate edot0 (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1/s" min="0.01" max="1000.0" start="5.0"/>
    <Float64 name="tau_act" valueReference="217" description="Activation time constant tau_act (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0001" max="10.0" start="0.033"/>
    <Float64 name="beta" valueReference="218" description="Deactivation ratio beta in (0, 1]" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.001" max="1.0" start="0.6"/>
    <Float64 name="damping" valueReference="219" description="Non-dimensional parallel damping d" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1000.0" start="0.0"/>
    <Boolean name="tendon" valueReference="220" description="Series tendon (spec section 6; needs n_masses &gt;= 1)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="tendon_slack_length" valueReference="221" description="Tendon slack length at the root scale (&gt; 0; scales with s)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0001" max="10.0" start="0.02"/>
    <Float64 name="tendon_stiffness_factor" valueReference="222" description="Tendon stiffness factor k_t (&gt; 0; scales the strain axis)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.001" max="1000.0" start="1.0"/>
    <Boolean name="history_effects" valueReference="223" description="History-dependent force enhancement and depression (spec section 7; massless model only)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="added_mass" valueReference="224" description="Added mass (Chapter 4), absolute" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0.0" max="1000.0" start="0.0"/>
    <Int32 name="added_mass_index" valueReference="225" description="Point mass carrying lumped added mass, 1-based from the fixed end (9 of 16 = 56 %)" causality="parameter" variability="fixed" initial="exact" min="1" max="256" start="9"/>
    <Boolean name="added_mass_distributed" valueReference="226" description="Spread the added mass evenly over all point masses" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Int32 name="probe_index" valueReference="230" description="Point mass followed by the probe outputs, 1-based from the fixed end; 0 = mass N (the muscle&apos;s moving end)" causality="parameter" variability="tunable" initial="exact" min="0" max="256" start="0"/>
    <Float64 name="initial_activation" valueReference="231" description="Activation at the start time" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Boolean name="metabolics" valueReference="232" description="Integrate the six metabolic cost models (false: faster, metabolic outputs NaN)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Boolean name="metabolic_heat_floor" valueReference="233" description="OpenSim&apos;s 1 W/kg minimum heat rate (off = the thesis)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="metabolic_no_negative_power" valueReference="234" description="Raise the heat rate so that E &gt;= 0 (OpenSim option; off = the thesis)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="muscle_mass" valueReference="300" description="Muscle mass m_m at the scale (without added mass)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg"/>
    <Float64 name="max_isometric_force" valueReference="301" description="Maximum isometric force F0 at the scale" causality="calculatedParameter" variability="fixed" initial="calculated" unit="N"/>
    <Float64 name="scaled_optimal_length" valueReference="302" description="Optimal length at the scale, s l0" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
    <Float64 name="scaled_tendon_slack_length" valueReference="303" description="Tendon slack length at the scale" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="15" dependencies=""/>
    <Output valueReference="16" dependencies=""/>
    <Output valueReference="17" dependencies=""/>
    <Output valueReference="18" dependencies=""/>
    <Output valueReference="19" dependencies=""/>
    <Output valueReference="20" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies=""/>
    <Output valueReference="100" dependencies=""/>
    <Output valueReference="101" dependencies=""/>
    <Output valueReference="102" dependencies=""/>
    <Output valueReference="103" dependencies=""/>
    <Output valueReference="104" dependencies=""/>
    <Output valueReference="110" dependencies=""/>
    <Output valueReference="111" dependencies=""/>
    <Output valueReference="112" dependencies=""/>
    <Output valueReference="113" dependencies=""/>
    <Output valueReference="114" dependencies=""/>
    <Output valueReference="120" dependencies=""/>
    <Output valueReference="121" dependencies=""/>
    <Output valueReference="122" dependencies=""/>
    <Output valueReference="123" dependencies=""/>
    <Output valueReference="124" dependencies=""/>
    <Output valueReference="130" dependencies=""/>
    <Output valueReference="131" dependencies=""/>
    <Output valueReference="132" dependencies=""/>
    <Output valueReference="133" dependencies=""/>
    <Output valueReference="134" dependencies=""/>
    <Output valueReference="140" dependencies=""/>
    <Output valueReference="141" dependencies=""/>
    <Output valueReference="142" dependencies=""/>
    <Output valueReference="143" dependencies=""/>
    <Output valueReference="144" dependencies=""/>
    <Output valueReference="150" dependencies=""/>
    <Output valueReference="151" dependencies=""/>
    <Output valueReference="152" dependencies=""/>
    <Output valueReference="153" dependencies=""/>
    <Output valueReference="154" dependencies=""/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="100"/>
    <InitialUnknown valueReference="101"/>
    <InitialUnknown valueReference="102"/>
    <InitialUnknown valueReference="103"/>
    <InitialUnknown valueReference="104"/>
    <InitialUnknown valueReference="110"/>
    <InitialUnknown valueReference="111"/>
    <InitialUnknown valueReference="112"/>
    <InitialUnknown valueReference="113"/>
    <InitialUnknown valueReference="114"/>
    <InitialUnknown valueReference="120"/>
    <InitialUnknown valueReference="121"/>
    <InitialUnknown valueReference="122"/>
    <InitialUnknown valueReference="123"/>
    <InitialUnknown valueReference="124"/>
    <InitialUnknown valueReference="130"/>
    <InitialUnknown valueReference="131"/>
    <InitialUnknown valueReference="132"/>
    <InitialUnknown valueReference="133"/>
    <InitialUnknown valueReference="134"/>
    <InitialUnknown valueReference="140"/>
    <InitialUnknown valueReference="141"/>
    <InitialUnknown valueReference="142"/>
    <InitialUnknown valueReference="143"/>
    <InitialUnknown valueReference="144"/>
    <InitialUnknown valueReference="150"/>
    <InitialUnknown valueReference="151"/>
    <InitialUnknown valueReference="152"/>
    <InitialUnknown valueReference="153"/>
    <InitialUnknown valueReference="154"/>
    <InitialUnknown valueReference="300"/>
    <InitialUnknown valueReference="301"/>
    <InitialUnknown valueReference="302"/>
    <InitialUnknown valueReference="303"/>
  </ModelStructure>
</fmiModelDescription>
