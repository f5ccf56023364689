#!/bin/sh
# rebake.sh: bake the inputs of test_golden into tests/golden/input/ with the
# fixtures' settings (tests/golden/CMakeLists.txt: bake_golden_sample and
# bake_glossy_sample), then rewrite the golden images from them:
#
#   tests/golden/rebake.sh BUILD_DIR        (e.g. build/test)
#
# Why the inputs are committed: the bake is byte-identical for a seed at any
# thread count on one machine, but was not across machines: the goldens
# written on one machine (and passed by CI there) failed on another with
# the same Debian packages (a clean export of the same commit): 1,640 of
# 16,384 pixels of cornell_classical.png differed by up to 18 levels, the
# debug views that read only the probe's distance (geometry) stayed
# identical, those that read its radiance did not. Inferred cause: code
# chosen per CPU at run time (glibc's libm variants, Embree's ISA) changing
# last bits, which the radiance's discrete decisions (Russian-roulette
# shadow rays, path termination) turn into visible differences. The golden
# images test the runtime; with their inputs fixed they depend on llvmpipe
# alone (which the goldens' thresholds measure). Rerun this when the baker's
# output changes on purpose, and review the new images.
set -eu
build=${1:?usage: rebake.sh BUILD_DIR}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
burnish=$build/cli/burnish
out=$here/input
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$burnish" bake "$root/samples/cornell/cornell_sphere.gltf" -o "$tmp/cornell/cornell.gltf" --metal silver=Ag \
    --probe-size 64 --probe-spp 1 --vpl-paths 2000 --vpl-bake 256 --threads 2 -q
cmake -DIN="$root/samples/cornell/cornell_sphere.gltf" -DOUT="$tmp/src_rough/rough.gltf" -DROUGHNESS=0.5 \
    -DBURNISH="$burnish" -DBAKED="$tmp/rough/rough.gltf" \
    "-DBAKE_ARGS=--metal;silver=Ag;--probe-size;32;--probe-spp;1;--vpl-paths;2000;--vpl-bake;256;--vpl-out;128;--threads;2;-q" \
    -P "$root/tests/lib/cornell_variant.cmake"
rm -rf "$out"
mkdir -p "$out"
cp -r "$tmp/cornell" "$tmp/rough" "$out/"
"$burnish" validate "$out/cornell/cornell.gltf" "$out/rough/rough.gltf"
LSAN_OPTIONS=suppressions=$root/tests/lib/lsan.supp BURNISH_UPDATE_GOLDEN=1 "$build/tests/test_golden"
