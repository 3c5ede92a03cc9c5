# Bundles the viewer's page (services/viewer/CMakeLists.txt): esbuild from web/node_modules
# (deploy/aar setup: npm ci) into OUT_DIR. Without it: a warning, nothing written, and the
# next build tries again (aar-viewer says that the page is not built).
if(NOT EXISTS ${ESBUILD})
  message(WARNING "the viewer's page is not bundled: ${ESBUILD} is missing (deploy/aar setup runs npm ci in "
                  "${WEB_DIR}); aar-viewer will say so when started")
  return()
endif()
file(MAKE_DIRECTORY ${OUT_DIR})
execute_process(COMMAND ${ESBUILD} ${WEB_DIR}/src/main.js --bundle --minify --format=iife --log-level=warning
                        --outfile=${OUT_DIR}/viewer.js
                WORKING_DIRECTORY ${WEB_DIR} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "esbuild failed (exit ${rc}) on ${WEB_DIR}/src/main.js")
endif()
file(COPY ${WEB_DIR}/index.html DESTINATION ${OUT_DIR})
