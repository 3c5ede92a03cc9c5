cmake_minimum_required(VERSION 3.20)
project(aarsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# Determinism: no fused multiply-add contraction, so every host computes the same bits.
add_compile_options(-Wall -Wextra -ffp-contract=off)

option(AAR_BUILD_TESTS "Build the tests" ON)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET)
find_package(Threads REQUIRED)

# One interface target for the SUNDIALS pieces the models use (CVODE/ARKODE, serial
# vectors, dense matrices and linear solvers).
add_library(aar_sundials INTERFACE)
target_link_libraries(aar_sundials INTERFACE
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
add_library(aar::sundials ALIAS aar_sundials)

set(AAR_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(AAR_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/deploy/data)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Install layout (cmake --install BUILD --prefix P): lib/, include/aar/, bin/,
# share/aarsim/{idl,qos,data}, lib/cmake/aarsim/. Installed binaries find the installed
# libraries next to them; the build tree is unchanged.
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(idl)
add_subdirectory(common)

# Every service folder has its own CMakeLists.txt (model library, node, thin main).
file(GLOB _aar_service_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/services/*)
list(SORT _aar_service_dirs)
set(AAR_SERVICES "" CACHE STRING "services to build (semicolon list of folder names); empty: all")
foreach(_d ${_aar_service_dirs})
  get_filename_component(_n ${_d} NAME)
  if(AAR_SERVICES AND NOT _n IN_LIST AAR_SERVICES)
    continue()
  endif()
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
    list(APPEND _aar_added_service_dirs ${_d})
  endif()
endforeach()

# ---- Installed SDK and services ------------------------------------------------------
# Component "sdk": what a third-party module needs (find_package(aarsim) ->
# aarsim::sdk): IDL, type library, aar_common, headers, QoS profiles, data, aar-scenario.
# Component "runtime": the service executables.
# Every executable a service folder defines (aar-time-master, aar-tanker, ...).
foreach(_d ${_aar_added_service_dirs})
  get_property(_ts DIRECTORY ${_d} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(_t ${_ts})
    get_target_property(_type ${_t} TYPE)
    if(_type STREQUAL "EXECUTABLE")
      install(TARGETS ${_t} COMPONENT runtime RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
  endforeach()
endforeach()
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/deploy/qos/ DESTINATION ${CMAKE_INSTALL_DATADIR}/aarsim/qos
  COMPONENT sdk FILES_MATCHING PATTERN "*.xml")
install(DIRECTORY ${AAR_DATA_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/aarsim/data COMPONENT sdk)
include(CMakePackageConfigHelpers)
set(AAR_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/aarsim)
install(EXPORT aarsimTargets NAMESPACE aarsim:: DESTINATION ${AAR_CMAKE_INSTALL_DIR} COMPONENT sdk)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/common/cmake/aarsimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/aarsimConfig.cmake
  INSTALL_DESTINATION ${AAR_CMAKE_INSTALL_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aarsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aarsimConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/aarsimConfigVersion.cmake
  DESTINATION ${AAR_CMAKE_INSTALL_DIR} COMPONENT sdk)

if(AAR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
