# The operator console: a page bundled at build time from npm packages (package-lock.json's exact
# versions) into share/ascento/console, where `ascento bridge` serves it (no CDN, works offline).
find_program(ASCENTO_NODE node)
find_program(ASCENTO_NPM npm)
if(NOT ASCENTO_NODE OR NOT ASCENTO_NPM)
  message(WARNING "node/npm not found: the operator console is not built (the bridge then serves "
                  "its channel list at /)")
  return()
endif()

set(ASCENTO_CONSOLE_NODE_DIR ${CMAKE_BINARY_DIR}/console_node)
set(ASCENTO_CONSOLE_DIR ${CMAKE_BINARY_DIR}/share/ascento/console)
file(GLOB_RECURSE console_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
add_custom_command(
  OUTPUT ${ASCENTO_CONSOLE_DIR}/console.js ${ASCENTO_CONSOLE_DIR}/index.html
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_console.sh ${ASCENTO_CONSOLE_NODE_DIR} ${ASCENTO_CONSOLE_DIR}
  DEPENDS ${console_sources} ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${CMAKE_CURRENT_SOURCE_DIR}/build_console.sh
  COMMENT "Bundling the operator console (npm, esbuild)"
  VERBATIM)
add_custom_target(ascento_console ALL DEPENDS ${ASCENTO_CONSOLE_DIR}/console.js)

if(NOT ASCENTO_BUILD_TESTS)
  return()
endif()
# Debian's Chromium driven by playwright-core against the interactive simulation and its bridge.
ascento_add_test(NAME console_browser_test LABELS bridge console DDS LOCKSTEP TIMEOUT 300
  COMMAND ${ASCENTO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/test/console_browser_test.mjs
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ASCENTO_CONSOLE_NODE_DIR}
          ${CMAKE_BINARY_DIR}/test_artefacts/console)
