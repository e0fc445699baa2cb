#!/usr/bin/env bash
# Runs every benchmark executable in BUILD/bench and writes their JSON objects, one per line, to
# BUILD/bench/results.jsonl (and to stdout).
set -euo pipefail
build=${1:-build}
build=$(cd "$build" && pwd)
export ASCENTO_BUILD_DIR="$build"
export ASCENTO_SOURCE_DIR="$(cd "$(dirname "$0")/../.." && pwd)"
export ASCENTO_DOMAIN_ID=${ASCENTO_DOMAIN_ID:-150}
export SKIP_DEFAULT_XML_FILE=1
out="$build/bench/results.jsonl"
: > "$out"
for b in "$build"/bench/bench_*; do
  name=$(basename "$b")
  case "$name" in bench_raw_pingpong) continue ;; esac  # a peer of bench_hop_latency, not a benchmark
  echo "== $name" >&2
  "$b" | tee -a "$out"
done
echo "results: $out" >&2
