<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="continuum" guid="{3fd617f9-2c10-1e39-672c-60a839b72ac8}" description="3D dynamic finite-strain continuum muscle model of thesis Chapter 5 (u-p-J Q2-P1/Q1-P0, Yeoh base, Hill fibres, aponeuroses, implicit dynamics): prescribed end position and excitation in, end force, energies and probe accelerations out" author="muscle-mass project" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="continuum" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="J/m3"/>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="deg"/>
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
    <Unit name="m3"/>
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
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="excitation" valueReference="0" description="Neural excitation (held over the communication step)" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="mtu_length" valueReference="1" description="x position of the moving face of the bottom aponeurosis from the fixed face (the muscle length l; no tendon). Until the master sets it, the rest length of the chosen scale is used" causality="input" variability="continuous">
      <Real unit="m" min="0.0" max="100.0" start="0.27"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="force" valueReference="10" description="F_x on the moving face (tension positive), inertia of the face nodes included" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="muscle_length" valueReference="11" description="Muscle length l (fixed face to moving face in x)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="muscle_velocity" valueReference="12" description="Velocity of the moving face (the time scheme&apos;s velocity)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="activation" valueReference="13" description="Activation a" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="work" valueReference="14" description="Cumulative mechanical work done by the muscle on its end, integral of -F dl (the scheme&apos;s quadrature)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="kinetic_energy" valueReference="15" description="Kinetic energy of muscle and aponeuroses" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="elastic_energy" valueReference="16" description="Stored elastic energy: aponeurosis + muscle base + passive fibre + volumetric" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="dissipated_energy" valueReference="17" description="Numerical dissipation of the time scheme since the start: work done on the body - (rise in elastic + kinetic + active energy)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="ce_work" valueReference="18" description="Cumulative work done by the active fibre stress (= -active fibre energy)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="tendon_length" valueReference="19" description="Tendon length (always 0: no tendon)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="energy_density_aponeurosis" valueReference="20" description="Aponeurosis energy (base + collagen + volumetric) per total volume" causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="energy_density_muscle_base" valueReference="21" description="Muscle base-material energy per total volume" causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="energy_density_muscle_active" valueReference="22" description="Active fibre energy per total volume" causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="energy_density_muscle_passive" valueReference="23" description="Passive fibre energy per total volume" causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="energy_density_muscle_volumetric" valueReference="24" description="Muscle volumetric energy per total volume" causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="energy_density_kinetic" valueReference="25" description="Kinetic energy per total volume" causality="output" variability="continuous" initial="calculated">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="fibre_stretch" valueReference="26" description="Volume-weighted mean isochoric fibre stretch" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="pennation_angle" valueReference="27" description="Volume-weighted mean fibre angle to the x axis" causality="output" variability="continuous" initial="calculated">
      <Real unit="deg"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="probe_position" valueReference="28" description="x of the quadrature point nearest the centre of the muscle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="probe_velocity" valueReference="29" description="Backward difference of probe_position over the internal step" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="probe_acceleration" valueReference="30" description="Backward difference of probe_velocity over the internal step" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="end_acceleration" valueReference="31" description="x acceleration of the moving face (the time scheme&apos;s acceleration)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="newton_iterations" valueReference="33" description="Cumulative Newton iterations" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="scale" valueReference="40" description="Geometric length scale s (Table 5.2 lengths times s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="alpha0" valueReference="41" description="Fibre angle to the aponeurosis alpha0 (15, 20, 25, 30 deg in Chapter 5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="deg" min="1.0" max="60.0" start="20.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="refinement" valueReference="42" description="Mesh: 0 = the default Q2 mesh (16 x 4 x 1 x 3 elements, 9009 unknowns), r &gt;= 1 = 4r x 2r x 1 x r elements" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="6" start="1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="element_order" valueReference="44" description="1 = Q1-P0 (mean dilatation), 2 = Q2-P1 (step-44)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="2"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="time_scheme" valueReference="45" description="backward_euler (the lab&apos;s scheme), newmark (average acceleration), bdf2 (second order, damps unresolved modes) or quasi_static (no inertia)" causality="parameter" variability="fixed" initial="exact">
      <String start="backward_euler"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="internal_step" valueReference="46" description="Largest internal time step; a communication step is split into equal steps no longer than this" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" max="1.0" start="0.01"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="tau_act" valueReference="47" description="Activation time constant (Chapter 5 gives none; 0.045 s = slow fibres)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0001" max="10.0" start="0.045"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="beta" valueReference="48" description="Deactivation/activation time-constant ratio" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1.0" start="0.6"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="density" valueReference="49" description="Tissue density" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="100.0" max="100000.0" start="1060.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="max_isometric_stress" valueReference="50" description="sigma0 of fibres and base materials" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="1000.0" max="10000000.0" start="200000.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="max_strain_rate" valueReference="51" description="edot0 of the fibre force-velocity relation" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.01" max="1000.0" start="5.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="bulk_modulus" valueReference="52" description="kappa of the volumetric energy" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="100000.0" max="10000000000.0" start="10000000.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="rest_length" valueReference="60" description="Muscle length at rest, 0.27 s m" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="mass" valueReference="61" description="Mass of muscle + aponeuroses (W* = work / mass)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="volume" valueReference="62" description="Reference volume of muscle + aponeuroses" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m3"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="probe_rest_position" valueReference="43" description="x of the probe point at rest (distance from the fixed end)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="displacement_unknowns" valueReference="63" description="Displacement unknowns of the mesh (3 x nodes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Integer/>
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
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
