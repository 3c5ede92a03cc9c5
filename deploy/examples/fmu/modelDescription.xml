<?xml version="1.0" encoding="UTF-8"?>
<!-- aar_sensor_law: the noise-free law of the aarsim vision sensor as an FMI 2.0 co-simulation FMU (sensor_law.c). -->
<fmiModelDescription fmiVersion="2.0" modelName="aar_sensor_law" guid="{5c1f9b0e-7a2d-4e61-9c3b-aa55e0f20001}"
    description="Noise-free vision sensor law: relative drogue position from the true probe and drogue positions"
    generationTool="hand-written (aarsim deploy/examples/fmu)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="aar_sensor_law" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logStatusFatal"/>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="probe_x" valueReference="0" causality="input" variability="continuous" description="true probe tip x, drogue frame">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe_y" valueReference="1" causality="input" variability="continuous" description="true probe tip y, drogue frame">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe_z" valueReference="2" causality="input" variability="continuous" description="true probe tip z, drogue frame">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="drogue_x" valueReference="3" causality="input" variability="continuous" description="true drogue centre x, drogue frame">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="drogue_y" valueReference="4" causality="input" variability="continuous" description="true drogue centre y, drogue frame">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="drogue_z" valueReference="5" causality="input" variability="continuous" description="true drogue centre z, drogue frame">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="valid" valueReference="10" causality="output" variability="discrete" initial="calculated" description="a measurement no older than latency_s + hold_s is held">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="fresh" valueReference="11" causality="output" variability="discrete" initial="calculated" description="delivered in this step">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="measured_time" valueReference="12" causality="output" variability="discrete" initial="calculated" description="time the held image was taken">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="relative_x" valueReference="13" causality="output" variability="discrete" initial="calculated" description="drogue minus probe x, drogue frame">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="relative_y" valueReference="14" causality="output" variability="discrete" initial="calculated" description="drogue minus probe y">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="relative_z" valueReference="15" causality="output" variability="discrete" initial="calculated" description="drogue minus probe z">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_x" valueReference="16" causality="output" variability="discrete" initial="calculated" description="one-sigma noise x (0: noise-free)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_y" valueReference="17" causality="output" variability="discrete" initial="calculated" description="one-sigma noise y (0)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_z" valueReference="18" causality="output" variability="discrete" initial="calculated" description="one-sigma noise z (0)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="nav_probe_x" valueReference="19" causality="output" variability="discrete" initial="calculated" description="probe position x (relative navigation)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="nav_probe_y" valueReference="20" causality="output" variability="discrete" initial="calculated" description="probe position y">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="nav_probe_z" valueReference="21" causality="output" variability="discrete" initial="calculated" description="probe position z">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="nav_drogue_x" valueReference="22" causality="output" variability="discrete" initial="calculated" description="drogue position x = nav_probe + relative">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="nav_drogue_y" valueReference="23" causality="output" variability="discrete" initial="calculated" description="drogue position y">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="nav_drogue_z" valueReference="24" causality="output" variability="discrete" initial="calculated" description="drogue position z">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="rate_hz" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="camera frame rate">
      <Real unit="Hz" start="30"/>
    </ScalarVariable>
    <ScalarVariable name="latency_s" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="image age at delivery">
      <Real unit="s" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="hold_s" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="a held image stays valid latency_s + this">
      <Real unit="s" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="camera_setback_m" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="camera behind the probe tip along x">
      <Real unit="m" start="1.36"/>
    </ScalarVariable>
    <ScalarVariable name="min_range_m" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="nearer: out of view">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="max_range_m" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="farther: out of view">
      <Real unit="m" start="50"/>
    </ScalarVariable>
    <ScalarVariable name="fov_deg" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="full field of view">
      <Real unit="deg" start="90"/>
    </ScalarVariable>
    <ScalarVariable name="fail_at_t" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="test hook: >= 0 fails the step reaching past it">
      <Real unit="s" start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="crash_at_t" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="test hook: >= 0 raises SIGSEGV in the step reaching past it">
      <Real unit="s" start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="fail_status" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="status of the failing step: 2 discard, 3 error, 4 fatal">
      <Integer start="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
