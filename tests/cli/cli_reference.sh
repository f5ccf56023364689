#!/usr/bin/env bash
# cli_reference.sh BURNISH BAKED.gltf: burnish reference end to end: help,
# exit codes, errors naming the file, outputs (EXR, PNG, atomic: an output
# that cannot be written leaves nothing), the same bytes for the same seed,
# --metal-only, --full; corpus models with instances, skins and texture
# transforms; and the bench studies' --help and usage errors.
set -u
bin=$1
baked=$2
. "$(dirname "$0")/lib.sh"

"$bin" reference --help >"$tmp/out" 2>&1; check "reference --help" 0 $?
grep -q "exit codes" "$tmp/out" || { echo "FAIL: reference --help lacks the exit codes"; fail=1; }
"$bin" --help | grep -q "reference" || { echo "FAIL: burnish --help does not list reference"; fail=1; }
"$bin" reference >/dev/null 2>&1; check "reference: no asset" 1 $?
"$bin" reference "$baked" >/dev/null 2>&1; check "reference: no -o" 1 $?
"$bin" reference "$baked" -o "$tmp/x.jpg" >/dev/null 2>&1; check "reference: unknown output type" 1 $?
"$bin" reference "$baked" -o "$tmp/x.exr" --spp 0 >/dev/null 2>&1; check "reference: bad --spp" 1 $?
"$bin" reference "$baked" -o "$tmp/x.exr" --seed 1.5 >/dev/null 2>&1; check "reference: bad --seed" 1 $?
"$bin" reference "$baked" -o "$tmp/x.exr" --background grey >/dev/null 2>&1; check "reference: bad --background" 1 $?
"$bin" reference "$baked" -o "$tmp/x.exr" --camera 0 --look-at 0,0,0,1,1,1 >/dev/null 2>&1
check "reference: --camera and --look-at" 1 $?
"$bin" reference "$baked" -o "$tmp/x.exr" --sky "$tmp/none.exr" >/dev/null 2>&1; check "reference: missing sky" 2 $?
"$bin" reference "$tmp/none.gltf" -o "$tmp/x.exr" >/dev/null 2>"$tmp/err"; check "reference: missing asset" 2 $?
grep -q "none.gltf" "$tmp/err" || { echo "FAIL: the error does not name the file: $(cat "$tmp/err")"; fail=1; }
printf '{"asset": {"version": "2.0"}, "nodes": [' >"$tmp/broken.gltf"
"$bin" reference "$tmp/broken.gltf" -o "$tmp/x.exr" >/dev/null 2>&1; check "reference: malformed glTF" 2 $?

small=(--size 16x16 --spp 2 --frame-metal -q)
"$bin" reference "$baked" -o "$tmp/a.exr" "${small[@]}"; check "reference: EXR" 0 $?
"$bin" reference "$baked" -o "$tmp/b.exr" "${small[@]}" --threads 1; check "reference: EXR, 1 thread" 0 $?
cmp -s "$tmp/a.exr" "$tmp/b.exr" || { echo "FAIL: the same seed gave different EXRs at 1 and 2+ threads"; fail=1; }
"$bin" reference "$baked" -o "$tmp/c.exr" "${small[@]}" --seed 2; check "reference: another seed" 0 $?
cmp -s "$tmp/a.exr" "$tmp/c.exr" && { echo "FAIL: seed 2 gave the bytes of seed 1"; fail=1; }
"$bin" reference "$baked" -o "$tmp/a.png" "${small[@]}" --metal-only --time 0.5; check "reference: PNG, metal only" 0 $?
[ -s "$tmp/a.png" ] || { echo "FAIL: no PNG"; fail=1; }
"$bin" reference "$baked" -o "$tmp/f.exr" "${small[@]}" --full --max-depth 4 --jitter; check "reference: --full" 0 $?
"$bin" reference "$baked" -o "$tmp/x.exr" --size 8x8 --spp 1 >"$tmp/out" 2>&1; check "reference: summary" 0 $?
grep -q "wrote" "$tmp/out" || { echo "FAIL: no summary line"; fail=1; }
"$bin" reference "$baked" -o "$tmp/nodir/x.exr" --size 8x8 --spp 1 -q 2>/dev/null; check "reference: unwritable output" 4 $?
ls "$tmp/nodir" >/dev/null 2>&1 && { echo "FAIL: a folder appeared for the failed output"; fail=1; }
ls "$tmp" | grep -q "tmp-" && { echo "FAIL: a temporary file was left: $(ls "$tmp")"; fail=1; }

# Real assets (../shared/data/corpus, when present): instancing, a skin, Draco + skin, texture transforms
# render (the texture-transform markers themselves are checked through scn_surface in unit_scene).
corpus="$(dirname "$0")/../../../shared/data/corpus"
sky="$(dirname "$0")/../../../shared/data/env/KernerEnvLatLong.exr"
if [ -d "$corpus" ] && [ -f "$sky" ]; then
    for m in SimpleInstancing/glTF-Binary/SimpleInstancing.glb SimpleSkin/glTF/SimpleSkin.gltf \
             RiggedFigure/glTF-Draco/RiggedFigure.gltf TextureTransformTest/glTF/TextureTransformTest.gltf; do
        "$bin" reference "$corpus/$m" -o "$tmp/corpus.exr" --size 24x24 --spp 1 --time 0.5 --sky "$sky" -q
        check "reference: corpus $m" 0 $?
        [ -s "$tmp/corpus.exr" ] || { echo "FAIL: no image for $m"; fail=1; }
        rm -f "$tmp/corpus.exr"
    done
else
    echo "note: ../shared/data/corpus or the sky is absent: the corpus renders are skipped"
fi

for s in reflection vpl glossy; do
    "$bin" bench "$s" --help >/dev/null 2>&1; check "bench $s --help" 0 $?
    "$bin" bench "$s" >/dev/null 2>&1; check "bench $s: no level" 1 $?
done
"$bin" bench reflection --sphere "$tmp/none.gltf" --cube "$tmp/none.gltf" >/dev/null 2>&1; check "bench reflection: missing level" 2 $?
"$bin" bench glossy --level 2=x.gltf >/dev/null 2>&1; check "bench glossy: bad roughness" 1 $?
"$bin" bench all --help >/dev/null 2>&1; check "bench all --help" 0 $?
"$bin" bench all extra >/dev/null 2>&1; check "bench all: unexpected argument" 1 $?
"$bin" bench reflection --sphere "$baked" --cube "$baked" --view 0,0,0 >/dev/null 2>&1; check "bench reflection: bad --view" 1 $?
exit $fail
