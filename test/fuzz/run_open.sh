#!/usr/bin/env bash
# One open-ended libFuzzer run (ctest -L fuzz_open in a -DASCENTO_FUZZ=ON build):
#   run_open.sh EXE NAME SECONDS OUT_DIR CORPUS REGRESSIONS
# New inputs go to OUT_DIR/corpus/NAME (never into the repository: `EXE -merge=1 CORPUS
# OUT_DIR/corpus/NAME` keeps the ones that add coverage), crashes to OUT_DIR/crashes/NAME-*.
set -euo pipefail
exe=$1 name=$2 seconds=$3 out=$4 corpus=$5 regressions=$6
mkdir -p "$out/corpus/$name" "$out/crashes"
inputs=("$out/corpus/$name" "$corpus")
[ -d "$regressions" ] && inputs+=("$regressions")
# A parser taking over 2 s or 2 GiB on one input is a finding too.
exec "$exe" -max_total_time="$seconds" -timeout=2 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 -artifact_prefix="$out/crashes/$name-" "${inputs[@]}"
