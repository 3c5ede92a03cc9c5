# The launcher's own logic (deploy/launcher/*.py) without running a simulation:
# Debian's python3 with python3-yaml.
add_test(NAME launcher_departure_counting
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_departure_counting.py)
# `deploy/aar SUB --help` without a build (an empty AAR_BUILD_DIR stays empty).
add_test(NAME Launcher.HelpWithoutBuild
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_help_without_build.py)
# A forced departure through the launcher (`deploy/aar run --in-process`): needs the
# in-process composition and aar-scenario.
if(TARGET aar_federation AND TARGET aar_scenario)
  add_test(NAME launcher_departure_run
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_departure_run.py ${CMAKE_BINARY_DIR})
  set_tests_properties(launcher_departure_run PROPERTIES TIMEOUT 600)
endif()
# run.jsonl written by the time master and by the in-process composition, and what the
# launcher makes of it (summary.json "run", the failure message). DDS domains 166-167.
if(TARGET aar_scenario AND TARGET aar_time_master AND TARGET aar_test_participant AND TARGET aar_federation)
  add_test(NAME Launcher.RunRecordOfRealRuns
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_run_record.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Launcher.RunRecordOfRealRuns PROPERTIES TIMEOUT 240 LABELS launcher)
endif()
# Runs never collide, teardown in 3 s (issue 17 items 3, 4): real runs through the
# launcher on domains of the automatic range, which these tests reserve: 94-99, with
# their own lock folder (both launcher tests share it, so they never take one domain).
if(TARGET aar_scenario AND TARGET aar_time_master AND TARGET aar_test_participant AND TARGET aar_domain_probe)
  set(_aar_launcher_env "AAR_LOCK_DIR=${CMAKE_BINARY_DIR}/test-domain-locks;AAR_DOMAIN_RANGE=94-99")
  add_test(NAME Launcher.Teardown
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_teardown.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  # RESOURCE_LOCK: the two tests share the domain range; RunsNeverCollide needs a domain
  # of it free of other runs' locks (its foreign-participant check), so they never overlap.
  set_tests_properties(Launcher.Teardown PROPERTIES TIMEOUT 600 LABELS launcher ENVIRONMENT "${_aar_launcher_env}"
    RESOURCE_LOCK aar_launcher_domains)
  if(TARGET aar_atmosphere AND TARGET aar_tanker AND TARGET aar_receiver_exe AND TARGET aar_sensor
     AND TARGET aar_guidance)
    add_test(NAME Launcher.RunsNeverCollide
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_domains.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
    set_tests_properties(Launcher.RunsNeverCollide PROPERTIES TIMEOUT 900 LABELS launcher
      ENVIRONMENT "${_aar_launcher_env}" RESOURCE_LOCK aar_launcher_domains)
  endif()
endif()
