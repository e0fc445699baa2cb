#!/usr/bin/env bash
# Regenerates a reference recording of the replay regression tests:
#   closed_loop (default)  closed_loop_reference.mcap from config/deployments/sim-recorded.yaml
#                          (simulator, estimator, LQR, supervisor, scripted operator, recorder)
#   maneuvers              maneuvers_reference.mcap from config/deployments/sim-recorded-maneuvers.yaml
#                          (the same with the jump and recovery controllers: a stand-up, a jump)
# It runs the deployment (lockstep, the recorder an expected reader) with the project's launcher,
# checks that the new file replays exactly into the current cores (replay_check, with the
# parameters the deployment gives the nodes), and only then replaces the committed file. Prints
# what it wrote.
#
#   test/replay/data/regenerate.sh [BUILD_DIR [closed_loop|maneuvers]]   (default: <repo>/build)
#
# Regenerate on purpose only (a core's behaviour, its parameters or the simulator changed) and
# say why in the commit. A lockstep run: run it alone, not beside another one.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
which=${2:-closed_loop}
case "$which" in
  closed_loop)
    deployment=sim-recorded
    out="$here/closed_loop_reference.mcap"
    executables="ascento_supervisor"
    check_args=()
    ;;
  maneuvers)
    deployment=sim-recorded-maneuvers
    out="$here/maneuvers_reference.mcap"
    executables="ascento_supervisor ascento_jump ascento_recovery"
    # The supervisor's overrides in the deployment file.
    check_args=(-p supervisor.fusion.wait_for_jump=true -p supervisor.fusion.wait_for_recovery=true)
    ;;
  *)
    echo "regenerate.sh: unknown reference '$which' (closed_loop or maneuvers)" >&2
    exit 2
    ;;
esac
for exe in ascento-launch ascento_sim ascento_estimator ascento_lqr $executables \
           ascento_operator_script ascento_recorder ascento-info replay_check; do
  if [ ! -x "$build/bin/$exe" ]; then
    echo "regenerate.sh: $build/bin/$exe is missing: build first (cmake --build $build)" >&2
    exit 2
  fi
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
domain=${ASCENTO_DOMAIN_ID:-97}
echo "recording config/deployments/$deployment.yaml (DDS domain $domain) in $work ..."
cd "$work"
if ! ASCENTO_SOURCE_DIR="$root" "$build/bin/ascento-launch" "$root/config/deployments/$deployment.yaml" \
       --domain "$domain" --log-dir log --quiet; then
  echo "regenerate.sh: the deployment failed; logs:" >&2
  tail -n 20 log/*.log >&2
  exit 1
fi
echo "simulator: $(grep -h '"steps"' log/simulator.log | tail -n 1)"
echo "recorder:  $(grep -h '"lost_total"' log/recorder.log | tail -n 1)"

echo "checking that the new recording replays exactly into the current cores ..."
if ! "$build/bin/replay_check" "$deployment.mcap" ${check_args[@]+"${check_args[@]}"}; then
  echo "regenerate.sh: the new recording does not replay exactly; $out left unchanged" >&2
  exit 1
fi

cp "$deployment.mcap" "$out"
echo "wrote $out ($(stat -c %s "$out") bytes, sha256 $(sha256sum "$out" | cut -d' ' -f1))"
"$build/bin/ascento-info" "$out"
