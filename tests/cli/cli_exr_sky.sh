#!/usr/bin/env bash
# cli_exr_sky.sh BURNISH EXR_RECOMPRESS: a DWAB sky (the compression of many
# published HDRIs, which OpenEXR's C core cannot decode) through `burnish
# bake --sky` and `burnish reference --sky`. The shared Kerner sky is
# box-filtered to 256 x 128 and written as DWAB (HALF); the DWAB file's
# decoded pixels are written again as ZIP FLOAT (lossless, so the same
# floats). The bake and the reference render with either sky must be
# byte-identical (the same seed, one thread): the check fails if the DWAB
# read gave other pixels than OpenEXR's own decode (shifted, flipped,
# swapped channels, zeros). The bake without a sky must differ (the sky
# reaches the probe), the report names the sky, and a truncated DWAB sky is
# refused with exit 2 and a message naming the file and the codec.
set -u
bin=$1
recompress=$2
. "$(dirname "$0")/lib.sh"
env="$here/../shared/data/env/KernerEnvLatLong.exr"
[ -f "$env" ] || { echo "skipped: $env is missing"; exit 77; }
level="$here/samples/cornell/cornell_sphere.gltf"
small=(--probe-size 16 --probe-spp 4 --vpl-paths 1000 --vpl-bake 256 --vpl-out 64 --threads 1 -q)

"$recompress" "$env" "$tmp/sky_dwab.exr" DWAB half 256x128; check "write the DWAB sky" 0 $?
"$recompress" "$tmp/sky_dwab.exr" "$tmp/sky_same.exr" ZIP float; check "its pixels as ZIP FLOAT" 0 $?
cmp -s "$tmp/sky_dwab.exr" "$tmp/sky_same.exr" && { echo "FAIL: the two skies are one file"; fail=1; }

"$bin" bake "$level" -o "$tmp/d/out.gltf" --metal silver=Ag --sky "$tmp/sky_dwab.exr" -r "$tmp/d/report.json" "${small[@]}"
check "bake with the DWAB sky" 0 $?
"$bin" bake "$level" -o "$tmp/z/out.gltf" --metal silver=Ag --sky "$tmp/sky_same.exr" "${small[@]}"
check "bake with the ZIP sky of the same pixels" 0 $?
"$bin" bake "$level" -o "$tmp/n/out.gltf" --metal silver=Ag "${small[@]}"; check "bake without a sky" 0 $?
for f in out.bin out.probe0.radiance.exr; do
    cmp -s "$tmp/d/$f" "$tmp/z/$f" || { echo "FAIL: $f differs between the DWAB and the ZIP sky"; fail=1; }
done
cmp -s "$tmp/d/out.probe0.radiance.exr" "$tmp/n/out.probe0.radiance.exr" &&
    { echo "FAIL: the probe does not see the sky (the comparison above would prove nothing)"; fail=1; }
grep -q '"sky": *"sky_dwab.exr"' "$tmp/d/report.json" || { echo "FAIL: the report does not name the DWAB sky"; fail=1; }
echo "ok: the DWAB and ZIP skies bake byte-identical probes; without a sky the probe differs"

ref=(--size 16x16 --spp 2 --frame-metal --threads 1 -q)
"$bin" reference "$tmp/d/out.gltf" -o "$tmp/ref_d.exr" --sky "$tmp/sky_dwab.exr" "${ref[@]}"; check "reference with the DWAB sky" 0 $?
"$bin" reference "$tmp/d/out.gltf" -o "$tmp/ref_z.exr" --sky "$tmp/sky_same.exr" "${ref[@]}"; check "reference with the ZIP sky" 0 $?
cmp -s "$tmp/ref_d.exr" "$tmp/ref_z.exr" || { echo "FAIL: the reference frames differ between the DWAB and ZIP skies"; fail=1; }

size=$(stat -c %s "$tmp/sky_dwab.exr")
head -c $((size * 3 / 4)) "$tmp/sky_dwab.exr" >"$tmp/sky_cut.exr"
"$bin" bake "$level" -o "$tmp/t/out.gltf" --metal silver=Ag --sky "$tmp/sky_cut.exr" "${small[@]}" 2>"$tmp/err"
check "bake with a truncated DWAB sky" 2 $?
grep -q "sky_cut.exr: DWAB compression: " "$tmp/err" || { echo "FAIL: the error does not name the file and the codec: $(cat "$tmp/err")"; fail=1; }
[ -z "$(ls -A "$tmp/t" 2>/dev/null)" ] || { echo "FAIL: the refused bake left $(ls "$tmp/t")"; fail=1; }
echo "truncated sky: $(head -1 "$tmp/err")"
exit $fail
