#!/bin/sh
# gltf_validate.sh WRITER OUT_DIR: write sample files with the glTF shim
# (tests/cli/gltf_write_samples.c) and run the Khronos glTF-Validator on them
# (tests/tools/gltf_validate.mjs). Exits 77 (skipped) without node, without
# the installed gltf-validator package or without ../shared/data.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
writer=$1
out=$2
command -v node >/dev/null 2>&1 || { echo "gltf_validate: node not found, skipped"; exit 77; }
[ -d "$here/../node_modules/gltf-validator" ] || { echo "gltf_validate: node_modules/gltf-validator missing (npm ci), skipped"; exit 77; }
rm -rf "$out"
mkdir -p "$out"
list=$("$writer" "$out")
rc=$?
[ $rc -eq 77 ] && exit 77
[ $rc -eq 0 ] || { echo "gltf_validate: the writer failed ($rc)"; exit 1; }
# shellcheck disable=SC2086
exec node "$here/tools/gltf_validate.mjs" $list
