# aar-viewer: live 3D view of a run (DDS, read-only) or of a recording, in the browser.
# Server: Debian's websocketpp over standalone asio (libwebsocketpp-dev, libasio-dev).
# Page: web/ (three.js from npm, bundled by esbuild; web/package-lock.json pins them;
# `deploy/aar setup` runs npm ci). The bundle goes to ${CMAKE_BINARY_DIR}/viewer-web.
find_path(AAR_WEBSOCKETPP_INCLUDE websocketpp/server.hpp)
find_path(AAR_ASIO_INCLUDE asio.hpp)
if(NOT AAR_WEBSOCKETPP_INCLUDE OR NOT AAR_ASIO_INCLUDE)
  message(WARNING "aar-viewer not built: websocketpp or asio headers missing (apt-get install libwebsocketpp-dev "
                  "libasio-dev, or deploy/aar setup)")
  return()
endif()

set(AAR_VIEWER_WEB_DIR ${CMAKE_BINARY_DIR}/viewer-web)
set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_esbuild ${_web}/node_modules/.bin/esbuild)
# Decided at build time (bundle.cmake), so that a build folder configured before
# deploy/aar setup ran npm ci bundles the page at its next build.
file(GLOB _web_src CONFIGURE_DEPENDS ${_web}/src/*.js)
add_custom_command(OUTPUT ${AAR_VIEWER_WEB_DIR}/viewer.js ${AAR_VIEWER_WEB_DIR}/index.html
  COMMAND ${CMAKE_COMMAND} -DESBUILD=${_esbuild} -DWEB_DIR=${_web} -DOUT_DIR=${AAR_VIEWER_WEB_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bundle.cmake
  DEPENDS ${_web_src} ${_web}/index.html ${_web}/package-lock.json ${CMAKE_CURRENT_SOURCE_DIR}/bundle.cmake
  COMMENT "bundling the viewer's page (three.js, esbuild)")
add_custom_target(aar_viewer_web ALL DEPENDS ${AAR_VIEWER_WEB_DIR}/viewer.js ${AAR_VIEWER_WEB_DIR}/index.html)

add_library(aar_viewer_lib STATIC scene.cpp server.cpp live.cpp playback.cpp)
target_include_directories(aar_viewer_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${AAR_WEBSOCKETPP_INCLUDE} ${AAR_ASIO_INCLUDE})
target_compile_definitions(aar_viewer_lib PRIVATE ASIO_STANDALONE)
target_link_libraries(aar_viewer_lib PUBLIC aar_common aar_recorder_node nlohmann_json::nlohmann_json Threads::Threads)

add_executable(aar_viewer main.cpp)
target_link_libraries(aar_viewer PRIVATE aar_viewer_lib)
target_compile_definitions(aar_viewer PRIVATE AAR_VIEWER_WEB_DIR="${AAR_VIEWER_WEB_DIR}")
set_target_properties(aar_viewer PROPERTIES OUTPUT_NAME aar-viewer)
add_dependencies(aar_viewer aar_viewer_web)
