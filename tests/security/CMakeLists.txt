# DDS Security tests (deploy/security/README.md): real federations of aar-time-master and
# aar-test-participant processes with material from deploy/security/make_certs.py, and a
# hostile participant (aar-security-rogue) written for the tests. Domains 210-219.
add_executable(aar_security_rogue rogue.cpp)
target_link_libraries(aar_security_rogue PRIVATE aar_common aar_idl)
set_target_properties(aar_security_rogue PROPERTIES OUTPUT_NAME aar-security-rogue
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(aar_security_tests test_security.cpp)
target_link_libraries(aar_security_tests PRIVATE aar_common GTest::gtest_main)
target_include_directories(aar_security_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
target_compile_definitions(aar_security_tests PRIVATE AAR_TEST_BIN_DIR="${AAR_TEST_BIN_DIR}"
  AAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}" AAR_PYTHON="/usr/bin/python3")
add_dependencies(aar_security_tests aar_security_rogue aar_time_master aar_test_participant aar_scenario)
gtest_discover_tests(aar_security_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS security)
