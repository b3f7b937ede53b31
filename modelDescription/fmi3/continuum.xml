<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="continuum" instantiationToken="{e2cc5c0e-335f-9171-52ee-c58010e42a79}" description="3D dynamic finite-strain continuum muscle model of thesis Chapter 5 (u-p-J Q2-P1/Q1-P0, Yeoh base, Hill fibres, aponeuroses, implicit dynamics): prescribed end position and excitation in, end force, energies and probe accelerations out" author="muscle-mass project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi3-slave 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="continuum" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="J/m3">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="kJ/m3" factor="0.001"/>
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
    <Unit name="deg">
      <BaseUnit rad="1" factor="0.017453292519943295"/>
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
    <Unit name="m3">
      <BaseUnit m="3"/>
      <DisplayUnit name="cm3" factor="1000000.0"/>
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
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="64" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="excitation" valueReference="0" description="Neural excitation (held over the communication step)" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="mtu_length" valueReference="1" description="x position of the moving face of the bottom aponeurosis from the fixed face (the muscle length l; no tendon). Until the master sets it, the rest length of the chosen scale is used" causality="input" variability="continuous" unit="m" min="0.0" max="100.0" start="0.27"/>
    <Float64 name="force" valueReference="10" description="F_x on the moving face (tension positive), inertia of the face nodes included" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="muscle_length" valueReference="11" description="Muscle length l (fixed face to moving face in x)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="muscle_velocity" valueReference="12" description="Velocity of the moving face (the time scheme&apos;s velocity)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="activation" valueReference="13" description="Activation a" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="work" valueReference="14" description="Cumulative mechanical work done by the muscle on its end, integral of -F dl (the scheme&apos;s quadrature)" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="kinetic_energy" valueReference="15" description="Kinetic energy of muscle and aponeuroses" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="elastic_energy" valueReference="16" description="Stored elastic energy: aponeurosis + muscle base + passive fibre + volumetric" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="dissipated_energy" valueReference="17" description="Numerical dissipation of the time scheme since the start: work done on the body - (rise in elastic + kinetic + active energy)" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="ce_work" valueReference="18" description="Cumulative work done by the active fibre stress (= -active fibre energy)" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="tendon_length" valueReference="19" description="Tendon length (always 0: no tendon)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="energy_density_aponeurosis" valueReference="20" description="Aponeurosis energy (base + collagen + volumetric) per total volume" causality="output" variability="continuous" initial="calculated" unit="J/m3"/>
    <Float64 name="energy_density_muscle_base" valueReference="21" description="Muscle base-material energy per total volume" causality="output" variability="continuous" initial="calculated" unit="J/m3"/>
    <Float64 name="energy_density_muscle_active" valueReference="22" description="Active fibre energy per total volume" causality="output" variability="continuous" initial="calculated" unit="J/m3"/>
    <Float64 name="energy_density_muscle_passive" valueReference="23" description="Passive fibre energy per total volume" causality="output" variability="continuous" initial="calculated" unit="J/m3"/>
    <Float64 name="energy_density_muscle_volumetric" valueReference="24" description="Muscle volumetric energy per total volume" causality="output" variability="continuous" initial="calculated" unit="J/m3"/>
    <Float64 name="energy_density_kinetic" valueReference="25" description="Kinetic energy per total volume" causality="output" variability="continuous" initial="calculated" unit="J/m3"/>
    <Float64 name="fibre_stretch" valueReference="26" description="Volume-weighted mean isochoric fibre stretch" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="pennation_angle" valueReference="27" description="Volume-weighted mean fibre angle to the x axis" causality="output" variability="continuous" initial="calculated" unit="deg"/>
    <Float64 name="probe_position" valueReference="28" description="x of the quadrature point nearest the centre of the muscle" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_velocity" valueReference="29" description="Backward difference of probe_position over the internal step" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="probe_acceleration" valueReference="30" description="Backward difference of probe_velocity over the internal step" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="end_acceleration" valueReference="31" description="x acceleration of the moving face (the time scheme&apos;s acceleration)" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Int32 name="newton_iterations" valueReference="33" description="Cumulative Newton iterations" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="scale" valueReference="40" description="Geometric length scale s (Table 5.2 lengths times s)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.001" max="1000.0" start="1.0"/>
    <Float64 name="alpha0" valueReference="41" description="Fibre angle to the aponeurosis alpha0 (15, 20, 25, 30 deg in Chapter 5)" causality="parameter" variability="fixed" initial="exact" unit="deg" min="1.0" max="60.0" start="20.0"/>
    <Int32 name="refinement" valueReference="42" description="Mesh: 0 = the default Q2 mesh (16 x 4 x 1 x 3 elements, 9009 unknowns), r &gt;= 1 = 4r x 2r x 1 x r elements" causality="parameter" variability="fixed" initial="exact" min="0" max="6" start="1"/>
    <Int32 name="element_order" valueReference="44" description="1 = Q1-P0 (mean dilatation), 2 = Q2-P1 (step-44)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="2"/>
    <String name="time_scheme" valueReference="45" description="backward_euler (the lab&apos;s scheme), newmark (average acceleration), bdf2 (second order, damps unresolved modes) or quasi_static (no inertia)" causality="parameter" variability="fixed" initial="exact">
      <Start value="backward_euler"/>
    </String>
    <Float64 name="internal_step" valueReference="46" description="Largest internal time step; a communication step is split into equal steps no longer than this" causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-6" max="1.0" start="0.01"/>
    <Float64 name="tau_act" valueReference="47" description="Activation time constant (Chapter 5 gives none; 0.045 s = slow fibres)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0001" max="10.0" start="0.045"/>
    <Float64 name="beta" valueReference="48" description="Deactivation/activation time-constant ratio" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.001" max="1.0" start="0.6"/>
    <Float64 name="density" valueReference="49" description="Tissue density" causality="parameter" variability="fixed" initial="exact" unit="kg/m3" min="100.0" max="100000.0" start="1060.0"/>
    <Float64 name="max_isometric_stress" valueReference="50" description="sigma0 of fibres and base materials" causality="parameter" variability="fixed" initial="exact" unit="Pa" min="1000.0" max="10000000.0" start="200000.0"/>
    <Float64 name="max_strain_rate" valueReference="51" description="edot0 of the fibre force-velocity relation" causality="parameter" variability="fixed" initial="exact" unit="1/s" min="0.01" max="1000.0" start="5.0"/>
    <Float64 name="bulk_modulus" valueReference="52" description="kappa of the volumetric energy" causality="parameter" variability="fixed" initial="exact" unit="Pa" min="100000.0" max="10000000000.0" start="10000000.0"/>
    <Float64 name="rest_length" valueReference="60" description="Muscle length at rest, 0.27 s m" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
    <Float64 name="mass" valueReference="61" description="Mass of muscle + aponeuroses (W* = work / mass)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="kg"/>
    <Float64 name="volume" valueReference="62" description="Reference volume of muscle + aponeuroses" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m3"/>
    <Float64 name="probe_rest_position" valueReference="43" description="x of the probe point at rest (distance from the fixed end)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
    <Int32 name="displacement_unknowns" valueReference="63" description="Displacement unknowns of the mesh (3 x nodes)" causality="calculatedParameter" variability="fixed" initial="calculated"/>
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
    <Output valueReference="23" dependencies=""/>
    <Output valueReference="24" dependencies=""/>
    <Output valueReference="25" dependencies=""/>
    <Output valueReference="26" dependencies=""/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="28" dependencies=""/>
    <Output valueReference="29" dependencies=""/>
    <Output valueReference="30" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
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
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="60"/>
    <InitialUnknown valueReference="61"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="63"/>
  </ModelStructure>
</fmiModelDescription>
