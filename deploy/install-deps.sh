#!/bin/sh
# Installs every Debian 12 package that dartcatch's build, tests and tools need. Idempotent:
# packages already present are not touched, and apt is only called when something is missing.
set -eu

PACKAGES="
  g++ cmake ninja-build pkg-config
  libeigen3-dev
  libgtest-dev libgmock-dev
  libboost-dev
  libopencv-core-dev libopencv-imgproc-dev
  libaravis-dev libusb-1.0-0-dev zlib1g-dev aravis-tools-cli
  qemu-system-x86 busybox-static cpio xz-utils binutils
  can-utils iproute2
  libgpiod-dev gpiod make gcc-12 libelf1
"
# The qemu and can-utils lines are for the kernel VM tests (tests/vm, docs/kernel-vm-tests.md):
# QEMU boots Debian's kernel (fetched at test time, not installed) with an initramfs of busybox,
# cpio and the test binaries; can-utils (candump, cansend) and iproute2 (ip, tc) are copied into
# the VM. Last line: libgpiod-dev for the GPIO trigger source (drivers/src/trigger/gpio_*); gpiod
# (gpioinfo) is copied into the VM; make, gcc-12 (the compiler of Debian's 6.1 kernel) and
# libelf1 (for the prebuilt kbuild tools) build gpio-sim at test time (tests/vm/build-gpio-sim.sh).

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "install-deps: all packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages:$missing; run as root (or: sudo $0)" >&2
  exit 1
fi

echo "install-deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends $missing
