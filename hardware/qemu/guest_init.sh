#!/bin/sh
# /init of the QEMU guest: loads the kernel CAN stack, then runs the hardware test programs on
# vcan0 and on two emulated SJA1000 controllers (kvaser_pci) sharing one QEMU CAN bus, then (if
# the initramfs carries them) the wheel_driver node process on the controller pair and the
# hip_driver node process on vcan0, each with a Fast DDS peer.
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
echo "GUEST_BOOTED $(cut -d' ' -f1 /proc/uptime)"
for m in can can-raw can-dev vcan sja1000 kvaser_pci; do
  insmod /lib/modules/$m.ko || echo "CHECK insmod_$m FAIL"
done
ip link add dev vcan0 type vcan && ip link set vcan0 up || echo "CHECK vcan_setup FAIL"
G=/bin/ascento_can_guest

echo "=== errors on vcan0"
$G errors vcan0

echo "=== identity mismatch on vcan0"
$G emulator vcan0 10 0x11110000 &
EMU=$!
sleep 1
$G driver vcan0 mismatch
kill -TERM $EMU; wait $EMU

echo "=== driver on vcan0"
$G emulator vcan0 20 &
EMU=$!
sleep 1
$G driver vcan0 ok
kill -TERM $EMU; wait $EMU

echo "=== hips on vcan0"
$G hip-emulator vcan0 30 &
EMU=$!
sleep 1
$G hip-driver vcan0
kill -TERM $EMU; wait $EMU

if [ -e /sys/class/net/can0 ] && [ -e /sys/class/net/can1 ]; then
  echo "=== driver on can0, emulator on can1 (kvaser_pci pair, 1 Mbit/s)"
  $G link can0 1000000 0
  $G link can1 1000000 0
  # The SJA1000 has one transmit buffer: the kernel queue in front of it must hold a cycle's
  # burst (up to 6 TPDOs plus heartbeats from the emulator side). The robot sets the same.
  ip link set can0 qlen 100
  ip link set can1 qlen 100
  $G emulator can1 30 &
  EMU=$!
  sleep 1
  $G driver can0 ok link-cycle
  kill -TERM $EMU; wait $EMU
  for i in can0 can1; do
    for s in rx_packets tx_packets rx_dropped tx_dropped rx_over_errors rx_errors tx_errors; do
      echo "RESULT ${i}_$s $(cat /sys/class/net/$i/statistics/$s)"
    done
  done
else
  echo "CHECK kvaser_pci_present FAIL no can0/can1"
fi
if [ -x /bin/ascento_can_dds_peer ]; then
  # The driver node processes over Fast DDS: UDP on loopback (discovery is multicast).
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  mount -t tmpfs tmpfs /tmp
  mount -t tmpfs tmpfs /dev/shm
  export LD_LIBRARY_PATH=/lib/x86_64-linux-gnu:/usr/lib/x86_64-linux-gnu
  # Guest-only timing. The emulated CPU runs the node, the peer and the emulator with their
  # Fast DDS threads (the wheel node's loop reaches 140-700 Hz here), and a loaded host stalls
  # the whole guest for seconds at times: liveness (PDO, heartbeat, feedback, SDO and identity
  # answers, which the SJA1000's RX overruns also lose) is the other runs' subject, so here it is
  # set far above such stalls; the watchdog gets 100 ms (commands come at 200 Hz). The low-battery thresholds are the robot's (hardware.yaml); the clear time
  # is shortened to keep the run short.
  CMD_MS=100
  LOW_MS=2000
  CLEAR_MS=1000
  CFG=/etc/ascento/hardware.yaml
  # A driver node process (the arguments after the first four) against the emulator started as
  # `$G $3`, with the DDS peer in mode $1 against it; SIGTERM to the node must end it with status
  # 0 after its core's shutdown frames. Checks dds_$2peer_exit, dds_$2node_exit; stderr in $4.
  node_with_peer() {
    peer=$1
    tag=$2
    emu_args=$3
    log=$4
    shift 4
    $G $emu_args &
    EMU=$!
    sleep 1
    "$@" 2>$log &
    NODE=$!
    ascento_can_dds_peer $peer $EMU $CMD_MS $LOW_MS $CLEAR_MS
    rc=$?
    [ $rc -eq 0 ] && echo "CHECK dds_${tag}peer_exit PASS" || echo "CHECK dds_${tag}peer_exit FAIL status $rc"
    kill -TERM $NODE
    wait $NODE
    rc=$?
    [ $rc -eq 0 ] && echo "CHECK dds_${tag}node_exit PASS" || echo "CHECK dds_${tag}node_exit FAIL status $rc"
    sleep 1
    kill -TERM $EMU; wait $EMU
    while read -r line; do echo "node: $line"; done <$log
  }
  if [ -e /sys/class/net/can0 ]; then
    echo "=== wheel_driver node process on can0 over Fast DDS, emulator on can1"
    # Shutdown: zero torque, controlword 0x06 + SYNC, NMT pre-operational.
    node_with_peer wheels "" "emulator can1 150 dds" /tmp/wheel_node.log \
      ascento_wheel_driver --config $CFG -p wheels.interface=can0 \
      -p wheels.pdo_timeout_ms=1000 -p wheels.heartbeat_timeout_ms=5000 \
      -p wheels.enable_timeout_ms=3000 -p wheels.sdo_timeout_ms=500 -p wheels.sdo_retries=5 \
      -p wheels.command_timeout_ms=$CMD_MS \
      -p wheels.low_voltage_time_ms=$LOW_MS -p wheels.low_voltage_clear_time_ms=$CLEAR_MS
  fi
  echo "=== hip_driver node process on vcan0 over Fast DDS, hip emulators on vcan0"
  # Shutdown: a damping setpoint, then disable.
  node_with_peer hips hip_ "hip-emulator vcan0 150 dds" /tmp/hip_node.log \
    ascento_hip_driver --config $CFG -p hips.interface=vcan0 \
    -p hips.feedback_timeout_ms=1000 -p hips.identify_timeout_ms=5000 \
    -p hips.command_timeout_ms=$CMD_MS \
    -p hips.low_voltage_time_ms=$LOW_MS -p hips.low_voltage_clear_time_ms=$CLEAR_MS
fi
echo "GUEST_DONE $(cut -d' ' -f1 /proc/uptime)"
poweroff -f
