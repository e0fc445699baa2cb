#!/usr/bin/env bash
# The real-kernel CAN test: boots a QEMU guest (software emulation) with vcan and two emulated
# CAN controllers on one QEMU CAN bus, runs the driver and the EPOS4 emulator in it, and checks
# the results the guest prints on its serial console. With CONFIG and the binaries it also runs
# the wheel_driver node process on the controller pair and the hip_driver node process on vcan0,
# each with a Fast DDS peer in the guest.
#   run_qemu_test.sh OUT_DIR GUEST_BIN [CONFIG WHEEL_NODE_BIN HIP_NODE_BIN PEER_BIN]
set -euo pipefail
out=$1
guest=$2
nodes=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
command -v qemu-system-x86_64 >/dev/null || { echo "qemu-system-x86_64 missing (scripts/setup.sh)"; exit 1; }
"$here/prepare.sh" initramfs "$out" "${@:2}"

log="$out/console.log"
start=$(date +%s.%N)
timeout 240 qemu-system-x86_64 -m 512 -smp 2 -nographic -no-reboot -nic none \
  -kernel "$out/vmlinuz" -initrd "$out/initramfs.gz" \
  -append "console=ttyS0 rdinit=/init quiet panic=-1" \
  -object can-bus,id=canbus0 \
  -device kvaser_pci,canbus=canbus0 -device kvaser_pci,canbus=canbus0 \
  </dev/null >"$log" 2>&1 || true
end=$(date +%s.%N)
clean="$out/console.txt"
tr -d '\r' <"$log" >"$clean"  # grep a file, not a pipe: grep -q exiting early would fail a pipeline
grep -E "^(CHECK|RESULT|===|driver|fault|GUEST|node:)" "$clean" || true
awk -v a="$start" -v b="$end" 'BEGIN{printf "qemu wall time: %.1f s\n", b - a}'

fail=0
grep -q "GUEST_DONE" "$clean" || { echo "FAIL: the guest did not finish (see $log)"; fail=1; }
if grep -q "^CHECK .* FAIL" "$clean"; then
  echo "FAIL: checks failed in the guest"
  fail=1
fi
required=(filter_pass filter_reject kernel_stamp_in_window error_passive_seen bus_off_seen
          restarted_seen loopback_1000_frames identity_mismatch_refused bring_up_operational
          torque_round_trip wheels_turn_forward operational_throughout receive_stamps_not_in_future
          receive_stamps_recent
          nan_command_rejected nan_command_not_sent watchdog_zero_torque_sent
          watchdog_zero_torque_reported watchdog_keeps_enabled link_bitrate
          link_down_faults_driver link_down_send_fails recovered_after_link_cycle
          torque_after_recovery shutdown_sent hip_zeroed hip_zero_offsets hip_tracks_target
          hip_reports_impedance hip_watchdog_damping hip_shutdown_sent)
if [ -n "$nodes" ]; then
  # The wheel_driver node process over Fast DDS (dds_peer.cpp) and the emulator's view of it.
  required+=(dds_discovery dds_wheel_state_enabled dds_heartbeat_active dds_no_request_at_start
             dds_bus_voltage_reported dds_torque_round_trip dds_wheels_follow_emulator
             dds_state_stamped_at_receive dds_watchdog_zero_torque dds_watchdog_keeps_enabled
             dds_malformed_moves_nothing dds_malformed_counted_in_heartbeat
             dds_malformed_keeps_enabled dds_low_voltage_in_wheel_state dds_sit_down_requested
             dds_sit_down_reason dds_sit_down_keeps_enabled dds_sit_down_withdrawn
             dds_peer_exit dds_node_exit dds_node_stopped_drives dds_torque_reached_emulator
             dds_hip_discovery dds_hip_zeroed_and_tracking dds_hip_enabled dds_hip_watchdog_damping
             dds_hip_malformed_moves_nothing dds_hip_malformed_counted_in_heartbeat
             dds_hip_sit_down_requested dds_hip_sit_down_reason dds_hip_sit_down_withdrawn
             dds_hip_peer_exit dds_hip_node_exit dds_hip_node_stopped_actuators)
fi
for c in "${required[@]}"; do
  grep -q "^CHECK $c PASS" "$clean" || { echo "FAIL: check '$c' did not pass"; fail=1; }
done
# Both driver runs (vcan and the controller pair) must reach at least this loop rate. The guest
# CPU is emulated (TCG) and the host shared: 550-920 Hz idle, 140-500 Hz with DDS in the guest
# and the host's two cores loaded 3-4x. The figure itself is printed, not judged; the floor only
# catches a loop that is broken (e.g. blocking for its 10 ms poll timeout every cycle).
min_rate=${ASCENTO_QEMU_MIN_RATE_HZ:-100}
rates=$(awk '/^RESULT cycle_rate_hz/{print $3}' "$clean")
[ "$(echo "$rates" | wc -w)" -eq 2 ] || { echo "FAIL: expected two cycle rates, got '$rates'"; fail=1; }
for r in $rates; do
  awk -v r="$r" -v m="$min_rate" 'BEGIN{exit !(r >= m)}' || { echo "FAIL: cycle rate $r Hz < $min_rate Hz"; fail=1; }
done
[ $fail -eq 0 ] && echo "PASS"
exit $fail
