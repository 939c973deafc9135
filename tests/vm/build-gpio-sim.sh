#!/bin/sh
# build-gpio-sim.sh KERNEL_DIR CACHE_DIR: puts gpio-sim.ko, built for the kernel in KERNEL_DIR
# (fetch-kernel.sh's folder), into KERNEL_DIR/lib/modules/<version>/extra/ and refreshes its
# modules.dep, so a test group can list gpio-sim in its `modules`.
#
# Debian's 6.1 kernel does not build gpio-sim. It is built here as an out-of-tree module from
# Debian's own packages of the same version: three files of linux-source-6.1 (gpio-sim.c,
# gpiolib.h, kernel/irq/irq_sim.c, whose IRQ simulator the kernel does not build either) against
# linux-headers-<abi>-amd64, -common and linux-kbuild-6.1, all fetched with apt-get download and
# unpacked in a temporary folder (never installed, never committed). The module is cached in
# CACHE_DIR/gpio-sim_<package version>/, so only the first run downloads (~155 MB) and builds.
set -eu
kernel_dir="$1"; cache="$2"
say() { echo "build-gpio-sim: $*" >&2; }

kver="$(cat "$kernel_dir/kernel-version")"          # 6.1.0-58-amd64
abi="${kver%-amd64}"                                # 6.1.0-58
series="$(echo "$kver" | cut -d. -f1-2)"            # 6.1
version="${kernel_dir##*_}"                         # fetch-kernel's folder is <package>_<version>
case "$version" in
  [0-9]*) ;;
  *) say "cannot tell the kernel package version from $kernel_dir"; exit 1 ;;
esac
built="$cache/gpio-sim_$version"
moddir="$kernel_dir/lib/modules/$kver"

install_module() {
  if ! cmp -s "$built/gpio-sim.ko" "$moddir/extra/gpio-sim.ko" 2>/dev/null; then
    mkdir -p "$moddir/extra"
    cp "$built/gpio-sim.ko" "$moddir/extra/gpio-sim.ko"
    busybox depmod -b "$kernel_dir" "$kver"
  fi
}

if [ -f "$built/ready" ]; then
  install_module
  exit 0
fi

t0="$(date +%s)"
work="$(mktemp -d "$cache/gpio-sim-build.XXXXXX")"
chmod 0777 "$work"  # apt-get download writes as the _apt user
trap 'rm -rf "$work"' EXIT
pkgs="linux-source-$series=$version linux-headers-$abi-amd64=$version linux-headers-$abi-common=$version linux-kbuild-$series=$version"
say "downloading $pkgs (about 155 MB, once per kernel version)"
# shellcheck disable=SC2086
if ! (cd "$work" && apt-get download -q $pkgs >&2); then
  say "download failed; updating the package lists and trying again"
  apt-get update -qq >&2
  # shellcheck disable=SC2086
  (cd "$work" && apt-get download -q $pkgs >&2) || {
    say "Debian's archive has no linux-source/headers/kbuild $version to match kernel $kver"
    exit 1
  }
fi

t1="$(date +%s)"
# Only three files out of the source tarball: tar stops reading once it has them (--occurrence),
# which ends the pipe early (dpkg-deb then complains of a broken pipe: expected).
mkdir -p "$work/src" "$work/root" "$work/mod"
srcdir="linux-source-$series"
dpkg-deb --fsys-tarfile "$work"/linux-source-*.deb 2>/dev/null | tar -xO "./usr/src/$srcdir.tar.xz" 2>/dev/null | xz -dc 2>/dev/null |
  tar -x -C "$work/src" --occurrence "$srcdir/drivers/gpio/gpio-sim.c" "$srcdir/drivers/gpio/gpiolib.h" \
    "$srcdir/kernel/irq/irq_sim.c" 2>/dev/null || true
for f in drivers/gpio/gpio-sim.c drivers/gpio/gpiolib.h kernel/irq/irq_sim.c; do
  [ -f "$work/src/$srcdir/$f" ] || { say "$f is not in linux-source-$series $version"; exit 1; }
done
for deb in "$work"/linux-headers-*.deb "$work"/linux-kbuild-*.deb; do dpkg-deb -x "$deb" "$work/root"; done
t2="$(date +%s)"
headers="$work/root/usr/src/linux-headers-$kver"
# The headers' Makefile includes the -common tree by its absolute /usr/src path.
sed -i "s|include /usr/src/|include $work/root/usr/src/|" "$headers/Makefile"

# One module from two sources: gpio-sim itself (renamed: the module takes the name gpio-sim)
# and the IRQ simulator. irq_to_desc() is not exported to modules in 6.1, so the simulator's
# handle_simple_irq(irq_to_desc(irq)) becomes generic_handle_irq(irq), which does the same
# for an IRQ with the simple handler.
cp "$work/src/$srcdir/drivers/gpio/gpio-sim.c" "$work/mod/gpio-sim-main.c"
cp "$work/src/$srcdir/drivers/gpio/gpiolib.h" "$work/mod/"
sed 's/handle_simple_irq(irq_to_desc(\([a-z_]*\)))/generic_handle_irq(\1)/' "$work/src/$srcdir/kernel/irq/irq_sim.c" > "$work/mod/irq_sim.c"
grep -q 'generic_handle_irq(' "$work/mod/irq_sim.c" || { say "irq_sim.c of $version no longer has the expected handle_simple_irq call"; exit 1; }
printf 'obj-m := gpio-sim.o\ngpio-sim-y := gpio-sim-main.o irq_sim.o\n' > "$work/mod/Kbuild"
say "building gpio-sim.ko for $kver"
nice -n 19 make -s -C "$headers" M="$work/mod" modules >&2 2>"$work/make.log" || { cat "$work/make.log" >&2; exit 1; }
mkdir -p "$work/out"
strip --strip-debug -o "$work/out/gpio-sim.ko" "$work/mod/gpio-sim.ko"
rm -rf "$built"
mv "$work/out" "$built"
touch "$built/ready"
t3="$(date +%s)"
say "built and cached in $built in $((t3 - t0)) s (download $((t1 - t0)) s, unpacking $((t2 - t1)) s, build $((t3 - t2)) s)"
install_module
