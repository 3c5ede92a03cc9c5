# Generated code is a build product: fastddsgen runs here, into the build tree, and
# editing an .idl file regenerates it.
find_program(FASTDDSGEN fastddsgen REQUIRED)
file(GLOB AAR_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen/aar/msg)
set(_gen_srcs)
foreach(_idl ${AAR_IDL_FILES})
  get_filename_component(_n ${_idl} NAME_WE)
  set(_outs ${_gen_dir}/${_n}.h ${_gen_dir}/${_n}.cxx
            ${_gen_dir}/${_n}PubSubTypes.h ${_gen_dir}/${_n}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${_outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}
    COMMAND ${FASTDDSGEN} -replace -d ${_gen_dir} ${_idl}
    DEPENDS ${_idl}
    COMMENT "fastddsgen ${_n}.idl"
    VERBATIM)
  list(APPEND _gen_srcs ${_outs})
endforeach()

add_library(aar_idl SHARED ${_gen_srcs})
add_library(aar::idl ALIAS aar_idl)
target_include_directories(aar_idl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>
  $<BUILD_INTERFACE:${_gen_dir}>)
target_link_libraries(aar_idl PUBLIC fastcdr fastrtps)
target_compile_options(aar_idl PRIVATE -Wno-unused-parameter -Wno-unused-variable)

# Installed SDK (component "sdk"; see common/cmake/aarsimConfig.cmake.in): the IDL files
# themselves (other vendors generate their own types from them), the generated headers
# and the type library. Installed consumers include "aar.h" from include/aar/msg.
target_include_directories(aar_idl PUBLIC
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/aar/msg>)
set_target_properties(aar_idl PROPERTIES EXPORT_NAME idl)
install(TARGETS aar_idl EXPORT aarsimTargets COMPONENT sdk
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${AAR_IDL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/PROTOCOL.md
  DESTINATION ${CMAKE_INSTALL_DATADIR}/aarsim/idl COMPONENT sdk)
install(DIRECTORY ${_gen_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aar/msg COMPONENT sdk
  FILES_MATCHING PATTERN "*.h")
