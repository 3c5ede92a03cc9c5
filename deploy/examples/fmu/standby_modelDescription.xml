<?xml version="1.0" encoding="UTF-8"?>
<!-- aar_standby_law: a minimal guidance law (standby approach and hold) as an FMI 2.0 co-simulation FMU (standby_law.c). -->
<fmiModelDescription fmiVersion="2.0" modelName="aar_standby_law" guid="{5c1f9b0e-7a2d-4e61-9c3b-aa55e0f20002}"
    description="First-order approach of the probe reference from the start position to a standby point, then hold"
    generationTool="hand-written (aarsim deploy/examples/fmu)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="aar_standby_law" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories><Category name="logStatusError"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="probe_x" valueReference="0" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe_y" valueReference="1" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="probe_z" valueReference="2" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ref_x" valueReference="10" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="ref_y" valueReference="11" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="ref_z" valueReference="12" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="vel_x" valueReference="13" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="vel_y" valueReference="14" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="vel_z" valueReference="15" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="phase" valueReference="16" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="attempt" valueReference="17" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="standby_x" valueReference="30" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-5"/>
    </ScalarVariable>
    <ScalarVariable name="standby_y" valueReference="31" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="standby_z" valueReference="32" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_s" valueReference="33" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="phase_out" valueReference="34" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
