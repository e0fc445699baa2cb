#!/usr/bin/env bash
# Regenerates closed_loop_reference.mcap, the replay regression test's reference recording:
# runs config/deployments/sim-recorded.yaml (simulator, estimator, LQR, supervisor, scripted
# operator and the recorder, lockstep, the recorder an expected reader) with the project's
# launcher, checks that the new file replays exactly into the current estimator and LQR cores
# (replay_check), and only then replaces the committed file. Prints what it wrote.
#
#   test/replay/data/regenerate.sh [BUILD_DIR]      (default: <repo>/build; build it first)
#
# Regenerate on purpose only (a core's behaviour, its parameters or the simulator changed) and
# say why in the commit.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out="$here/closed_loop_reference.mcap"
for exe in ascento-launch ascento_sim ascento_estimator ascento_lqr ascento_supervisor \
           ascento_operator_script ascento_recorder ascento-info replay_check; do
  if [ ! -x "$build/bin/$exe" ]; then
    echo "regenerate.sh: $build/bin/$exe is missing: build first (cmake --build $build)" >&2
    exit 2
  fi
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
domain=${ASCENTO_DOMAIN_ID:-97}
echo "recording config/deployments/sim-recorded.yaml (DDS domain $domain) in $work ..."
cd "$work"
if ! ASCENTO_SOURCE_DIR="$root" "$build/bin/ascento-launch" "$root/config/deployments/sim-recorded.yaml" \
       --domain "$domain" --log-dir log --quiet; then
  echo "regenerate.sh: the deployment failed; logs:" >&2
  tail -n 20 log/*.log >&2
  exit 1
fi
echo "simulator: $(grep -h '"steps"' log/simulator.log | tail -n 1)"
echo "recorder:  $(grep -h '"lost_total"' log/recorder.log | tail -n 1)"

echo "checking that the new recording replays exactly into the current cores ..."
if ! "$build/bin/replay_check" sim-recorded.mcap; then
  echo "regenerate.sh: the new recording does not replay exactly; $out left unchanged" >&2
  exit 1
fi

cp sim-recorded.mcap "$out"
echo "wrote $out ($(stat -c %s "$out") bytes, sha256 $(sha256sum "$out" | cut -d' ' -f1))"
"$build/bin/ascento-info" "$out"
