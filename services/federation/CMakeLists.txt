# The node of every role (aar_roles), for the in-process composition and for the
# roster's wiring (aar-scenario, common/tools/scenario_main.cpp, links it).
add_library(aar_roles STATIC roles.cpp)
target_link_libraries(aar_roles PUBLIC aar_atmosphere_node aar_tanker_node aar_receiver_node
  aar_sensor_node aar_guidance_node aar_test_participant_node aar_recorder_node aar_replay_node
  aar_fmu_node)

# The in-process composition: every service's node library in one executable.
add_executable(aar_federation main.cpp)
set_target_properties(aar_federation PROPERTIES OUTPUT_NAME aar-federation)
target_link_libraries(aar_federation PRIVATE aar_roles)
