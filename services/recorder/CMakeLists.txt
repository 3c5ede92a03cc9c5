# Recorder service: a DDS-free MCAP writer/reader (mcap/, target aar_mcap), the
# recorder node (aar_recorder_node, also used by aar-replay for the topic list and CDR
# codec), aar-recorder, and aar-mcap (info, export to JSON/CSV, compare: the product's
# one way to read a recording).
add_library(aar_mcap STATIC mcap/mcap.cpp)
target_include_directories(aar_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/mcap)

# idl/aar.idl embedded as bytes: the schema data of every MCAP channel.
set(_aar_idl ${CMAKE_SOURCE_DIR}/idl/aar.idl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_aar_idl})
file(READ ${_aar_idl} _aar_idl_hex HEX)
string(LENGTH "${_aar_idl_hex}" _aar_idl_len)
math(EXPR _aar_idl_size "${_aar_idl_len} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _aar_idl_bytes "${_aar_idl_hex}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/aar_idl_text.cpp.in
  "// Generated from idl/aar.idl by services/recorder/CMakeLists.txt.\n"
  "namespace aar::recorder {\n"
  "extern const unsigned char kAarIdl[] = {${_aar_idl_bytes} 0x00};\n"
  "extern const unsigned long kAarIdlSize = ${_aar_idl_size};\n"
  "}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/aar_idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/aar_idl_text.cpp COPYONLY)

add_library(aar_recorder_node STATIC node.cpp record_types.cpp ${CMAKE_CURRENT_BINARY_DIR}/aar_idl_text.cpp)
target_include_directories(aar_recorder_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aar_recorder_node PUBLIC aar_common aar_mcap)

add_executable(aar_recorder main.cpp)
target_link_libraries(aar_recorder PRIVATE aar_recorder_node)
set_target_properties(aar_recorder PROPERTIES OUTPUT_NAME aar-recorder)

add_executable(aar_mcap_tool mcap_tool.cpp sample_json.cpp)
target_link_libraries(aar_mcap_tool PRIVATE aar_recorder_node)
set_target_properties(aar_mcap_tool PROPERTIES OUTPUT_NAME aar-mcap)
