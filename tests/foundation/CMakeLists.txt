add_executable(aar_foundation_tests test_lockstep.cpp test_scenario.cpp test_netns.cpp)
target_link_libraries(aar_foundation_tests PRIVATE aar_common aar_test_participant_node GTest::gtest_main)
target_include_directories(aar_foundation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(aar_foundation_tests PRIVATE AAR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  AAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(aar_foundation_tests aar_time_master aar_test_participant aar_scenario)
# RUN_SERIAL: the kill -9 and deadline tests time how fast a fault is noticed (3 s); they
# must not share the 2 cores with heavy federations.
gtest_discover_tests(aar_foundation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS foundation RUN_SERIAL TRUE)
