# Benchmarks of the framework. Each executable prints one JSON object of named figures;
# `cmake --build build --target bench` (test/bench/run_benchmarks.sh) runs every benchmark.
ascento_add_benchmark(NAME bench_raw_pingpong SOURCES raw_pingpong.cpp LIBS ascento_msgs)
ascento_add_benchmark(NAME bench_hop_latency SOURCES hop_latency.cpp LIBS ascento_testing)
if(TARGET bench_hop_latency)
  add_dependencies(bench_hop_latency bench_raw_pingpong ascento_ping ascento_pong ascento-security)
endif()
if(TARGET ascento_sim AND ASCENTO_BUILD_BENCHMARKS)
  ascento_add_benchmark(NAME bench_sim_lockstep SOURCES sim_lockstep.cpp LIBS ascento_testing)
  add_dependencies(bench_sim_lockstep bench_sim ascento_sim ascento_sim_standin ascento_test_container
                   ascento-scenario ascento-launch ascento_container ascento_cli)
endif()
if(TARGET ascento_sim AND ASCENTO_BUILD_BENCHMARKS)
  ascento_add_benchmark(NAME bench_control_path SOURCES control_path.cpp LIBS ascento_testing)
  add_dependencies(bench_control_path ascento-launch ascento_sim ascento_container
                   ascento_estimator ascento_lqr ascento_supervisor)
endif()
