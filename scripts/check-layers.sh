#!/usr/bin/env bash
# check-layers.sh [SOURCE_DIR]: the library layering of docs/architecture.md,
# checked on the sources' #include lines. A library includes the public
# headers (bn/..., scn/...) of the libraries below it and no other:
#
#   core                                   (bottom)
#   validator  on core                     (the spec's rules: the gate of every load)
#   scene      on validator, core          (the static scene, Embree, L_s)
#   baker      on scene, validator, core
#   reference  on scene, validator, core
#   runtime    on validator, core          (never on scene, baker, reference)
#   bench      on baker, reference, runtime, validator, core
#   cli        on everything above         (top)
#
# Prints each include that breaks the rule (file:line, the header, its
# owner) and exits 1 if there is one; 0 otherwise.
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"

declare -A allowed=(
  [core]="core"
  [scene]="scene validator core"
  [baker]="baker scene validator core"
  [reference]="reference scene validator core"
  [runtime]="runtime validator core"
  [validator]="validator core"
  [bench]="bench baker reference runtime validator core"
  [cli]="cli bench baker reference runtime validator core"
)
libs="core scene baker reference runtime validator bench cli"

# owner HEADER: the library whose include/ folder holds HEADER
owner() {
  local h=$1
  for l in $libs; do
    if [ -f "$l/include/$h" ]; then echo "$l"; return; fi
  done
  echo "?"
}

bad=0 checked=0
for lib in $libs; do
  while IFS=: read -r file line text; do
    h=$(sed -E 's/.*#include "([^"]+)".*/\1/' <<<"$text")
    case "$h" in */*) ;; *) continue ;; esac
    o=$(owner "$h")
    checked=$((checked + 1))
    case " ${allowed[$lib]} " in
      *" $o "*) ;;
      *) echo "check-layers: $file:$line: $lib includes $h (owned by $o)"; bad=$((bad + 1)) ;;
    esac
  done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include "' "$lib" --include='*.c' --include='*.h' --include='*.cpp' --include='*.hpp' || true)
done
echo "check-layers: $checked includes of public headers checked, $bad against the layering"
[ "$bad" -eq 0 ]
