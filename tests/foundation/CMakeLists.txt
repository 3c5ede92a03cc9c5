add_executable(aar_foundation_tests test_lockstep.cpp test_scenario.cpp test_netns.cpp)
target_link_libraries(aar_foundation_tests PRIVATE aar_common aar_test_participant_node GTest::gtest_main)
target_include_directories(aar_foundation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(aar_foundation_tests PRIVATE AAR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  AAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(aar_foundation_tests aar_time_master aar_test_participant aar_scenario)
# RUN_SERIAL: the kill -9 and deadline tests time how fast a fault is noticed (3 s); they
# must not share the 2 cores with heavy federations.
gtest_discover_tests(aar_foundation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS foundation RUN_SERIAL TRUE)

# The lockstep core (aar/lockstep.h) without DDS and without processes: milliseconds.
add_executable(aar_lockstep_core_tests test_lockstep_core.cpp test_one_at_a_time.cpp)
target_link_libraries(aar_lockstep_core_tests PRIVATE aar_common GTest::gtest_main)
gtest_discover_tests(aar_lockstep_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS "foundation;core")

# The node API compiles without Fast DDS: the probe's dependency list is checked, and the
# build fails if aar/node.h reaches a Fast DDS header.
add_library(aar_node_api_probe OBJECT node_api_probe.cpp)
target_link_libraries(aar_node_api_probe PRIVATE aar_idl spdlog::spdlog yaml-cpp)
target_include_directories(aar_node_api_probe PRIVATE ${CMAKE_SOURCE_DIR}/common/include)
# The compiler's dependency file of the probe (CMake >= 3.20 writes it beside the object).
set(_probe_dep ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/aar_node_api_probe.dir/node_api_probe.cpp.o.d)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/node_api_no_dds.ok
  COMMAND ${CMAKE_COMMAND} -DDEPFILE=${_probe_dep} -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/node_api_no_dds.ok
          -P ${CMAKE_CURRENT_SOURCE_DIR}/node_api_no_dds.cmake
  DEPENDS $<TARGET_OBJECTS:aar_node_api_probe> ${CMAKE_CURRENT_SOURCE_DIR}/node_api_no_dds.cmake
  COMMENT "checking that aar/node.h compiles without Fast DDS headers")
add_custom_target(aar_node_api_no_dds ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/node_api_no_dds.ok)
add_dependencies(aar_node_api_no_dds aar_node_api_probe)
add_test(NAME NodeApiFreeOfFastDds
  COMMAND ${CMAKE_COMMAND} -DDEPFILE=${_probe_dep} -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/node_api_no_dds.test
          -P ${CMAKE_CURRENT_SOURCE_DIR}/node_api_no_dds.cmake)
set_tests_properties(NodeApiFreeOfFastDds PROPERTIES LABELS "foundation;core")

# Owners and refusals over real Fast DDS, with a foreign writer (aar-security-rogue):
# idl/PROTOCOL.md "Owners". Domains 81-85.
add_executable(aar_owners_tests test_owners.cpp)
target_link_libraries(aar_owners_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(aar_owners_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(aar_owners_tests PRIVATE AAR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(aar_owners_tests aar_time_master aar_test_participant aar_security_rogue)
gtest_discover_tests(aar_owners_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS foundation RUN_SERIAL TRUE)

# Key filters over real Fast DDS (idl/PROTOCOL.md "Key filters"): participants in one
# process. Domains 86-87.
add_executable(aar_key_filter_tests test_key_filter.cpp)
target_link_libraries(aar_key_filter_tests PRIVATE aar_common GTest::gtest_main)
gtest_discover_tests(aar_key_filter_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS foundation)

# Losses on the wire (a lost sample repaired under the shipped heartbeats; the participant
# whose readers match last still gets everything): real processes, UDP, Fast DDS's test
# transport through the hooks of common/src/dds.cpp. Domains 88-89.
add_executable(aar_loss_tests test_losses.cpp)
target_link_libraries(aar_loss_tests PRIVATE aar_common aar_test_participant_node GTest::gtest_main)
target_include_directories(aar_loss_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(aar_loss_tests PRIVATE AAR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(aar_loss_tests aar_time_master aar_test_participant)
gtest_discover_tests(aar_loss_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS foundation RUN_SERIAL TRUE)
