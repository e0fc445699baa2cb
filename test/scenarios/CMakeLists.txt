# The sim scenarios: one ctest per file (label `scenario`), run by `ascento scenario run` in
# lockstep against the Bullet simulator; the envelope searches under label `envelope` (not in the
# default run: scripts/test.sh excludes the label).
if(NOT TARGET ascento-scenario)
  return()
endif()

# Scenarios that need the jump and recovery controllers run once the deployment they use
# contains them (sim-single.yaml, sim-composed.yaml and sim.yaml all do).
set(needs_jump jump_on_spot jump_while_driving jump_onto_step showcase)
set(needs_recovery stand_up_laying stand_up_sitting stand_up_planking sit_down showcase)
# Scenarios that do not pass on the current stack: their criteria stand; they carry the label
# known_failing as well, which scripts/test.sh leaves out (run them with ctest -L known_failing).
# Each entry names its measured values and why beside it.
#  - encoder_stuck_driving: both encoders stop counting at 1 m/s; the estimate believes the robot
#    stopped and the LQR accelerates it (ground truth 4.5 m/s at 3.75 s, then |theta| 180 deg):
#    nothing checks the wheels' odometry against the IMU yet.
set(known_failing encoder_stuck_driving)
set(deployment_dir ${PROJECT_SOURCE_DIR}/config/deployments)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${deployment_dir}/sim.yaml ${deployment_dir}/sim-composed.yaml
             ${deployment_dir}/sim-single.yaml)
function(_deployment_has kind node out)
  set(file ${deployment_dir}/sim-single.yaml)
  if(kind STREQUAL "split")
    set(file ${deployment_dir}/sim.yaml)
  elseif(kind STREQUAL "container")
    set(file ${deployment_dir}/sim-composed.yaml)
  endif()
  file(READ ${file} text)
  # A container's `nodes: [..., jump, ...]` or a process running ascento_jump.
  if(text MATCHES "(ascento_${node}[ \n]|nodes:[^\n]*[[, ]${node}[],])")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

set(scenario_deps ascento-scenario ascento-launch ascento_container ascento_estimator ascento_lqr
    ascento_supervisor ascento_sim ascento_operator_script ascento_recorder ascento_cli)
file(GLOB scenario_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.yaml)
set(skipped "")
foreach(f ${scenario_files})
  get_filename_component(name ${f} NAME_WE)
  file(READ ${f} text)
  set(kind composed)
  if(text MATCHES "\n  deployment: split")
    set(kind split)
  elseif(text MATCHES "\n  deployment: container")
    set(kind container)
  endif()
  string(REGEX MATCH "\n  duration_s: ([0-9]+)" _ "${text}")
  math(EXPR duration "${CMAKE_MATCH_1} + 1")
  set(ready TRUE)
  foreach(node jump recovery)
    if(name IN_LIST needs_${node})
      _deployment_has(${kind} ${node} has)
      if(NOT has)
        set(ready FALSE)
      endif()
    endif()
  endforeach()
  if(NOT ready)
    list(APPEND skipped ${name})
    continue()
  endif()
  # A wall bound from the simulated time: the split stack runs at about real time here.
  math(EXPR timeout "120 + 20 * ${duration}" OUTPUT_FORMAT DECIMAL)
  set(labels scenario)
  if(name IN_LIST known_failing)
    list(APPEND labels known_failing)
  endif()
  ascento_add_test(NAME scenario_${name}
    COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario run ${f} --out ${CMAKE_BINARY_DIR}/scenarios
            --junit ${CMAKE_BINARY_DIR}/scenarios/${name}.junit.xml
    LABELS ${labels} LOCKSTEP TIMEOUT ${timeout})
endforeach()
if(skipped)
  message(STATUS "scenarios waiting for jump/recovery in their deployment: ${skipped}")
endif()

