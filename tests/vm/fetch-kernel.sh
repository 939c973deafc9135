#!/bin/sh
# fetch-kernel.sh CACHE_DIR: makes sure CACHE_DIR/<package>_<version>/ holds Debian's current amd64
# kernel as an uncompressed vmlinux, its version (kernel-version) and the module folders the test
# groups may need (lib/modules/<version>/, with modules.dep), and prints that folder's path.
#
# The kernel comes from Debian's archive at test time (apt-get download linux-image-<abi>-amd64,
# following the linux-image-amd64 metapackage, because Debian keeps only recent ABIs); it is
# unpacked into the cache, never installed on the host. A second run finds it and prints at once.
set -eu
cache="$1"
mkdir -p "$cache"

say() { echo "fetch-kernel: $*" >&2; }

pkg="$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[0-9].*-amd64\)$/\1/p' | head -n 1)"
if [ -z "$pkg" ]; then
  say "apt does not know linux-image-amd64; running apt-get update"
  apt-get update -qq >&2
  pkg="$(apt-cache depends linux-image-amd64 | sed -n 's/^ *Depends: \(linux-image-[0-9].*-amd64\)$/\1/p' | head -n 1)"
fi
[ -n "$pkg" ] || { say "cannot find the kernel package behind linux-image-amd64"; exit 1; }
version="$(apt-cache policy "$pkg" | sed -n 's/^ *Candidate: //p')"
dir="$cache/${pkg}_${version}"
if [ -f "$dir/ready" ]; then
  echo "$dir"
  exit 0
fi

say "downloading $pkg $version (about 70 MB, once)"
work="$(mktemp -d "$cache/download.XXXXXX")"
chmod 0777 "$work"  # apt-get download writes as the _apt user
trap 'rm -rf "$work"' EXIT
if ! (cd "$work" && apt-get download -q "$pkg=$version" >&2); then
  say "download failed; updating the package lists and trying again"
  apt-get update -qq >&2
  version="$(apt-cache policy "$pkg" | sed -n 's/^ *Candidate: //p')"
  dir="$cache/${pkg}_${version}"
  (cd "$work" && apt-get download -q "$pkg=$version" >&2)
fi
deb="$(ls "$work"/*.deb)"

# Only the kernel image and the module folders the test groups may need (see groups/*/modules).
mkdir -p "$work/root"
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$work/root" --wildcards \
  './boot/vmlinuz-*' \
  './lib/modules/*/modules.order' './lib/modules/*/modules.builtin' \
  './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*' \
  './lib/modules/*/kernel/net/sched/*' \
  './lib/modules/*/kernel/drivers/gpio/*' './lib/modules/*/kernel/drivers/usb/*' \
  './lib/modules/*/kernel/fs/configfs/*' 2>/dev/null || true
vmlinuz="$(ls "$work"/root/boot/vmlinuz-* | head -n 1)"
kver="${vmlinuz##*/vmlinuz-}"

# The bzImage holds an xz-compressed ELF vmlinux; QEMU boots the uncompressed one directly
# (PVH entry), which saves several seconds of decompression under TCG emulation.
mkdir -p "$work/out"
offset="$(LC_ALL=C grep -aboF "$(printf '\3757zXZ')" "$vmlinuz" | head -n 1 | cut -d: -f1)"
if [ -n "$offset" ]; then
  tail -c +"$((offset + 1))" "$vmlinuz" | xz -dc 2>/dev/null > "$work/out/vmlinux" || true
fi
if [ "$(head -c 4 "$work/out/vmlinux" 2>/dev/null | od -An -c | tr -d ' ')" = "177ELF" ]; then
  say "using the uncompressed vmlinux"
else
  say "could not cut vmlinux out of the bzImage; booting the bzImage"
  cp "$vmlinuz" "$work/out/vmlinux"
fi
mkdir -p "$work/out/lib"
cp -a "$work/root/lib/modules" "$work/out/lib/modules"
echo "$kver" > "$work/out/kernel-version"
# modules.dep for the subset, so build-initramfs.sh can add each module's dependencies.
busybox depmod -b "$work/out" "$kver"
rm -rf "$dir"
mv "$work/out" "$dir"
touch "$dir/ready"
say "cached in $dir"
echo "$dir"
