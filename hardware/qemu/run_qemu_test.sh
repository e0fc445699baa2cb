#!/usr/bin/env bash
# The real-kernel CAN test: boots a QEMU guest (software emulation) with vcan and two emulated
# CAN controllers on one QEMU CAN bus, runs the driver and the EPOS4 emulator in it, and checks
# the results the guest prints on its serial console.
#   run_qemu_test.sh OUT_DIR GUEST_BIN
set -euo pipefail
out=$1
guest=$2
here=$(cd "$(dirname "$0")" && pwd)
command -v qemu-system-x86_64 >/dev/null || { echo "qemu-system-x86_64 missing (scripts/setup.sh)"; exit 1; }
"$here/prepare.sh" initramfs "$out" "$guest"

log="$out/console.log"
start=$(date +%s.%N)
timeout 150 qemu-system-x86_64 -m 256 -smp 2 -nographic -no-reboot -nic none \
  -kernel "$out/vmlinuz" -initrd "$out/initramfs.gz" \
  -append "console=ttyS0 rdinit=/init quiet panic=-1" \
  -object can-bus,id=canbus0 \
  -device kvaser_pci,canbus=canbus0 -device kvaser_pci,canbus=canbus0 \
  </dev/null >"$log" 2>&1 || true
end=$(date +%s.%N)
clean="$out/console.txt"
tr -d '\r' <"$log" >"$clean"  # grep a file, not a pipe: grep -q exiting early would fail a pipeline
grep -E "^(CHECK|RESULT|===|driver|fault|GUEST)" "$clean" || true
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
for c in "${required[@]}"; do
  grep -q "^CHECK $c PASS" "$clean" || { echo "FAIL: check '$c' did not pass"; fail=1; }
done
# Both driver runs (vcan and the controller pair) must reach at least this loop rate. The guest
# CPU is emulated and the host shared: 550-920 Hz is typical here, 480 Hz was seen under load;
# the floor catches a loop that is broken (e.g. sleeping a tick per cycle), not a slow machine.
min_rate=${ASCENTO_QEMU_MIN_RATE_HZ:-300}
rates=$(awk '/^RESULT cycle_rate_hz/{print $3}' "$clean")
[ "$(echo "$rates" | wc -w)" -eq 2 ] || { echo "FAIL: expected two cycle rates, got '$rates'"; fail=1; }
for r in $rates; do
  awk -v r="$r" -v m="$min_rate" 'BEGIN{exit !(r >= m)}' || { echo "FAIL: cycle rate $r Hz < $min_rate Hz"; fail=1; }
done
[ $fail -eq 0 ] && echo "PASS"
exit $fail
