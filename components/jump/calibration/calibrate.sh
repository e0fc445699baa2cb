#!/usr/bin/env bash
# Calibrates the jump's take-off model against the simulator (components/jump/README.md
# "Calibration"): one jump on the spot at each fixed torque scale, then ascento_jump_calibrate
# fits the five calibration constants to their take-off speeds and apexes and prints them.
# Then, with the model as config/jump.yaml has it, one jump at each requested height from 0.10
# to 0.45 m (held out: the fit never sees a requested height) and the error of each.
#   bash components/jump/calibration/calibrate.sh [BUILD_DIR] [OUT_DIR]
# SCALES and HEIGHTS (space-separated) replace the defaults. On the robot the same fit takes
# the same three signals from its own recordings.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=${2:-$root/log/jump-calibration}
# Spread over the scale range; the apexes they give fall between the checked heights.
read -r -a scales <<<"${SCALES:-0.07 0.15 0.25 0.35 0.5 0.65 0.85}"
read -r -a heights <<<"${HEIGHTS:-0.10 0.15 0.20 0.25 0.30 0.35 0.40 0.45}"
mkdir -p "$out"

# FILE NAME VAR=VALUE: one run with its signals; prints the signals' folder.
run() {
  local dir="$out/$2"
  "$build/bin/ascento" scenario run "$1" --set "$3" --out "$dir" --signals --no-progress \
    >"$dir.log" 2>&1 || { cat "$dir.log" >&2; echo "calibrate.sh: the run $2 failed (above)" >&2; exit 1; }
  echo "$dir/$(basename "$1" .yaml)/signals"
}

runs=()
for s in "${scales[@]}"; do
  runs+=("$s=$(run "$root/components/jump/calibration/jump_calibration.yaml" "scale-$s" "scale=$s")")
done
cd "$root"
echo "## Fit (jumps at fixed torque scales)"
"$build/bin/ascento_jump_calibrate" --config config/robot.yaml --config config/jump.yaml "${runs[@]}"

checks=()
for h in "${heights[@]}"; do
  checks+=("$h=$(run "$root/test/scenarios/jump_on_spot.yaml" "apex-$h" "apex_m=$h")")
done
echo
echo "## Held out: jumps at requested heights, the model as config/jump.yaml has it"
# The tolerance the jump promises (components/jump/README.md).
"$build/bin/ascento_jump_calibrate" --heights --tolerance 0.03 "${checks[@]}"
