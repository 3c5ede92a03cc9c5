# Issue 19: real-time pacing and the live view.

# Pacing in the lockstep master core (aar/pacing.h), no DDS, no clock: milliseconds.
add_executable(aar_pacing_core_tests test_pacing_core.cpp)
target_link_libraries(aar_pacing_core_tests PRIVATE aar_common GTest::gtest_main)
gtest_discover_tests(aar_pacing_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS "viewer;core")

# The viewer's scene (what the page is sent), no DDS: milliseconds.
if(TARGET aar_viewer_lib)
  add_executable(aar_viewer_scene_tests test_scene.cpp)
  target_link_libraries(aar_viewer_scene_tests PRIVATE aar_viewer_lib GTest::gtest_main)
  gtest_discover_tests(aar_viewer_scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS "viewer;core")
endif()

# Paced federations and compositions (about 30 s of wall: the runs are paced). DDS
# domains 200-203. RUN_SERIAL: the wall-time checks must not share the 2 cores with
# heavy federations.
add_executable(aar_pacing_tests test_pacing.cpp)
target_link_libraries(aar_pacing_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(aar_pacing_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/foundation)
target_compile_definitions(aar_pacing_tests PRIVATE AAR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(aar_pacing_tests aar_time_master aar_test_participant aar_federation)
gtest_discover_tests(aar_pacing_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS viewer RUN_SERIAL TRUE)

# The viewer through the launcher, in headless Chromium (tests/viewer/browser: puppeteer-
# core, pinned by its lock file). Skipped (77) with the reason where Chromium, Node.js or
# the npm packages are missing. DDS domains 204-209 (AAR_DOMAIN_RANGE of the launcher).
if(TARGET aar_viewer AND TARGET aar_scenario AND TARGET aar_time_master AND TARGET aar_federation)
  foreach(_m live recording refuse secure)
    add_test(NAME Viewer.${_m}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${_m})
    set_tests_properties(Viewer.${_m} PROPERTIES TIMEOUT 600 LABELS viewer SKIP_RETURN_CODE 77
      RESOURCE_LOCK aar_viewer_domains)
  endforeach()
  set_tests_properties(Viewer.live PROPERTIES RUN_SERIAL TRUE)
endif()
