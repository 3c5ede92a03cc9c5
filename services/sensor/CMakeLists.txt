# Sensor service: DDS-free vision-like sensor model, node, thin main (aar-sensor).
add_library(aar_sensor_model STATIC model/vision_sensor.cpp)
target_include_directories(aar_sensor_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_link_libraries(aar_sensor_model PUBLIC aar_physics Eigen3::Eigen)

add_library(aar_sensor_node STATIC node.cpp)
target_include_directories(aar_sensor_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aar_sensor_node PUBLIC aar_common aar_sensor_model)

add_executable(aar_sensor main.cpp)
target_link_libraries(aar_sensor PRIVATE aar_sensor_node)
set_target_properties(aar_sensor PROPERTIES OUTPUT_NAME aar-sensor)
