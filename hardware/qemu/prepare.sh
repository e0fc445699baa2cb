#!/usr/bin/env bash
# Prepares what the QEMU CAN test needs.
#   prepare.sh kernel                      fetch the Debian kernel package and keep vmlinuz and the
#                                          CAN modules in $ASCENTO_QEMU_KERNEL_DIR (set-up step)
#   prepare.sh initramfs OUT_DIR GUEST_BIN build OUT_DIR/initramfs.gz (busybox, modules, the
#                                          guest program, /init); fetches the kernel if missing
# The kernel is never installed on the host: it only boots inside QEMU (this machine's kernel
# has no CAN). Needs qemu-system-x86 and busybox-static (scripts/setup.sh installs them).
set -euo pipefail

KDIR=${ASCENTO_QEMU_KERNEL_DIR:-/var/cache/ascento/qemu-kernel}
HERE=$(cd "$(dirname "$0")" && pwd)
MODULES=(net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko
         drivers/net/can/sja1000/sja1000.ko drivers/net/can/sja1000/kvaser_pci.ko)

have_kernel() { [ -f "$KDIR/vmlinuz" ] && [ -f "$KDIR/modules/kvaser_pci.ko" ]; }

fetch_kernel() {
  have_kernel && return 0
  local pkg tmp
  # The image the linux-image-amd64 meta-package points at, so it exists in the archive.
  resolve() { apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}'; }
  pkg=$(resolve)
  if [ -z "$pkg" ] && [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq >/dev/null 2>&1 || true  # package lists may have been cleaned
    pkg=$(resolve)
  fi
  if [ -z "$pkg" ]; then
    echo "prepare.sh: cannot resolve linux-image-amd64 (run apt-get update)" >&2
    exit 1
  fi
  tmp=$(mktemp -d)
  chmod 755 "$tmp"
  (cd "$tmp" && apt-get download -q "$pkg" >/dev/null 2>&1) || {
    echo "prepare.sh: apt-get download $pkg failed" >&2
    exit 1
  }
  dpkg-deb -x "$tmp"/*.deb "$tmp/x"
  mkdir -p "$KDIR/modules"
  cp "$tmp"/x/boot/vmlinuz-* "$KDIR/vmlinuz"
  local mdir
  mdir=$(echo "$tmp"/x/lib/modules/*/kernel)
  for m in "${MODULES[@]}"; do cp "$mdir/$m" "$KDIR/modules/"; done
  echo "$pkg" > "$KDIR/VERSION"
  rm -rf "$tmp"
  echo "prepare.sh: kernel $pkg in $KDIR"
}

build_initramfs() {
  local out=$1 guest=$2
  fetch_kernel
  local busybox
  busybox=$(command -v busybox || true)
  [ -x /bin/busybox ] && busybox=/bin/busybox
  if [ -z "$busybox" ]; then
    echo "prepare.sh: busybox not found (install busybox-static)" >&2
    exit 1
  fi
  local root="$out/root"
  rm -rf "$root"
  mkdir -p "$root"/{bin,proc,sys,dev,tmp,lib/modules}
  cp "$busybox" "$root/bin/busybox"
  for a in sh mount insmod ip sleep cat cut kill poweroff echo head ls; do
    ln -s busybox "$root/bin/$a"
  done
  cp "$KDIR"/modules/*.ko "$root/lib/modules/"
  cp "$guest" "$root/bin/ascento_can_guest"
  cp "$HERE/guest_init.sh" "$root/init"
  chmod 755 "$root/init" "$root/bin/ascento_can_guest"
  (cd "$root" && find . | "$busybox" cpio -o -H newc 2>/dev/null) | gzip -1 > "$out/initramfs.gz.tmp"
  mv "$out/initramfs.gz.tmp" "$out/initramfs.gz"
  cp "$KDIR/vmlinuz" "$out/vmlinuz"
}

case "${1:-}" in
  kernel) fetch_kernel ;;
  initramfs) [ $# -eq 3 ] || { echo "usage: $0 initramfs OUT_DIR GUEST_BIN" >&2; exit 2; }
             mkdir -p "$2"; build_initramfs "$2" "$3" ;;
  *) echo "usage: $0 kernel | initramfs OUT_DIR GUEST_BIN" >&2; exit 2 ;;
esac
