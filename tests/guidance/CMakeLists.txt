add_executable(test_guidance_model test_ilc_terminal_model.cpp test_initial_value.cpp test_cycle.cpp
  test_tracker.cpp)
target_link_libraries(test_guidance_model PRIVATE aar_guidance_model GTest::gtest_main)
gtest_discover_tests(test_guidance_model DISCOVERY_TIMEOUT 60)

add_executable(test_guidance_envelope test_envelope.cpp)
target_link_libraries(test_guidance_envelope PRIVATE aar_guidance_model GTest::gtest_main)
target_compile_definitions(test_guidance_envelope PRIVATE AAR_F16_DATA_FILE="${AAR_DATA_DIR}/f16_stevens_lewis.json")
gtest_discover_tests(test_guidance_envelope DISCOVERY_TIMEOUT 60)

add_executable(test_guidance_store test_offset_store.cpp)
target_link_libraries(test_guidance_store PRIVATE aar_guidance_store GTest::gtest_main)
gtest_discover_tests(test_guidance_store DISCOVERY_TIMEOUT 60)

if(TARGET aar_guidance_node AND TARGET aar_sensor AND TARGET aar_time_master)
  # Scripted tanker/receiver (and optionally sensor) for the federation tests.
  add_executable(aar_sg_feeder feeder.cpp)
  target_link_libraries(aar_sg_feeder PRIVATE aar_common)
  set_target_properties(aar_sg_feeder PROPERTIES OUTPUT_NAME aar-sg-feeder)

  add_executable(test_sensor_guidance_federation test_federation.cpp)
  target_link_libraries(test_sensor_guidance_federation PRIVATE GTest::gtest_main)
  target_include_directories(test_sensor_guidance_federation PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
  target_compile_definitions(test_sensor_guidance_federation PRIVATE AAR_TEST_BIN_DIR="${AAR_TEST_BIN_DIR}")
  add_dependencies(test_sensor_guidance_federation aar_sg_feeder aar_sensor aar_guidance aar_time_master)
  if(TARGET aar_tanker AND TARGET aar_atmosphere)
    target_compile_definitions(test_sensor_guidance_federation PRIVATE AAR_HAVE_TANKER=1)
    add_dependencies(test_sensor_guidance_federation aar_tanker aar_atmosphere)
  endif()
  gtest_discover_tests(test_sensor_guidance_federation DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()
