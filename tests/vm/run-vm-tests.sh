#!/bin/sh
# run-vm-tests.sh --build BUILD_DIR [--cache DIR] [--filter GTEST_FILTER] [--timeout S] GROUP...
#
# Runs the kernel-facing tests of GROUP (tests/vm/groups/<GROUP>/) inside a QEMU VM that boots
# Debian's own kernel under TCG emulation: fetches and caches the kernel (fetch-kernel.sh),
# packs an initramfs with busybox, the group's modules, tools and test binaries
# (build-initramfs.sh), boots it, and reads the serial console. Exits 0 only when the VM said
# "DCVM DONE" with no failure and at least one pass. docs/kernel-vm-tests.md explains it all.
set -eu
here="$(cd "$(dirname "$0")" && pwd)"
build=""
cache="${DARTCATCH_VM_CACHE:-}"
filter=""
timeout_s=600
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --cache) cache="$2"; shift 2 ;;
    --filter) filter="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    --*) echo "run-vm-tests: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ -n "$build" ] && [ $# -gt 0 ] || { echo "usage: $0 --build BUILD_DIR [--cache DIR] [--filter F] [--timeout S] GROUP..." >&2; exit 2; }
build="$(cd "$build" && pwd)"

for tool in qemu-system-x86_64 busybox cpio xz apt-get dpkg-deb strip ldd; do
  command -v "$tool" >/dev/null 2>&1 || {
    echo "run-vm-tests: '$tool' is missing; deploy/install-deps.sh installs what the VM tests need" >&2
    exit 1
  }
done
if [ -z "$cache" ]; then
  if mkdir -p /var/cache/dartcatch-vm 2>/dev/null && [ -w /var/cache/dartcatch-vm ]; then
    cache=/var/cache/dartcatch-vm
  else
    cache="$build/vm-cache"
  fi
fi

t0="$(date +%s.%N)"
kernel_dir="$("$here/fetch-kernel.sh" "$cache")"
tk="$(date +%s.%N)"
# A group's optional `prepare KERNEL_DIR CACHE` adds what Debian's kernel package lacks (the gpio
# group builds gpio-sim.ko into KERNEL_DIR); it caches its work in CACHE.
for group in "$@"; do
  if [ -x "$here/groups/$group/prepare" ]; then
    "$here/groups/$group/prepare" "$kernel_dir" "$cache" || { echo "run-vm-tests: FAILED: preparing group $group" >&2; exit 1; }
  fi
done
t1="$(date +%s.%N)"
name="$(echo "$*" | tr ' ' '-')"
mkdir -p "$build/vm"
initrd="$build/vm/initramfs-$name.cpio"
console="$build/vm/console-$name.log"
"$here/build-initramfs.sh" "$kernel_dir" "$build" "$initrd" "$@"
t2="$(date +%s.%N)"

groups="$(echo "$*" | tr ' ' ',')"
append="console=ttyS0 panic=-1 quiet loglevel=3 dartcatch.groups=$groups"
[ -n "$filter" ] && append="$append dartcatch.filter=$filter"
echo "run-vm-tests: booting $(cat "$kernel_dir/kernel-version") under TCG for: $*"
# Low priority: the VM must not take the cores from whatever else runs (CI has two).
status=0
nice -n 19 timeout "$timeout_s" qemu-system-x86_64 -accel tcg -cpu "${DCVM_CPU:-max}" -m 1G -smp "${DCVM_SMP:-2}" -nographic -no-reboot -nic none \
  -kernel "$kernel_dir/vmlinux" -initrd "$initrd" -append "$append" < /dev/null > "$console" 2>&1 || status=$?
t3="$(date +%s.%N)"
tr -d '\r' < "$console" | grep -v '^\s*$' || true

timing="$(awk -v a="$t0" -v k="$tk" -v b="$t1" -v c="$t2" -v d="$t3" 'BEGIN { printf "kernel %.1f s, prepare %.1f s, initramfs %.1f s, VM %.1f s, total %.1f s", k - a, b - k, c - b, d - c, d - a }')"
echo "run-vm-tests: $timing"
if [ "$status" -eq 124 ]; then
  echo "run-vm-tests: FAILED: the VM did not power off within $timeout_s s (console: $console)" >&2
  exit 1
fi
done_line="$(tr -d '\r' < "$console" | grep '^DCVM DONE' | tail -n 1 || true)"
if [ -z "$done_line" ]; then
  echo "run-vm-tests: FAILED: the VM never reported DCVM DONE (qemu exit $status; console: $console)" >&2
  exit 1
fi
pass="$(echo "$done_line" | sed -n 's/.*pass=\([0-9]*\).*/\1/p')"
fail="$(echo "$done_line" | sed -n 's/.*fail=\([0-9]*\).*/\1/p')"
if [ "$fail" != 0 ] || [ "$pass" = 0 ]; then
  echo "run-vm-tests: FAILED: $fail failed, $pass passed:" >&2
  tr -d '\r' < "$console" | grep '^DCVM RESULT .* FAIL' >&2 || true
  exit 1
fi
echo "run-vm-tests: $pass passed, 0 failed"
