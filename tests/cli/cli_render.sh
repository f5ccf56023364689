#!/usr/bin/env bash
# cli_render.sh BURNISH BAKED.gltf [ROUGH.gltf]: burnish render, view and bench
# render end to end: help, exit codes, errors naming the file, outputs (PNG,
# EXR, atomic), --frames, the glossy and VPL options and --stats (on ROUGH, a
# bake with a rough metal and VPLs); view in a window under Xvfb
# (tests/lib/xvfb_run.sh), keys scripted.
#
# LSan: the GPU tests' suppressions (libOSMesa's context allocations) come
# from $LSAN_OPTIONS (ctest sets it). `view` under GLFW runs with leak
# detection off: glfwTerminate unloads Mesa's DRI driver, whose globals then
# look leaked from an unknown module (tests/lib/gpu_test.h pins the driver in the
# GPU tests; the CLI does not carry that workaround).
set -u
bin=$1
baked=$2
rough=${3:-}
. "$(dirname "$0")/lib.sh"
examples="$here/spec/BURNISH_metals/examples"

"$bin" render --help >"$tmp/out" 2>&1; check "render --help" 0 $?
grep -q "exit codes" "$tmp/out" || { echo "FAIL: render --help lacks the exit codes"; fail=1; }
"$bin" view --help >/dev/null 2>&1; check "view --help" 0 $?
"$bin" bench render --help >/dev/null 2>&1; check "bench render --help" 0 $?
"$bin" render >/dev/null 2>&1; check "render: no asset" 1 $?
"$bin" render "$baked" >/dev/null 2>&1; check "render: no -o" 1 $?
"$bin" render "$baked" -o "$tmp/x.jpg" >/dev/null 2>&1; check "render: unknown output type" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --size 0x10 >/dev/null 2>&1; check "render: bad --size" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --method mirror >/dev/null 2>&1; check "render: bad --method" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --look-at 1,2,3 >/dev/null 2>&1; check "render: bad --look-at" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --camera 7 >/dev/null 2>"$tmp/err"; check "render: no such camera" 1 $?
"$bin" render "$tmp/none.gltf" -o "$tmp/x.png" >/dev/null 2>"$tmp/err"; check "render: missing asset" 2 $?
grep -q "none.gltf" "$tmp/err" || { echo "FAIL: the error does not name the file: $(cat "$tmp/err")"; fail=1; }
printf '{"asset": {"version": "2.0"}, "nodes": [' >"$tmp/broken.gltf"
"$bin" render "$tmp/broken.gltf" -o "$tmp/x.png" >/dev/null 2>"$tmp/err"; check "render: malformed glTF" 2 $?
grep -q "broken.gltf" "$tmp/err" || { echo "FAIL: the error does not name the file: $(cat "$tmp/err")"; fail=1; }
"$bin" render "$baked" -o "$tmp/no/such/dir/x.png" --size 32x32 >/dev/null 2>&1; check "render: unwritable output" 4 $?
[ -z "$(ls "$tmp" | grep tmp-)" ] || { echo "FAIL: temp files left"; fail=1; }

# Outputs: PNG (sRGB) and EXR (linear), --frames prints the median.
"$bin" render "$baked" -o "$tmp/a.png" --size 64x48 --frame-metal >"$tmp/out" 2>&1; check "render PNG" 0 $?
head -c 8 "$tmp/a.png" | od -An -c | grep -q "P   N   G" || { echo "FAIL: a.png is not a PNG"; fail=1; }
"$bin" render "$baked" -o "$tmp/a.exr" --size 64x48 --method box --fresnel exact --debug reflection -q
check "render EXR" 0 $?
[ "$(head -c 4 "$tmp/a.exr" | od -An -tx1 | tr -d ' ')" = "762f3101" ] || { echo "FAIL: a.exr is not an EXR"; fail=1; }
"$bin" render "$baked" -o "$tmp/b.png" --size 64x64 --frames 3 --linear 8 --secant 0 -q >"$tmp/out"
check "render --frames" 0 $?
grep -q "median .* ms" "$tmp/out" || { echo "FAIL: --frames prints no median: $(cat "$tmp/out")"; fail=1; }
"$bin" render "$examples/room.gltf" -o "$tmp/room.png" --size 32x32 --headlight 2 >/dev/null 2>"$tmp/err"
check "render room example" 0 $?

