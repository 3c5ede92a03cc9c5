# Guidance service: DDS-free ILC model (laws, docking cycle, initial value estimator),
# a small store of learned offsets (JSON file), the node, and a thin main (aar-guidance).
add_library(aar_guidance_model STATIC model/ilc.cpp model/initial_value.cpp model/docking_cycle.cpp model/drogue_tracker.cpp
  model/envelope.cpp)
target_include_directories(aar_guidance_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_link_libraries(aar_guidance_model PUBLIC aar_physics Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)

add_library(aar_guidance_store STATIC offset_store.cpp)
target_include_directories(aar_guidance_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aar_guidance_store PUBLIC aar_guidance_model nlohmann_json::nlohmann_json)

add_library(aar_guidance_node STATIC node.cpp)
target_include_directories(aar_guidance_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aar_guidance_node PUBLIC aar_common aar_guidance_model aar_guidance_store)
# The envelope's default angle-of-attack range is read from the receiver's F-16 data file.
target_compile_definitions(aar_guidance_node PRIVATE
  AAR_F16_DATA_FILE="${AAR_DATA_DIR}/f16_stevens_lewis.json")

add_executable(aar_guidance main.cpp)
target_link_libraries(aar_guidance PRIVATE aar_guidance_node)
set_target_properties(aar_guidance PROPERTIES OUTPUT_NAME aar-guidance)
