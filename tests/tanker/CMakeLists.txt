# Tanker tests: pendulum, bow wave and link model (DDS-free), then the federation test.
add_executable(aar_tanker_model_tests test_pendulum.cpp test_bow_wave.cpp test_hose_model.cpp)
target_link_libraries(aar_tanker_model_tests PRIVATE aar_tanker_model GTest::gtest_main)
gtest_discover_tests(aar_tanker_model_tests DISCOVERY_TIMEOUT 60)
