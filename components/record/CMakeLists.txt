# MCAP file format core (writer and reader, written from the MCAP specification), its tests and
# benchmark. The recorder and player nodes build on `ascento_mcap`.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

ascento_core_library(NAME ascento_mcap
  SOURCES src/encoding.cpp src/writer.cpp src/reader.cpp
  LIBS PkgConfig::ZSTD PkgConfig::LZ4)

ascento_add_test(NAME mcap_test
  SOURCES test/mcap_roundtrip_test.cpp test/mcap_corner_test.cpp
  LIBS ascento_mcap
  LABELS record TIMEOUT 60)

ascento_add_benchmark(NAME bench_mcap SOURCES bench/bench_mcap.cpp LIBS ascento_mcap)