# The glossy paths and the VPL term: bad values, --stats naming each draw's path.
"$bin" render "$baked" -o "$tmp/x.png" --glossy shiny >/dev/null 2>&1; check "render: bad --glossy" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --cluster-face 3 >/dev/null 2>&1; check "render: bad --cluster-face" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --cluster-mode near >/dev/null 2>&1; check "render: bad --cluster-mode" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --vpl some >/dev/null 2>&1; check "render: bad --vpl" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --vpl-static all >/dev/null 2>&1; check "render: bad --vpl-static" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --vpl-threshold 0 >/dev/null 2>&1; check "render: bad --vpl-threshold" 1 $?
"$bin" render "$baked" -o "$tmp/x.png" --debug shade >/dev/null 2>&1; check "render: bad --debug" 1 $?
"$bin" render "$baked" -o "$tmp/s.png" --size 48x48 --frame-metal --stats >"$tmp/out" 2>&1
check "render --stats (no VPLs)" 0 $?
grep -q "sphere .* metal *mirror" "$tmp/out" || { echo "FAIL: --stats: no mirror metal: $(cat "$tmp/out")"; fail=1; }
if [ -n "$rough" ]; then
    "$bin" render "$rough" -o "$tmp/r.png" --size 48x48 --frame-metal --stats >"$tmp/out" 2>&1
    check "render --stats (rough, VPLs)" 0 $?
    grep -q "sphere .* metal *clusters *6x16^2" "$tmp/out" || { echo "FAIL: --stats: $(cat "$tmp/out")"; fail=1; }
    grep -q "floor .* unshadowed" "$tmp/out" || { echo "FAIL: --stats: the floor's VPL term: $(cat "$tmp/out")"; fail=1; }
    "$bin" render "$rough" -o "$tmp/r.png" --size 48x48 --frame-metal --glossy vpl --vpl roulette \
        --vpl-threshold 0.05 --vpl-count 64 --stats >"$tmp/out" 2>&1
    check "render --glossy vpl --vpl roulette --stats" 0 $?
    grep -q "sphere .* metal *vpl .*roulette (probe) .*% of" "$tmp/out" ||
        { echo "FAIL: --stats: the metal's VPL tests: $(cat "$tmp/out")"; fail=1; }
    grep -q "^VPL visibility tests .*% skipped" "$tmp/out" || { echo "FAIL: --stats: no total: $(cat "$tmp/out")"; fail=1; }
    for g in mirror prefiltered clusters; do
        "$bin" render "$rough" -o "$tmp/g.exr" --size 32x32 --frame-metal --glossy $g --cluster-face 8 \
            --cluster-mode disc --debug path -q
        check "render --glossy $g --debug path" 0 $?
    done
fi

# view: a window under Xvfb, every key once, then quit
if [ -x "$here/tests/lib/xvfb_run.sh" ]; then
    LSAN_OPTIONS="${LSAN_OPTIONS:-}:detect_leaks=0" "$here/tests/lib/xvfb_run.sh" "$bin" view "$baked" --size 160x120 \
        --frames 20 --keys "MFD12345<>()-=HLCR_" >"$tmp/out" 2>&1
    rc=$?
    if [ $rc = 77 ]; then
        echo "skip: view (no display, no xvfb-run)"
    else
        check "view under Xvfb" 0 $rc
        grep -q "20 frames of 160x120" "$tmp/out" || { echo "FAIL: view: $(cat "$tmp/out")"; fail=1; }
    fi
fi
"$bin" view "$baked" --keys "?" >/dev/null 2>&1; check "view: bad --keys" 1 $?

# bench render: the command (few frames, a small frame: not a measurement)
"$bin" bench render "$baked" --size 64x64 --frames 20 --warmup 1 --csv "$tmp/r.csv" \
    --markdown "$tmp/r.md" -q >"$tmp/bench.txt" 2>&1
