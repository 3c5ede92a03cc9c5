# Atmosphere service: ISA, Dryden turbulence (frozen field), 1-cosine gust, tanker wake.
# DDS-free model library + node + thin main (aar-atmosphere).
add_library(aar_atmosphere_model STATIC
  model/dryden.cpp model/gust.cpp model/wake.cpp model/atmosphere_model.cpp)
target_include_directories(aar_atmosphere_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_link_libraries(aar_atmosphere_model PUBLIC aar_physics Eigen3::Eigen)

# The node needs the lead's runtime (common/src/runtime.cpp).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node.cpp AND EXISTS ${AAR_SOURCE_DIR}/common/src/runtime.cpp)
  add_library(aar_atmosphere_node STATIC node.cpp)
  target_include_directories(aar_atmosphere_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(aar_atmosphere_node PUBLIC aar_common aar_atmosphere_model)
  add_executable(aar_atmosphere main.cpp)
  target_link_libraries(aar_atmosphere PRIVATE aar_atmosphere_node)
  set_target_properties(aar_atmosphere PROPERTIES OUTPUT_NAME aar-atmosphere)
endif()