# The jump on the spot at two more of the heights it promises (the file itself asks 0.40 m).
foreach(apex 0.10 0.25)
  ascento_add_test(NAME scenario_jump_on_spot_${apex}
    COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario run ${CMAKE_CURRENT_SOURCE_DIR}/jump_on_spot.yaml
            --set apex_m=${apex} --out ${CMAKE_BINARY_DIR}/scenarios/jump_on_spot_${apex}
            --junit ${CMAKE_BINARY_DIR}/scenarios/jump_on_spot_${apex}.junit.xml
    LABELS scenario jump LOCKSTEP TIMEOUT 220)
endforeach()

# The same trajectory at any pace: as fast as possible, paced at real time, under load.
ascento_add_test(NAME scenario_pace_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pace_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
  LABELS scenario LOCKSTEP TIMEOUT 600)

# A stall shorter than the supervisor's wall bound changes nothing (estimator_stall.yaml).
ascento_add_test(NAME scenario_fault_stall
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_stall_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
  LABELS scenario LOCKSTEP TIMEOUT 600)

# Robustness: each scenario on simulated robots that differ from the controllers' model
# (orchestration/scenario/README.md "Robustness"). CI runs a small fixed set in two shards; the
# sweep of the paper's scenarios over 20 draws is label `robustness` (not in the default run), in
# two shards that ctest -j2 runs side by side, merged into build/robustness/sweep.json.
ascento_add_test(NAME scenario_robustness_ci
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robustness_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          3 balance_mid jump_on_spot stand_up_sitting
  LABELS scenario LOCKSTEP TIMEOUT 600)
set(robustness_scenarios balance_low balance_mid balance_high drive_8kmh turn turn_while_driving
    height_change stick_hit push pull payload sensor_dropout jump_on_spot jump_while_driving
    jump_onto_step stand_up_laying stand_up_sitting stand_up_planking sit_down showcase)
set(robustness_files)
foreach(name ${robustness_scenarios})
  list(APPEND robustness_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.yaml)
endforeach()
foreach(k 1 2)
  ascento_add_test(NAME robustness_sweep_${k}
    COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario robustness ${robustness_files} --draws 20
            --seed 1 --shard ${k}/2 --out ${CMAKE_BINARY_DIR}/robustness
            --json ${CMAKE_BINARY_DIR}/robustness/shard${k}.json --no-progress
    LABELS robustness LOCKSTEP TIMEOUT 7200)
  set_tests_properties(robustness_sweep_${k} PROPERTIES FIXTURES_SETUP robustness_shards)
endforeach()
ascento_add_test(NAME robustness_sweep_merge
  COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario merge ${CMAKE_BINARY_DIR}/robustness/shard1.json
          ${CMAKE_BINARY_DIR}/robustness/shard2.json --json ${CMAKE_BINARY_DIR}/robustness/sweep.json
  LABELS robustness TIMEOUT 60)
set_tests_properties(robustness_sweep_merge PROPERTIES FIXTURES_REQUIRED robustness_shards)

# Envelope searches: figures, not pass criteria (each prints one JSON object).
foreach(f stick_hit.yaml payload.yaml jump_onto_step.yaml envelope/jump_runup.yaml)
  get_filename_component(name ${f} NAME_WE)
  ascento_add_test(NAME envelope_${name}
    COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario envelope ${CMAKE_CURRENT_SOURCE_DIR}/${f}
            --out ${CMAKE_BINARY_DIR}/envelope --no-progress
    LABELS envelope LOCKSTEP TIMEOUT 1800)
endforeach()
# One file, two searches: the wheel-lift speed of a fast turn with and without the lean.
foreach(kind lean upright)
  set(mode auto)
  if(kind STREQUAL "upright")
    set(mode off)
  endif()
  ascento_add_test(NAME envelope_turn_lift_${kind}
    COMMAND ${CMAKE_BINARY_DIR}/bin/ascento scenario envelope
            ${CMAKE_CURRENT_SOURCE_DIR}/envelope/turn_lift.yaml --set lean=${mode}
            --out ${CMAKE_BINARY_DIR}/envelope --no-progress
    LABELS envelope LOCKSTEP TIMEOUT 1800)
endforeach()
