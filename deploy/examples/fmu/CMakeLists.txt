# The example FMUs (FMI 2.0 co-simulation): aar_sensor_law (sensor_law.c,
# modelDescription.xml), the aarsim sensor's noise-free law; aar_standby_law
# (standby_law.c, standby_modelDescription.xml), a minimal guidance law. Built in the
# aarsim tree (services/fmu adds this folder: build/fmu/*.fmu) or on its own:
#   cmake -S deploy/examples/fmu -B /tmp/fmu && cmake --build /tmp/fmu   -> /tmp/fmu/fmu/*.fmu
cmake_minimum_required(VERSION 3.20)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(aar_sensor_law_fmu C)
  # Same bits as aarsim's native sensor: no fused multiply-add contraction.
  add_compile_options(-Wall -Wextra -ffp-contract=off)
endif()
set(AAR_FMI2_INCLUDE_DIR ${CMAKE_CURRENT_LIST_DIR}/../../../services/fmu/model CACHE PATH "folder of fmi2.h")
set(AAR_EXAMPLE_FMU_DIR ${CMAKE_CURRENT_LIST_DIR} CACHE INTERNAL "the example FMU's sources")
set(AAR_FMU_OUTPUT_DIR ${CMAKE_BINARY_DIR}/fmu CACHE PATH "where the .fmu files are written")

foreach(_law aar_sensor_law aar_standby_law)
  string(REPLACE "aar_" "" _src ${_law})
  add_library(${_law} MODULE ${AAR_EXAMPLE_FMU_DIR}/${_src}.c)
  target_include_directories(${_law} PRIVATE ${AAR_FMI2_INCLUDE_DIR} ${AAR_EXAMPLE_FMU_DIR})
  target_link_libraries(${_law} PRIVATE m)
  set_target_properties(${_law} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib)
endforeach()

# aar_pack_fmu(NAME <fmu name> MODEL_DESCRIPTION <xml> [LAW <library target>] [NO_BINARY])
# Stages <name>/ with the standard layout (modelDescription.xml, binaries/linux64/
# <LAW>.so, resources/, sources/) and zips it into AAR_FMU_OUTPUT_DIR/<name>.fmu.
# LAW: aar_sensor_law (default) or aar_standby_law. NO_BINARY: a sources-only FMU.
function(aar_pack_fmu)
  cmake_parse_arguments(A "NO_BINARY" "NAME;MODEL_DESCRIPTION;LAW" "" ${ARGN})
  if(NOT A_LAW)
    set(A_LAW aar_sensor_law)
  endif()
  string(REPLACE "aar_" "" _src ${A_LAW})
  set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage/${A_NAME})
  set(out ${AAR_FMU_OUTPUT_DIR}/${A_NAME}.fmu)
  set(dir_list modelDescription.xml resources sources)
  set(bin_cmds)
  if(NOT A_NO_BINARY)
    list(APPEND dir_list binaries)
    set(bin_cmds COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/binaries/linux64
                 COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${A_LAW}> ${stage}/binaries/linux64/${A_LAW}.so)
  endif()
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/resources ${stage}/sources ${AAR_FMU_OUTPUT_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy ${A_MODEL_DESCRIPTION} ${stage}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E copy ${AAR_EXAMPLE_FMU_DIR}/resources/README.txt ${stage}/resources/README.txt
    COMMAND ${CMAKE_COMMAND} -E copy ${AAR_EXAMPLE_FMU_DIR}/${_src}.c ${AAR_EXAMPLE_FMU_DIR}/fmi2_unsupported.h ${AAR_FMI2_INCLUDE_DIR}/fmi2.h ${stage}/sources/
    ${bin_cmds}
    COMMAND ${CMAKE_COMMAND} -E rm -f ${out}
    COMMAND ${CMAKE_COMMAND} -E chdir ${stage} ${CMAKE_COMMAND} -E tar cf ${out} --format=zip ${dir_list}
    DEPENDS ${A_LAW} ${A_MODEL_DESCRIPTION} ${AAR_EXAMPLE_FMU_DIR}/resources/README.txt ${AAR_EXAMPLE_FMU_DIR}/fmi2_unsupported.h
            ${AAR_EXAMPLE_FMU_DIR}/${_src}.c
    COMMENT "FMU ${out}")
  add_custom_target(fmu_${A_NAME} ALL DEPENDS ${out})
endfunction()

aar_pack_fmu(NAME aar_sensor_law MODEL_DESCRIPTION ${AAR_EXAMPLE_FMU_DIR}/modelDescription.xml)
aar_pack_fmu(NAME aar_standby_law MODEL_DESCRIPTION ${AAR_EXAMPLE_FMU_DIR}/standby_modelDescription.xml
  LAW aar_standby_law)
