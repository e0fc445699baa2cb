# The fault-injection suite (suite.yaml): every process of the split sim deployment killed and
# stopped in three phases, its outcome table written as Markdown and JSON into the build tree
# (docs/faults.md is its committed copy). Label `faults`, not in the default run
# (scripts/test.sh excludes it): about 10 minutes on 2 cores.
if(NOT TARGET ascento-scenario)
  return()
endif()
ascento_add_test(NAME faults_suite
  COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario faults ${CMAKE_CURRENT_SOURCE_DIR}/suite.yaml
          --out ${CMAKE_BINARY_DIR}/faults --markdown ${CMAKE_BINARY_DIR}/faults/faults.md
          --json ${CMAKE_BINARY_DIR}/faults/faults.json --no-progress
  LABELS faults LOCKSTEP TIMEOUT 3600)
