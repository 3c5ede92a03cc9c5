# Receiver service: nonlinear F-16 (Stevens & Lewis) with a probe-position PI-LQR
# autopilot, and the paper's reduced model (Eq. 4). DDS-free model library + node + main.
file(GLOB _recv_model_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp)
add_library(aar_receiver_model STATIC ${_recv_model_srcs})
target_include_directories(aar_receiver_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_link_libraries(aar_receiver_model PUBLIC aar_physics Eigen3::Eigen aar::sundials
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(aar_receiver_model PRIVATE
  AAR_F16_DATA_FILE="${AAR_DATA_DIR}/f16_stevens_lewis.json")

# The node needs the lead's runtime (common/src/runtime.cpp).
if(EXISTS ${AAR_SOURCE_DIR}/common/src/runtime.cpp AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node.cpp)
  add_library(aar_receiver_node STATIC ${CMAKE_CURRENT_SOURCE_DIR}/node.cpp)
  target_include_directories(aar_receiver_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(aar_receiver_node PUBLIC aar_common aar_receiver_model)
  add_executable(aar_receiver_exe ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  target_link_libraries(aar_receiver_exe PRIVATE aar_receiver_node)
  set_target_properties(aar_receiver_exe PROPERTIES OUTPUT_NAME aar-receiver)
endif()
