#!/bin/sh
# build-initramfs.sh KERNEL_DIR BUILD_DIR OUT.cpio GROUP...: packs the VM's root file system.
#
# It holds busybox (the shell and the usual tools), init (tests/vm/init), and for every test
# group named (tests/vm/groups/<group>/):
#   modules   kernel modules to load, one name a line (dependencies are added here)
#   tools     host programs the tests use (candump, ip, ...), copied with the libraries ldd names
#   binaries  the project's programs, relative to the build folder, copied stripped with theirs
#   files     files from the source tree the tests read (copied under /dc/src/, same paths)
#   run.sh    the group's test script, run by init
#   (prepare, run on the host by run-vm-tests.sh before this, is not copied)
# The archive is an uncompressed newc cpio: the kernel unpacks it faster than it could
# decompress one under TCG emulation.
set -eu
kernel_dir="$1"; build="$2"; out="$3"; shift 3
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
kver="$(cat "$kernel_dir/kernel-version")"
root="$(mktemp -d)"
trap 'rm -rf "$root"' EXIT

say() { echo "build-initramfs: $*" >&2; }

mkdir -p "$root/bin" "$root/sbin" "$root/dev" "$root/proc" "$root/sys" "$root/tmp" "$root/run" \
  "$root/lib/modules/$kver" "$root/dc/groups" "$root/dc/src" "$root/etc"
cp "$(command -v busybox)" "$root/bin/busybox"
cp "$here/init" "$root/init"
chmod +x "$root/init"
: > "$root/etc/passwd"

# A program and every shared library it needs, at the same paths as on the host.
copy_with_libs() {  # copy_with_libs HOST_PATH [TARGET_PATH]
  target="${2:-$1}"
  mkdir -p "$root$(dirname "$target")"
  if [ "${STRIP:-1}" = 1 ] && strip --strip-debug -o "$root$target" "$1" 2>/dev/null; then :; else cp "$1" "$root$target"; fi
  ldd "$1" 2>/dev/null | sed -n 's/.*=> \(\/[^ ]*\) .*/\1/p; s/^[[:space:]]*\(\/[^ ]*\) .*/\1/p' | while read -r lib; do
    if [ ! -e "$root$lib" ]; then
      mkdir -p "$root$(dirname "$lib")"
      cp -L "$lib" "$root$lib"
    fi
  done
}

# A module by name ('-' and '_' are the same to the kernel), with what modules.dep says it needs.
add_module() {
  dashed="$(echo "$1" | tr '_' '-')"
  under="$(echo "$1" | tr '-' '_')"
  line="$(grep -E "/($dashed|$under)\.ko(\.xz)?:" "$kernel_dir/lib/modules/$kver/modules.dep" | head -n 1)"
  [ -n "$line" ] || { say "kernel module '$1' is not in $kernel_dir (fetch-kernel.sh extracts only some folders)"; exit 1; }
  for rel in $(echo "$line" | tr -d ':'); do
    [ -e "$root/lib/modules/$kver/$rel" ] && continue
    mkdir -p "$root/lib/modules/$kver/$(dirname "$rel")"
    cp "$kernel_dir/lib/modules/$kver/$rel" "$root/lib/modules/$kver/$rel"
  done
}

for group in "$@"; do
  g="$here/groups/$group"
  [ -d "$g" ] || { say "no test group '$group' (tests/vm/groups/)"; exit 1; }
  mkdir -p "$root/dc/groups/$group"
  cp "$g/run.sh" "$root/dc/groups/$group/run.sh"
  chmod +x "$root/dc/groups/$group/run.sh"
  for f in "$g"/*; do
    case "${f##*/}" in run.sh|modules|tools|binaries|files|prepare) ;; *) cp "$f" "$root/dc/groups/$group/" ;; esac
  done
  if [ -f "$g/modules" ]; then
    grep -v '^#' "$g/modules" | while read -r m; do [ -z "$m" ] || add_module "$m"; done
    grep -v '^#' "$g/modules" | sed '/^$/d' > "$root/dc/groups/$group/modules"
  fi
  if [ -f "$g/tools" ]; then
    grep -v '^#' "$g/tools" | while read -r t; do
      [ -z "$t" ] && continue
      path="$(command -v "$t")" || { say "host program '$t' is missing (deploy/install-deps.sh installs it)"; exit 1; }
      STRIP=0 copy_with_libs "$path" "/usr/bin/$t"
    done
  fi
  if [ -f "$g/binaries" ]; then
    grep -v '^#' "$g/binaries" | while read -r b; do
      [ -z "$b" ] && continue
      [ -x "$build/$b" ] || { say "$build/$b is not built (cmake --build the dev preset first)"; exit 1; }
      copy_with_libs "$build/$b" "/dc/bin/${b##*/}"
    done
  fi
  if [ -f "$g/files" ]; then
    grep -v '^#' "$g/files" | while read -r f; do
      [ -z "$f" ] && continue
      mkdir -p "$root/dc/src/$(dirname "$f")"
      cp "$src/$f" "$root/dc/src/$f"
    done
  fi
done

for f in modules.order modules.builtin; do
  [ -f "$kernel_dir/lib/modules/$kver/$f" ] && cp "$kernel_dir/lib/modules/$kver/$f" "$root/lib/modules/$kver/"
done
busybox depmod -b "$root" "$kver"
(cd "$root" && find . | cpio -o -H newc --quiet) > "$out"
say "$(du -h "$out" | cut -f1) initramfs for groups: $*"
