# Tanker tests: pendulum, bow wave and link model (DDS-free), then the federation test.
add_executable(aar_tanker_model_tests test_pendulum.cpp test_bow_wave.cpp test_hose_model.cpp test_contact.cpp
  test_fast_nvector.cpp)
target_link_libraries(aar_tanker_model_tests PRIVATE aar_tanker_model GTest::gtest_main)
gtest_discover_tests(aar_tanker_model_tests DISCOVERY_TIMEOUT 60)

# The drogue's motion in the atmosphere model's Dryden field against a linear estimate.
add_executable(aar_hose_turbulence_tests test_hose_turbulence.cpp)
target_link_libraries(aar_hose_turbulence_tests PRIVATE aar_tanker_model aar_atmosphere_model GTest::gtest_main)
gtest_discover_tests(aar_hose_turbulence_tests DISCOVERY_TIMEOUT 60)

# Strategy 1's learned bow-wave offset with the hose model and the guidance's ILC law.
add_executable(aar_bow_wave_learning_tests test_bow_wave_learning.cpp)
target_link_libraries(aar_bow_wave_learning_tests PRIVATE aar_tanker_model aar_guidance_model GTest::gtest_main)
gtest_discover_tests(aar_bow_wave_learning_tests DISCOVERY_TIMEOUT 60)

# Federation test (processes: time master, aar-tanker, feeder), DDS domains 150-153.
if(TARGET aar_tanker AND TARGET aar_time_master)
  add_executable(aar_tanker_test_feeder feeder.cpp)
  target_link_libraries(aar_tanker_test_feeder PRIVATE aar_common)
  set_target_properties(aar_tanker_test_feeder PROPERTIES OUTPUT_NAME aar-tanker-test-feeder)
  add_executable(aar_tanker_federation_tests test_federation.cpp)
  target_link_libraries(aar_tanker_federation_tests PRIVATE GTest::gtest_main)
  target_include_directories(aar_tanker_federation_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
  target_compile_definitions(aar_tanker_federation_tests PRIVATE AAR_TEST_BIN_DIR="${AAR_TEST_BIN_DIR}")
  add_dependencies(aar_tanker_federation_tests aar_tanker aar_time_master aar_tanker_test_feeder)
  gtest_discover_tests(aar_tanker_federation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
