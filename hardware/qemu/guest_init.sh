#!/bin/sh
# /init of the QEMU guest: loads the kernel CAN stack, then runs the hardware test programs on
# vcan0 and on two emulated SJA1000 controllers (kvaser_pci) sharing one QEMU CAN bus.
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
echo "GUEST_DONE $(cut -d' ' -f1 /proc/uptime)"
poweroff -f
