# FMU participant tests (issue 22). Variants of the example FMU for the refusals, made
# at build time from deploy/examples/fmu/modelDescription.xml:
#   aar_sensor_law_me     model exchange only (no <CoSimulation>)
#   aar_sensor_law_nobin  sources only (no binary for this platform)
#   aar_sensor_law_once   canBeInstantiatedOnlyOncePerProcess="true"
#   aar_sensor_law_fmi3   fmiVersion="3.0"
if(NOT TARGET aar_fmu_model)
  return()
endif()
set(_md ${AAR_EXAMPLE_FMU_DIR}/modelDescription.xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_md})
file(READ ${_md} _md_text)
string(REGEX REPLACE "<CoSimulation[^>]*/>" "<ModelExchange modelIdentifier=\"aar_sensor_law\"/>" _me "${_md_text}")
string(REPLACE "canBeInstantiatedOnlyOncePerProcess=\"false\"" "canBeInstantiatedOnlyOncePerProcess=\"true\"" _once "${_md_text}")
string(REPLACE "fmiVersion=\"2.0\"" "fmiVersion=\"3.0\"" _fmi3 "${_md_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/md_me.xml "${_me}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/md_once.xml "${_once}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/md_fmi3.xml "${_fmi3}")
aar_pack_fmu(NAME aar_sensor_law_me MODEL_DESCRIPTION ${CMAKE_CURRENT_BINARY_DIR}/md_me.xml)
aar_pack_fmu(NAME aar_sensor_law_nobin MODEL_DESCRIPTION ${_md} NO_BINARY)
aar_pack_fmu(NAME aar_sensor_law_once MODEL_DESCRIPTION ${CMAKE_CURRENT_BINARY_DIR}/md_once.xml)
aar_pack_fmu(NAME aar_sensor_law_fmi3 MODEL_DESCRIPTION ${CMAKE_CURRENT_BINARY_DIR}/md_fmi3.xml)
set(_fmus fmu_aar_sensor_law fmu_aar_standby_law fmu_aar_sensor_law_me fmu_aar_sensor_law_nobin fmu_aar_sensor_law_once fmu_aar_sensor_law_fmi3)

# The importer on its own (no DDS): model description, archive, mapping checks, and the
# example FMU stepped against the native sensor model.
add_executable(test_fmu_model test_fmu_model.cpp)
target_link_libraries(test_fmu_model PRIVATE aar_fmu_model aar_sensor_model GTest::gtest_main)
target_compile_definitions(test_fmu_model PRIVATE AAR_FMU_DIR="${AAR_FMU_OUTPUT_DIR}")
add_dependencies(test_fmu_model ${_fmus})
gtest_discover_tests(test_fmu_model DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fmu)

# Federations with the FMU participant (in-process and over DDS, domains 226-228).
if(TARGET aar_federation AND TARGET aar_fmu)
  add_executable(test_fmu_federation test_fmu_federation.cpp)
  target_link_libraries(test_fmu_federation PRIVATE yaml-cpp GTest::gtest_main)
  target_include_directories(test_fmu_federation PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
  target_compile_definitions(test_fmu_federation PRIVATE AAR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    AAR_FMU_DIR="${AAR_FMU_OUTPUT_DIR}" AAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(test_fmu_federation ${_fmus} aar_federation aar_fmu aar_scenario aar_time_master aar_atmosphere
    aar_tanker aar_receiver_exe aar_guidance aar_sensor)
  gtest_discover_tests(test_fmu_federation DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400 LABELS fmu)
endif()
# Through the launcher (deploy/launcher/aarsim.py run): refusal before start, a flight.
if(TARGET aar_federation AND TARGET aar_fmu)
  add_test(NAME FmuLauncher COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_launcher.py ${CMAKE_BINARY_DIR})
  set_tests_properties(FmuLauncher PROPERTIES TIMEOUT 600 LABELS fmu)
endif()
