#!/usr/bin/env bash
# Rewrites the seed corpus (test/fuzz/corpus/): the binary seeds from fuzz_make_seeds (built in
# BUILD, default build/), the text seeds from the repository's own files. The regression inputs
# (regressions/) are never touched.
#   bash test/fuzz/make_seeds.sh [BUILD]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
corpus=$root/test/fuzz/corpus
ninja -C "$build" fuzz_make_seeds >/dev/null
rm -rf "$corpus"
"$build/fuzz/fuzz_make_seeds" "$corpus"
mkdir -p "$corpus/config" "$corpus/deployment" "$corpus/scenario"
# Parameter files: each with the robot section it is read against.
for f in "$root"/config/{controllers,jump,recovery,planner}.yaml "$root/hardware/config/hardware.yaml"; do
  cat "$root/config/robot.yaml" "$f" >"$corpus/config/robot+$(basename "$f")"
done
cp "$root/config/robot.yaml" "$corpus/config/"
cp "$root"/config/deployments/*.yaml "$corpus/deployment/"
cp "$root"/test/scenarios/*.yaml "$corpus/scenario/"
cp "$root"/idl/*.idl "$corpus/idl/"
echo "fuzz seeds: $(find "$corpus" -type f | wc -l) files in $corpus"
