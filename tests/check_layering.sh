#!/bin/sh
# Enforces the one-way layering drivers -> shm -> rt -> tools: no file of a layer includes a
# header of a layer above it. Run by ctest (label unit); prints every offending include.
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

check drivers shm rt tools
check shm rt tools
check rt tools

[ "$status" -eq 0 ] && echo "layering: ok (drivers -> shm -> rt -> tools)"
exit "$status"
