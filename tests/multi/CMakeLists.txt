# Multi-receiver and distributed runs (issue 7): whole federations started by the
# launcher (deploy/launcher/aarsim.py, as `deploy/aar run` does), on DDS domains 220-225.
if(TARGET aar_atmosphere AND TARGET aar_tanker AND TARGET aar_receiver_exe AND TARGET aar_sensor
   AND TARGET aar_guidance AND TARGET aar_recorder)
  add_executable(test_multi test_multi.cpp)
  # aar_recorder_node: MCAP scanner and the CDR codec to decode recorded DrogueStates.
  target_link_libraries(test_multi PRIVATE aar_recorder_node GTest::gtest_main)
  target_include_directories(test_multi PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
  target_compile_definitions(test_multi PRIVATE AAR_TEST_BIN_DIR="${AAR_TEST_BIN_DIR}"
    AAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}" AAR_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(test_multi aar_time_master aar_atmosphere aar_tanker aar_receiver_exe aar_sensor
    aar_guidance aar_recorder aar_scenario)
  gtest_discover_tests(test_multi DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS multi)
endif()
