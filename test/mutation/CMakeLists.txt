# The mutation run over the safety checks (scripts/mutation.sh, the list in safety_checks.txt):
# each check removed in turn, its tests must fail. Label `mutation`, not in scripts/test.sh's run
# (ctest -L mutation: a few minutes on 2 cores). It edits sources and relinks test executables,
# so it runs alone. The list spans the supervisor, the estimator and the CAN drivers: only in a
# build of the whole tree.
if(ASCENTO_ONLY OR NOT ASCENTO_BUILD_HARDWARE)
  return()
endif()
ascento_add_test(NAME mutation_safety_checks
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/mutation.sh --build ${CMAKE_BINARY_DIR}
          --json ${CMAKE_BINARY_DIR}/mutation/safety_checks.json
  LABELS mutation TIMEOUT 7200)
if(TEST mutation_safety_checks)
  set_tests_properties(mutation_safety_checks PROPERTIES RUN_SERIAL TRUE)
endif()
