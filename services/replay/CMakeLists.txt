# Replay service: publishes recorded topics from an MCAP recording back into a
# federation in lockstep (aar-replay). Uses the recorder's MCAP reader and CDR codec.
add_library(aar_replay_node STATIC node.cpp)
target_include_directories(aar_replay_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aar_replay_node PUBLIC aar_recorder_node)

add_executable(aar_replay main.cpp)
target_link_libraries(aar_replay PRIVATE aar_replay_node)
set_target_properties(aar_replay PROPERTIES OUTPUT_NAME aar-replay)
