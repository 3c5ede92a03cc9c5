# aar_physics: DDS-free physics shared by several services (ISA, pendulum estimator,
# bow wave, frames). Models link only this, never DDS.
file(GLOB _phys_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp)
add_library(aar_physics STATIC ${_phys_srcs})
add_library(aar::physics ALIAS aar_physics)
target_include_directories(aar_physics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(aar_physics PUBLIC Eigen3::Eigen)

# aar_common: DDS participant/QoS, typed readers and writers, the lockstep runtime,
# scenario loading and validation, logging.
file(GLOB _common_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aar_common SHARED ${_common_srcs})
add_library(aar::common ALIAS aar_common)
target_include_directories(aar_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(aar_common PUBLIC aar_idl aar_physics fastrtps fastcdr spdlog::spdlog
  yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(aar_common PRIVATE
  AAR_DEFAULT_QOS_DIR="${CMAKE_SOURCE_DIR}/deploy/qos")

add_executable(aar_scenario tools/scenario_main.cpp)
set_target_properties(aar_scenario PROPERTIES OUTPUT_NAME aar-scenario)
target_link_libraries(aar_scenario PRIVATE aar_common)

add_executable(aar_bench_barrier tools/bench_barrier.cpp)
set_target_properties(aar_bench_barrier PROPERTIES OUTPUT_NAME aar-bench-barrier)
target_link_libraries(aar_bench_barrier PRIVATE aar_common)
