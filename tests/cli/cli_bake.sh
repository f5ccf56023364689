#!/usr/bin/env bash
# cli_bake.sh BURNISH: `burnish bake` end to end on the sample level (small
# settings: this checks behaviour, not quality): outputs validate, the same
# seed gives byte-identical files at 1 and 2 threads, errors and exit codes,
# no partial output on failure or interruption, the input is never touched.
set -u
bin=$1
. "$(dirname "$0")/lib.sh"
level="$here/samples/cornell/cornell_sphere.gltf"
small=(--probe-size 16 --probe-spp 4 --vpl-paths 1000 --vpl-bake 256 --vpl-out 64 -q)
sum_before=$(cat "$level" "$here/samples/cornell/cornell_sphere.bin" | md5sum)

"$bin" bake "$level" -o "$tmp/a/out.gltf" --metal silver=Ag -r "$tmp/a/report.json" --threads 1 "${small[@]}"; check "bake" 0 $?
ls "$tmp/a" | grep -q "out.probe0.radiance.exr" || { echo "FAIL: no probe image"; fail=1; }
"$bin" validate "$tmp/a/out.gltf" >"$tmp/v.txt"; check "output validates" 0 $?
grep -q "0 errors, 0 warnings" "$tmp/v.txt" || { echo "FAIL: validator: $(head -3 "$tmp/v.txt")"; fail=1; }
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  if(!r.stages||r.stages.length!==6||!r.dynamicObjects||r.dynamicObjects.length!==2) throw new Error("report shape");
  const tall=r.dynamicObjects.find(d=>d.name==="tall_box");
  if(!tall||!tall.probe||tall.metal||tall.specular) throw new Error("the tall box (a dielectric) must get a diffuse-only probe");' "$tmp/a/report.json"
check "report: stages, the tall box dielectric with a diffuse-only probe" 0 $?
"$bin" bake "$level" -o "$tmp/b/out.gltf" --metal silver=Ag --threads 2 "${small[@]}"; check "bake, 2 threads" 0 $?
for f in out.gltf out.bin out.probe0.radiance.exr; do
    cmp -s "$tmp/a/$f" "$tmp/b/$f" || { echo "FAIL: $f differs between 1 and 2 threads"; fail=1; }
done
echo "ok: byte-identical at 1 and 2 threads"
[ "$(cat "$level" "$here/samples/cornell/cornell_sphere.bin" | md5sum)" = "$sum_before" ] || { echo "FAIL: the input changed"; fail=1; }

"$bin" bake "$level" -o "$level" "${small[@]}" 2>/dev/null; check "refuses to overwrite the input" 1 $?
"$bin" bake "$tmp/none.gltf" -o "$tmp/c/out.gltf" "${small[@]}" 2>/dev/null; check "missing input" 2 $?
"$bin" bake "$here/tests/validator/JSON_SYNTAX.gltf" -o "$tmp/c/out.gltf" "${small[@]}" 2>/dev/null; check "unparsable input" 2 $?
"$bin" bake "$level" -o "$tmp/c/out.gltf" --metal silver=Xx "${small[@]}" 2>/dev/null; check "unknown metal" 1 $?
"$bin" bake "$level" "${small[@]}" 2>/dev/null; check "no output" 1 $?
"$bin" bake "$level" -o "$tmp/c/out.gltf" --probe-size 6 2>/dev/null; check "probe size not a power of two" 1 $?
mkdir -p "$tmp/ro" && touch "$tmp/ro/blocker"
"$bin" bake "$level" -o "$tmp/ro/blocker/out.gltf" --metal silver=Ag "${small[@]}" 2>/dev/null; check "unwritable output" 4 $?
[ -z "$(find "$tmp/ro" -name '*.tmp-*' -o -name '*.exr')" ] || { echo "FAIL: partial output left"; fail=1; }
# interrupted: SIGINT while baking (a bigger probe to leave time) leaves no output
"$bin" bake "$level" -o "$tmp/i/out.gltf" --metal silver=Ag --probe-size 128 --probe-spp 16 -q &
# (a background job of a script starts with SIGINT ignored until the bake
# installs its handler: a signal sent before that is lost, so send it again
# each second until the bake has exited)
pid=$!; sleep 1
for _ in $(seq 120); do kill -INT $pid 2>/dev/null || break; sleep 1; done
wait $pid; rc=$?
if [ $rc -ne 0 ]; then
    [ -z "$(ls -A "$tmp/i" 2>/dev/null)" ] && echo "ok: interrupted bake left nothing (exit $rc)" || { echo "FAIL: interrupted bake left $(ls "$tmp/i")"; fail=1; }
