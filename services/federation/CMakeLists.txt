# The in-process composition: every service's node library in one executable.
add_executable(aar_federation main.cpp)
set_target_properties(aar_federation PROPERTIES OUTPUT_NAME aar-federation)
target_link_libraries(aar_federation PRIVATE aar_atmosphere_node aar_tanker_node aar_receiver_node
  aar_sensor_node aar_guidance_node aar_test_participant_node)
