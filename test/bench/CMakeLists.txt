# Benchmarks of the framework. Each executable prints one JSON object of named figures;
# `cmake --build build --target bench` (test/bench/run_benchmarks.sh) runs every benchmark.
ascento_add_benchmark(NAME bench_raw_pingpong SOURCES raw_pingpong.cpp LIBS ascento_msgs)
ascento_add_benchmark(NAME bench_hop_latency SOURCES hop_latency.cpp LIBS ascento_testing)
if(TARGET bench_hop_latency)
  add_dependencies(bench_hop_latency bench_raw_pingpong ascento_ping ascento_pong)
endif()
