#!/usr/bin/env bash
# Sanitizer runs (labelled runs, not in .ci/run: each needs a build tree of its own, longer than
# the plain build on 2 cores). test/sanitizers/README.md says what each covers and why each
# exception in its options and suppression files is there.
#   bash scripts/sanitize.sh asan [ctest arguments]   ASan + UBSan (build-asan): the unit, functional
#                                                     and closed-loop tests of every component
#   bash scripts/sanitize.sh tsan [ctest arguments]   TSan (build-tsan): the framework's threads
#                                                     (callback gate, workers, timers, DDS
#                                                     listeners) and the launcher's
# $ASCENTO_ASAN_BUILD / $ASCENTO_TSAN_BUILD choose other build folders.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
kind=${1:-}
shift || true
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
bash "$root/scripts/setup.sh"
case "$kind" in
  asan)
    build=${ASCENTO_ASAN_BUILD:-$root/build-asan}
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DASCENTO_ONLY= \
      -DASCENTO_SANITIZE=ON -DASCENTO_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
    ninja -C "$build"
    bash "$root/test/interop/npm_setup.sh" "$build/interop_node" >/dev/null
    # Not under the sanitizers: the scenario runs and searches (the same processes as the
    # closed-loop tests, for minutes each), the style checks, the corpus replays (scripts/fuzz.sh
    # runs those instrumented) and the labelled runs.
    ctest --test-dir "$build" -j2 --output-on-failure --timeout 1800 \
      -LE "scenario|envelope|calibration|robustness|faults|known_failing|tidy|style|fuzz|mutation|security_deployment" \
      "$@"
    ;;
  tsan)
    build=${ASCENTO_TSAN_BUILD:-$root/build-tsan}
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DASCENTO_ONLY= \
      -DASCENTO_TSAN=ON -DASCENTO_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
    # Only what the framework's and the launcher's tests run.
    ninja -C "$build" framework_unit_test framework_dds_functional_test framework_controller_node_test \
      launcher_test systemd_test launch_test_process ascento-launch ascento_ping ascento_pong
    ctest --test-dir "$build" -j2 --output-on-failure --timeout 1800 \
      -R "^(framework_unit_test|framework_dds_functional_test|framework_controller_node_test|launcher_test|systemd_test)$" \
      "$@"
    ;;
  *)
    echo "usage: scripts/sanitize.sh asan|tsan [ctest arguments]" >&2
    exit 2
    ;;
esac
