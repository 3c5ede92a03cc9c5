# Atmosphere tests: ISA, Dryden, frozen field, gust, wake (DDS-free); federation test
# once the runtime and the node exist.
add_executable(aar_atmosphere_model_tests test_isa.cpp test_dryden.cpp test_gust_wake.cpp)
target_link_libraries(aar_atmosphere_model_tests PRIVATE aar_atmosphere_model GTest::gtest_main)
gtest_discover_tests(aar_atmosphere_model_tests DISCOVERY_TIMEOUT 60)

if(TARGET aar_atmosphere_node AND TARGET aar_time_master)
  # Scripted tanker/receivers that check every WindSample (role "test").
  add_executable(aar_atmo_feeder feeder.cpp)
  target_link_libraries(aar_atmo_feeder PRIVATE aar_atmosphere_node)
  set_target_properties(aar_atmo_feeder PROPERTIES OUTPUT_NAME aar-atmo-feeder)

  add_executable(aar_atmosphere_federation_tests test_federation.cpp)
  target_link_libraries(aar_atmosphere_federation_tests PRIVATE GTest::gtest_main)
  target_include_directories(aar_atmosphere_federation_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
  target_compile_definitions(aar_atmosphere_federation_tests PRIVATE AAR_TEST_BIN_DIR="${AAR_TEST_BIN_DIR}")
  add_dependencies(aar_atmosphere_federation_tests aar_atmo_feeder aar_atmosphere aar_time_master)
  gtest_discover_tests(aar_atmosphere_federation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # The attribution switch atmosphere.turbulence.bodies, flown in-process.
  if(TARGET aar_federation)
    add_executable(aar_turbulence_bodies_tests test_bodies.cpp)
    target_link_libraries(aar_turbulence_bodies_tests PRIVATE GTest::gtest_main)
    target_include_directories(aar_turbulence_bodies_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
    target_compile_definitions(aar_turbulence_bodies_tests PRIVATE AAR_TEST_BIN_DIR="${AAR_TEST_BIN_DIR}")
    add_dependencies(aar_turbulence_bodies_tests aar_federation)
    gtest_discover_tests(aar_turbulence_bodies_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endif()
