#!/usr/bin/env bash
# Open-ended fuzzing (a labelled run, not CI): installs clang and libFuzzer, builds the fuzz
# targets (test/fuzz) with the project's code instrumented, ASan and UBSan, and runs each for
# SECONDS (default 60), two at a time. New inputs land in BUILD/fuzz/corpus/NAME, crashes in
# BUILD/fuzz/crashes/ (test/fuzz/README.md: how to keep them).
#   bash scripts/fuzz.sh [SECONDS] [ctest arguments, e.g. -R fuzz_open_mcap]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
shift || true
build=${ASCENTO_FUZZ_BUILD:-$root/build-fuzz}
bash "$root/scripts/setup.sh" clang libclang-rt-14-dev
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DASCENTO_FUZZ=ON \
  -DASCENTO_BUILD_BENCHMARKS=OFF -DASCENTO_FUZZ_SECONDS="$seconds" "${launcher[@]}" >/dev/null
ninja -C "$build" fuzz_targets
ctest --test-dir "$build" -L fuzz_open -j2 --output-on-failure "$@"
