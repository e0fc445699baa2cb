#!/usr/bin/env bash
# Prepares what the QEMU CAN test needs.
#   prepare.sh kernel                      fetch the Debian kernel package and keep vmlinuz and the
#                                          CAN modules in $ASCENTO_QEMU_KERNEL_DIR (set-up step)
#   prepare.sh initramfs OUT_DIR GUEST_BIN [CONFIG DYNAMIC_BIN...]
#                                          build OUT_DIR/initramfs.gz (busybox, modules, the
#                                          guest program, /init); fetches the kernel if missing.
#                                          With CONFIG (hardware.yaml, as /etc/ascento/) and the
#                                          dynamic executables (the driver nodes, the DDS peer):
#                                          each with every shared library `ldd` names (Fast DDS,
#                                          libstdc++, glibc and its loader) at its host path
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

# Copies a dynamic executable and its shared libraries (resolved, at their host paths) into the
# guest root, so the guest's loader finds them where the host's does.
copy_dynamic() {
  local root=$1 bin=$2 lib
  cp "$bin" "$root/bin/"
  chmod 755 "$root/bin/$(basename "$bin")"
  strip --strip-debug "$root/bin/$(basename "$bin")" 2>/dev/null || true  # a smaller initramfs
  for lib in $(ldd "$bin" | awk '/=> \//{print $3} $1 ~ /^\/.*ld-linux/{print $1}'); do
    [ -e "$root$lib" ] && continue
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done
}

build_initramfs() {
  local out=$1 guest=$2 config=${3:-}
  local dynamic=("${@:4}")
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
  if [ -n "$config" ]; then
    mkdir -p "$root/etc/ascento" "$root/dev/shm"
    cp "$config" "$root/etc/ascento/hardware.yaml"
    local b
    for b in "${dynamic[@]}"; do copy_dynamic "$root" "$b"; done
  fi
  cp "$HERE/guest_init.sh" "$root/init"
  chmod 755 "$root/init" "$root/bin/ascento_can_guest"
  (cd "$root" && find . | "$busybox" cpio -o -H newc 2>/dev/null) | gzip -1 > "$out/initramfs.gz.tmp"
  mv "$out/initramfs.gz.tmp" "$out/initramfs.gz"
  cp "$KDIR/vmlinuz" "$out/vmlinuz"
}

case "${1:-}" in
  kernel) fetch_kernel ;;
  initramfs) [ $# -ge 3 ] ||
               { echo "usage: $0 initramfs OUT_DIR GUEST_BIN [CONFIG DYNAMIC_BIN...]" >&2; exit 2; }
             mkdir -p "$2"; build_initramfs "${@:2}" ;;
  *) echo "usage: $0 kernel | initramfs OUT_DIR GUEST_BIN [CONFIG DYNAMIC_BIN...]" >&2; exit 2 ;;
esac