else
    echo "ok: the bake finished before the signal (nothing to check)"
fi
# --dynamic selectors: what each matched in the summary; one that matches
# nothing is an error (exit 1) on a level that marks no dynamic node itself
# and a warning on one that does (the sample marks its own)
tri_b64=$(printf '\0\0\0\0\0\0\0\0\0\0\0\0\0\0\200\077\0\0\0\0\0\0\0\0\0\0\0\0\0\0\200\077\0\0\0\0' | base64 -w0)
write_tri() { # write_tri FILE EXTRA_ROOT_MEMBERS VERSION
    cat >"$1" <<EOF
{"asset":{"version":"$3"},$2
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri_b64"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
 "materials":[{"name":"grey","pbrMetallicRoughness":{"metallicFactor":0}}],
 "meshes":[{"name":"trimesh","primitives":[{"attributes":{"POSITION":0},"material":0}]}],
 "nodes":[{"name":"tri","mesh":0},{"mesh":0,"translation":[2,0,0]},{"name":"floor","mesh":0,"scale":[5,5,5],"translation":[0,-1,0]}],
 "scenes":[{"nodes":[0,1,2]}],"scene":0}
EOF
}
mkdir -p "$tmp/sel"
write_tri "$tmp/sel/tri.gltf" "" "2.0"
"$bin" bake "$tmp/sel/tri.gltf" -o "$tmp/sel/out.gltf" --dynamic nope --probe-size 8 --vpl-paths 100 2>"$tmp/sel.err" >/dev/null
check "--dynamic matching nothing" 1 $?
grep -q -- "--dynamic 'nope' matches no node" "$tmp/sel.err" || { echo "FAIL: no-match message: $(cat "$tmp/sel.err")"; fail=1; }
"$bin" bake "$tmp/sel/tri.gltf" -o "$tmp/sel/out.gltf" --dynamic '#1' --dynamic 'mesh:tri*' --dynamic '/nodes/0' \
    --dynamic 'tri' -r "$tmp/sel/report.json" --probe-size 8 --vpl-paths 100 >"$tmp/sel.out" 2>"$tmp/sel.err"
check "--dynamic #N, mesh:GLOB, /nodes/N, a name" 0 $?
for want in "--dynamic '#1': 1 node: #1 (unnamed)" "--dynamic 'mesh:tri\*': 3 nodes: #0 \"tri\", #1 (unnamed), #2 \"floor\"" \
            "--dynamic '/nodes/0': 1 node: #0 \"tri\"" "--dynamic 'tri': 1 node: #0 \"tri\""; do
    grep -q -- "$want" "$tmp/sel.out" || { echo "FAIL: summary lacks: $want"; cat "$tmp/sel.out"; fail=1; }
done
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  const s=r.selectors; if(!s||s.length!==4) throw new Error("selectors");
  if(s[0].selector!=="#1"||s[0].nodes.length!==1||s[0].nodes[0].node!==1||s[0].nodes[0].name!=="") throw new Error("#1");
  if(s[1].nodes.map(n=>n.node).join()!=="0,1,2") throw new Error("mesh:");
  if(r.dynamicObjects.length!==3) throw new Error("3 dynamic objects");' "$tmp/sel/report.json"
