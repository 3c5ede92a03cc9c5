# Atmosphere tests: ISA, Dryden, frozen field, gust, wake (DDS-free); federation test
# once the runtime and the node exist.
add_executable(aar_atmosphere_model_tests test_isa.cpp test_dryden.cpp test_gust_wake.cpp)
target_link_libraries(aar_atmosphere_model_tests PRIVATE aar_atmosphere_model GTest::gtest_main)
gtest_discover_tests(aar_atmosphere_model_tests DISCOVERY_TIMEOUT 60)
