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

# The bridge's benchmark (latency to the browser, CPU, close-to-silence, hop with and without the
# bridge): a wrapper in bench/ so that `cmake --build build --target bench` runs it with the rest.
if(ASCENTO_BUILD_BENCHMARKS)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/bench/bench_bridge
    CONTENT "#!/bin/sh\n# ascento bridge with the console open (components/console/bench/bench_bridge.mjs)\nexec ${ASCENTO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_bridge.mjs ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ASCENTO_CONSOLE_NODE_DIR} \"$@\"\n"
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endif()

if(NOT ASCENTO_BUILD_TESTS)
  return()
endif()
# Debian's Chromium driven by playwright-core against the interactive simulation and its bridge.
ascento_add_test(NAME console_browser_test LABELS bridge console DDS LOCKSTEP TIMEOUT 300
  COMMAND ${ASCENTO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/test/console_browser_test.mjs
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ASCENTO_CONSOLE_NODE_DIR}
          ${CMAKE_BINARY_DIR}/test_artefacts/console)