check "report: what each selector matched" 0 $?
"$bin" bake "$tmp/sel/tri.gltf" -o "$tmp/sel/out2.gltf" --dynamic '*' --probe-size 8 --vpl-paths 100 >"$tmp/sel.out" 2>/dev/null
check "--dynamic '*' on unnamed nodes" 0 $?
grep -q -- "--dynamic '\*': 3 nodes" "$tmp/sel.out" || { echo "FAIL: '*' must match the unnamed node too: $(cat "$tmp/sel.out")"; fail=1; }
"$bin" bake "$level" -o "$tmp/sel/out3.gltf" --dynamic nope "${small[@]:0:10}" 2>"$tmp/sel.err" >/dev/null
check "--dynamic matching nothing on a level that marks its dynamic nodes" 0 $?
grep -q "warning: --dynamic 'nope' matches no node" "$tmp/sel.err" || { echo "FAIL: no warning: $(cat "$tmp/sel.err")"; fail=1; }
# extensionsRequired that burnish cannot honour, and an unknown major version
# (the loader refuses both): exit 3, named
write_tri "$tmp/sel/fancy.gltf" '"extensionsUsed":["KHR_materials_fancy"],"extensionsRequired":["KHR_materials_fancy"],' "2.0"
"$bin" bake "$tmp/sel/fancy.gltf" -o "$tmp/sel/out4.gltf" -q 2>"$tmp/sel.err"
check "extensionsRequired KHR_materials_fancy" 3 $?
"$bin" render "$tmp/sel/fancy.gltf" -o "$tmp/sel/fancy.png" -q 2>/dev/null
check "render: extensionsRequired KHR_materials_fancy" 3 $?
"$bin" reference "$tmp/sel/fancy.gltf" -o "$tmp/sel/fancy.exr" --spp 1 --size 4x4 -q 2>/dev/null
check "reference: extensionsRequired KHR_materials_fancy" 3 $?
{ grep -q "KHR_materials_fancy" "$tmp/sel.err" && grep -q "/extensionsRequired/0" "$tmp/sel.err"; } ||
    { echo "FAIL: the message must name the extension and /extensionsRequired/0: $(cat "$tmp/sel.err")"; fail=1; }
write_tri "$tmp/sel/v3.gltf" "" "3.0"
"$bin" bake "$tmp/sel/v3.gltf" -o "$tmp/sel/out5.gltf" -q 2>"$tmp/sel.err"
check "asset.version 3.0" 3 $?
grep -q "3.0" "$tmp/sel.err" || { echo "FAIL: the message must name the version: $(cat "$tmp/sel.err")"; fail=1; }
[ ! -e "$tmp/sel/out4.gltf" ] && [ ! -e "$tmp/sel/out5.gltf" ] || { echo "FAIL: a refused level left output"; fail=1; }
# every shared scene bakes without a crash (no dynamic objects: no probes) and
# its output validates; the shared data sits next to the checkout
# (../shared/data), absent scenes are skipped
i=0
while IFS= read -r f; do
    i=$((i + 1)); b="$i-$(basename "${f%.*}").gltf"
    "$bin" bake "$f" -o "$tmp/s/$b" --default-material grey "${small[@]}" 2>"$tmp/s.err"; check "bake ${f#"$here"/../}" 0 $?
    "$bin" validate "$tmp/s/$b" >/dev/null; check "validate baked ${f#"$here"/../}" 0 $?
done < <(find "$here"/../shared/data/scenes \( -name '*.gltf' -o -name '*.glb' \) 2>/dev/null | sort)
# every bad fixture of the validator: a documented exit code (0 where the
# planted problem is only a warning, 2 unreadable, 3 invalid), never a crash
# (signals give 128 + N, sanitizer reports exit 1 with a report on stderr)
for f in "$here"/tests/validator/*.gltf; do
    "$bin" bake "$f" -o "$tmp/v/out.gltf" "${small[@]}" 2>"$tmp/v.err"; rc=$?
    case $rc in
        0|2|3) if grep -q "Sanitizer\|runtime error" "$tmp/v.err"; then echo "FAIL: bake $(basename "$f"): sanitizer report"; fail=1; fi ;;
        *) echo "FAIL: bake $(basename "$f"): exit $rc"; sed -n 1,5p "$tmp/v.err"; fail=1 ;;
    esac
    rm -rf "$tmp/v"
done
echo "ok: the validator's fixtures baked or refused with exit 0, 2 or 3"
exit $fail