check "bench render" 0 $?
# 15 rows of the mirror paths, the clusters at 4, 8, 16, the full shading (no GGX chain, no VPLs in this bake)
[ "$(grep -c '^"' "$tmp/r.csv")" = 19 ] || { echo "FAIL: bench render csv rows: $(cat "$tmp/r.csv")"; fail=1; }
grep -q "^target: the full metal shading .*\(PASS\|FAIL\)" "$tmp/bench.txt" ||
    { echo "FAIL: bench render has no full-shading target line"; fail=1; }
if [ -n "$rough" ]; then
    "$bin" bench render "$rough" --size 32x32 --frames 20 --warmup 0 --slow-frames 1 --csv "$tmp/g.csv" -q \
        >"$tmp/bench2.txt" 2>&1
    check "bench render (rough, VPLs)" 0 $?
    grep -q "prefiltered" "$tmp/g.csv" || { echo "FAIL: bench render: no prefiltered row: $(cat "$tmp/g.csv")"; fail=1; }
    grep -q "^VPL block" "$tmp/bench2.txt" || { echo "FAIL: bench render: no VPL block: $(cat "$tmp/bench2.txt")"; fail=1; }
fi
"$bin" bench render "$baked" --slow-frames 0 >/dev/null 2>&1; check "bench render: bad --slow-frames" 1 $?
grep -q "no GPU machine was lent" "$tmp/bench.txt" || { echo "FAIL: bench render does not say no GPU was lent"; fail=1; }
grep -q "^target: .*\(PASS\|FAIL\)" "$tmp/bench.txt" || { echo "FAIL: bench render has no target line"; fail=1; }
"$bin" bench render "$examples/fresnel_models.gltf" --size 16x16 --frames 20 --warmup 0 -q >/dev/null 2>&1
check "bench render: no dynamic metal" 3 $?
"$bin" bench render "$baked" --frames 5 >/dev/null 2>&1; check "bench render: too few frames" 1 $?
# an invalid BURNISH_metals resource (a probe EXR missing): refused by default, as validate refuses
# it; --fallback draws it, the probe's objects with core PBR and a probe warning
mkdir -p "$tmp/nofb"
cp "$(dirname "$baked")"/*.gltf "$(dirname "$baked")"/*.bin "$tmp/nofb/" 2>/dev/null
for e in "$(dirname "$baked")"/*.exr; do cp "$e" "$tmp/nofb/"; done
first_exr=$(ls "$tmp/nofb"/*.exr | head -1)
rm -f "$first_exr"
nofb="$tmp/nofb/$(basename "$baked")"
"$bin" validate "$nofb" >/dev/null 2>&1; check "validate: a probe EXR missing" 3 $?
"$bin" render "$nofb" -o "$tmp/nofb.png" --size 32x32 >/dev/null 2>"$tmp/err"; check "render: a probe EXR missing" 3 $?
grep -q "RESOURCE_UNREADABLE" "$tmp/err" || { echo "FAIL: the refusal does not name the rule: $(cat "$tmp/err")"; fail=1; }
"$bin" render "$nofb" -o "$tmp/nofb.png" --size 32x32 --fallback >/dev/null 2>"$tmp/err"
check "render --fallback: a probe EXR missing" 0 $?
grep -q "probe" "$tmp/err" || { echo "FAIL: render --fallback does not warn about the probe: $(cat "$tmp/err")"; fail=1; }
# extensionsRequired naming an extension burnish cannot honour: exit 3, the name and the pointer
printf '{"asset":{"version":"2.0"},"extensionsUsed":["EXT_foo"],"extensionsRequired":["EXT_foo"],"scenes":[{}]}' \
    >"$tmp/req.gltf"
"$bin" render "$tmp/req.gltf" -o "$tmp/req.png" >/dev/null 2>"$tmp/err"; check "render: unsupported required extension" 3 $?
grep -q "EXT_foo.*/extensionsRequired/0" "$tmp/err" || { echo "FAIL: the refusal does not name it: $(cat "$tmp/err")"; fail=1; }
# Third-party assets (../shared/data/corpus, when present): what the runtime cannot draw or
# approximates is named, once each.
corpus="$here/../shared/data/corpus"
if [ -d "$corpus" ]; then
    "$bin" render "$corpus/MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf" -o "$tmp/modes.png" --size 32x32 \
        --headlight 3 >/dev/null 2>"$tmp/err"
    check "render: points and lines" 0 $?
    grep -q "mode POINTS is not drawn" "$tmp/err" && grep -q "mode LINE_STRIP is not drawn" "$tmp/err" ||
        { echo "FAIL: points and lines are not named: $(cat "$tmp/err")"; fail=1; }
    # ToyCar uses clearcoat, sheen and transmission (not required: drawn with the core fallback)
    "$bin" render "$corpus/ToyCar/glTF/ToyCar.gltf" -o "$tmp/cc.png" --size 32x32 --headlight 3 >/dev/null 2>"$tmp/err"
    check "render: clearcoat used" 0 $?
    [ "$(grep -c "extension KHR_materials_clearcoat is approximated" "$tmp/err")" = 1 ] ||
        { echo "FAIL: the clearcoat approximation is not said once: $(cat "$tmp/err")"; fail=1; }
    # ClearCoatCarPaint requires clearcoat: refused (exit 3), naming it and its pointer
    "$bin" render "$corpus/ClearCoatCarPaint/glTF-Binary/ClearCoatCarPaint.glb" -o "$tmp/cc.png" --size 32x32 \
        >/dev/null 2>"$tmp/err"
    check "render: clearcoat required" 3 $?
    { grep -q "KHR_materials_clearcoat" "$tmp/err" && grep -q "/extensionsRequired/" "$tmp/err"; } ||
        { echo "FAIL: the refusal does not name clearcoat: $(cat "$tmp/err")"; fail=1; }
else
    echo "skip: $corpus not present"
fi
exit $fail
