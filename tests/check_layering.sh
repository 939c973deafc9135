#!/bin/sh
# Enforces the one-way layering drivers -> shm -> rt -> tools: no file of a layer includes a
# header of a layer above it. firmware_host/ (the USB trigger controller) sits beside drivers/:
# it may include dartcatch/drivers/ but nothing higher, drivers/ does not include it, and its
# portable protocol core (firmware_host/protocol/, shared with the controller's firmware)
# includes only standard C++ headers and its own. Run by ctest (label unit); prints every
# offending include.
set -eu
root="$(cd "$(dirname "$0")/.." && pwd)"
status=0

check() {  # check LAYER_DIR FORBIDDEN_PREFIX...
  layer="$1"; shift
  [ -d "$root/$layer" ] || return 0
  for forbidden in "$@"; do
    if grep -rn --include='*.hpp' --include='*.cpp' --include='*.h' \
        "#include *[<\"]dartcatch/$forbidden/" "$root/$layer"; then
      echo "layering: $layer/ must not include dartcatch/$forbidden/ (a higher layer)" >&2
      status=1
    fi
  done
}

check drivers shm rt tools firmware_host
check firmware_host shm rt tools
check shm rt tools
check rt tools

# The protocol core: <name> without '.' or '/' (the C++ standard headers) or its own headers.
core="$root/firmware_host/protocol"
if [ -d "$core" ]; then
  if grep -rn --include='*.hpp' --include='*.cpp' --include='*.h' '^[[:space:]]*#[[:space:]]*include' "$core" |
      grep -v -E '#[[:space:]]*include[[:space:]]*(<[a-z_0-9]+>|"dartcatch/firmware_host/protocol/[a-z_0-9]+\.hpp")'; then
    echo "layering: firmware_host/protocol/ must include only standard C++ headers and its own (firmware shares it)" >&2
    status=1
  fi
fi

[ "$status" -eq 0 ] && echo "layering: ok (drivers -> shm -> rt -> tools; firmware_host beside drivers; portable protocol core)"
exit "$status"
