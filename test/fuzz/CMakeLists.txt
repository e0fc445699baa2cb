# Fuzz targets: every parser fed from outside the process (CAN frames, serial bytes, parameter,
# deployment and scenario files, recordings, IDL, CDR samples, `ascento topic pub` values, the
# bridge's client messages). Each target is one LLVMFuzzerTestOneInput (fuzz_<name>.cpp) with
# the invariants it checks; its seed inputs are corpus/<name>/, the inputs of bugs it found are
# regressions/<name>/ (README.md).
#
# A plain build links each target with replay_main.cpp: ctest `fuzz_replay_<name>` (label fuzz,
# in the suite) runs every input and a fixed number of seeded variants of each, the same on any
# machine. -DASCENTO_FUZZ=ON with clang (scripts/fuzz.sh) links libFuzzer instead, with the
# project's code instrumented, ASan and UBSan: ctest -L fuzz_open searches for new inputs for
# ASCENTO_FUZZ_SECONDS per target.
set(ASCENTO_FUZZ_VARIANTS 300 CACHE STRING "Seeded variants of each corpus input in fuzz_replay_* tests")
set(ASCENTO_FUZZ_SECONDS 60 CACHE STRING "Seconds of open-ended fuzzing per target (fuzz_open_*)")
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
add_custom_target(fuzz_targets)

# ascento_fuzz_target(NAME <name> LIBS <libraries...> [DEFINES ...])
function(ascento_fuzz_target)
  cmake_parse_arguments(A "" "NAME;VARIANTS" "LIBS;DEFINES" ${ARGN})
  if(NOT A_VARIANTS)
    set(A_VARIANTS ${ASCENTO_FUZZ_VARIANTS})
  endif()
  set(exe fuzz_${A_NAME})
  set(corpus ${fuzz_dir}/corpus/${A_NAME})
  set(regressions ${fuzz_dir}/regressions/${A_NAME})
  if(ASCENTO_FUZZ)
    add_executable(${exe} ${fuzz_dir}/fuzz_${A_NAME}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${exe} ${fuzz_dir}/fuzz_${A_NAME}.cpp ${fuzz_dir}/replay_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE ${A_LIBS})
  target_include_directories(${exe} PRIVATE ${fuzz_dir})
  target_compile_definitions(${exe} PRIVATE ASCENTO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ASCENTO_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config" ${A_DEFINES})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_targets ${exe})
  if(NOT ASCENTO_BUILD_TESTS)
    return()
  endif()
  if(ASCENTO_FUZZ)
    add_test(NAME fuzz_open_${A_NAME}
             COMMAND ${fuzz_dir}/run_open.sh $<TARGET_FILE:${exe}> ${A_NAME} ${ASCENTO_FUZZ_SECONDS}
                     ${CMAKE_BINARY_DIR}/fuzz ${corpus} ${regressions})
    set_tests_properties(fuzz_open_${A_NAME} PROPERTIES LABELS fuzz_open
                         TIMEOUT 0)
  else()
    set(inputs ${corpus})
    if(EXISTS ${regressions})
      list(APPEND inputs ${regressions})
    endif()
    add_test(NAME fuzz_replay_${A_NAME}
             COMMAND ${exe} --mutations ${A_VARIANTS} --seed 1 ${inputs})
    set_tests_properties(fuzz_replay_${A_NAME} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
endfunction()

if(TARGET ascento_epos4_emulator)
  ascento_fuzz_target(NAME epos4 LIBS ascento_epos4 ascento_epos4_emulator ascento_data)
  ascento_fuzz_target(NAME hips LIBS ascento_hips ascento_hip_emulator ascento_data)
  ascento_fuzz_target(NAME imu_bridge LIBS ascento_serial_protocols ascento_data)
  ascento_fuzz_target(NAME multiflex LIBS ascento_serial_protocols ascento_data)
endif()
if(TARGET ascento_planner_nav AND TARGET ascento_epos4_config)
  ascento_fuzz_target(NAME config LIBS ascento_estimator_core ascento_lqr_core ascento_supervisor_core
                      ascento_jump_core ascento_recovery_core ascento_planner_nav ascento_epos4_config
                      ascento_hips_config ascento_serial_config ascento_params)
endif()
if(TARGET ascento_launch)
  ascento_fuzz_target(NAME deployment LIBS ascento_launch)
endif()
if(TARGET ascento_scenario)
  ascento_fuzz_target(NAME scenario LIBS ascento_scenario)
endif()
if(TARGET ascento_record_dds)
  ascento_fuzz_target(NAME idl LIBS ascento_idl_cdr)
  ascento_fuzz_target(NAME cdr LIBS ascento_idl_cdr ascento_record_dds)
  ascento_fuzz_target(NAME topic_pub LIBS ascento_idl_cdr ascento_record_dds)
  ascento_fuzz_target(NAME mcap LIBS ascento_mcap ascento_idl_cdr)
endif()
if(TARGET ascento_bridge_client)
  ascento_fuzz_target(NAME bridge_client LIBS ascento_bridge_client)
endif()

# The binary seeds (make_seeds.sh writes every seed of the corpus).
if(TARGET ascento_record_dds AND TARGET ascento_serial_protocols AND NOT ASCENTO_FUZZ)
  add_executable(fuzz_make_seeds ${fuzz_dir}/make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE ascento_mcap ascento_idl_cdr ascento_record_dds
                        ascento_serial_protocols)
  set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endif()
