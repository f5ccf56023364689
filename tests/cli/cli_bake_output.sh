#!/usr/bin/env bash
# cli_bake_output.sh BURNISH: what `burnish bake` writes (small settings: this
# checks the output's layout, not quality). A .glb is one self-contained file
# (probe EXRs as bufferViews) that validates with 0 errors (burnish and, with
# node_modules, the Khronos glTF-Validator) and renders byte-identically to the
# .gltf + sidecar bake of the same level and seed (the same EXR bytes reach the
# runtime, so no tolerance); --embed/--no-embed switch either default; a Draco
# input stays Draco (KHR_draco_mesh_compression kept, its bytes carried over);
# --compression meshopt/none/draco; the report's settings name the choice.
set -u
bin=$1
. "$(dirname "$0")/lib.sh"
export LSAN_OPTIONS="suppressions=$here/tests/lib/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
level="$here/samples/cornell/cornell_sphere.gltf"
small=(--metal silver=Ag --probe-size 16 --probe-spp 1 --vpl-paths 1000 --vpl-bake 256 --vpl-out 64 --threads 2 -q)
khronos=0
if command -v node >/dev/null 2>&1 && [ -d "$here/node_modules/gltf-validator" ]; then khronos=1; else
    echo "note: node or node_modules/gltf-validator missing (npm ci): the Khronos validator checks are skipped"; fi
files_in() { find "$1" -type f | wc -l | tr -d ' '; }
# the probe EXRs a bake of the level writes (a probe per dynamic object: the sphere and the tall box)
exrs_of() { find "$1" -type f -name '*.exr' | wc -l | tr -d ' '; }
validates() { # validates "what" FILE: burnish 0 errors, and the Khronos validator 0 errors
    "$bin" validate "$2" >"$tmp/v.txt"; check "$1: burnish validate" 0 $?
    grep -q " 0 errors" "$tmp/v.txt" || { echo "FAIL: $1: $(head -3 "$tmp/v.txt")"; fail=1; }
    if [ $khronos = 1 ]; then
        node "$here/tests/tools/gltf_validate.mjs" "$2" >"$tmp/k.txt"; check "$1: Khronos glTF-Validator" 0 $?
        grep -q "numErrors 0" "$tmp/k.txt" || { echo "FAIL: $1: $(head -3 "$tmp/k.txt")"; fail=1; }
    fi
}
json_of() { # json_of FILE: the glTF JSON (of a .gltf, or a .glb's JSON chunk) on stdout
    node -e 'const fs=require("fs"),b=fs.readFileSync(process.argv[1]);
      if(b.readUInt32LE(0)===0x46546c67){process.stdout.write(b.subarray(20,20+b.readUInt32LE(12)).toString());}
      else process.stdout.write(b.toString());' "$1"
}

# 1. .glb: one file; .gltf: the document, its .bin and the probe EXR
"$bin" bake "$level" -o "$tmp/glb/out.glb" -r "$tmp/glb.json" "${small[@]}"; check "bake .glb" 0 $?
[ "$(files_in "$tmp/glb")" = 1 ] && echo "ok: the .glb is the only file" || { echo "FAIL: .glb bake wrote $(ls "$tmp/glb")"; fail=1; }
"$bin" bake "$level" -o "$tmp/gltf/out.gltf" "${small[@]}"; check "bake .gltf" 0 $?
[ -f "$tmp/gltf/out.probe0.radiance.exr" ] && [ "$(exrs_of "$tmp/gltf")" -ge 1 ] &&
    [ "$(files_in "$tmp/gltf")" = $((2 + $(exrs_of "$tmp/gltf"))) ] \
    && echo "ok: the .gltf has its .bin and the probe EXRs beside it ($(exrs_of "$tmp/gltf"))" || { echo "FAIL: .gltf bake wrote $(ls "$tmp/gltf")"; fail=1; }
validates ".glb bake" "$tmp/glb/out.glb"
validates ".gltf bake" "$tmp/gltf/out.gltf"
if command -v node >/dev/null 2>&1; then
    json_of "$tmp/glb/out.glb" | node -e 'const j=JSON.parse(require("fs").readFileSync(0));
      const r=j.extensions.BURNISH_metals.resources;
      if(!r.length||r.some(x=>x.uri!==undefined||x.mimeType!=="image/x-exr"||!(x.bufferView>=0))) throw new Error("resources "+JSON.stringify(r));
      if(r[0].bufferView!==0) throw new Error("the first blob must be bufferView 0 (bn_gltf_blob_view_index)");'
    check ".glb resources are bufferViews from 0 with mimeType image/x-exr" 0 $?
    node -e 'const s=JSON.parse(require("fs").readFileSync(process.argv[1])).settings;
      if(s.compression!=="keep"||s.draco!==false||s.embed!==true) throw new Error(JSON.stringify(s));' "$tmp/glb.json"
    check "report: compression keep, draco false, embed true" 0 $?
fi
# the embedded EXR is the sidecar file, byte for byte
node -e 'const fs=require("fs"),b=fs.readFileSync(process.argv[1]),n=b.readUInt32LE(12),j=JSON.parse(b.subarray(20,20+n));
  const bin=b.subarray(20+n+8),v=j.bufferViews[j.extensions.BURNISH_metals.resources[0].bufferView];
  const exr=fs.readFileSync(process.argv[2]);
  if(!bin.subarray(v.byteOffset||0,(v.byteOffset||0)+v.byteLength).equals(exr)) throw new Error("embedded EXR differs");' \
    "$tmp/glb/out.glb" "$tmp/gltf/out.probe0.radiance.exr" 2>/dev/null
check "the embedded probe EXR equals the sidecar file" 0 $?
# the same frame from both (the runtime reads the same EXR bytes: byte-identical)
"$bin" render "$tmp/glb/out.glb" -o "$tmp/glb.exr" --size 96x96 -q; check "render .glb" 0 $?
"$bin" render "$tmp/gltf/out.gltf" -o "$tmp/gltf.exr" --size 96x96 -q; check "render .gltf" 0 $?
cmp -s "$tmp/glb.exr" "$tmp/gltf.exr" && echo "ok: .glb and .gltf+sidecar render byte-identically" \
    || { echo "FAIL: the .glb and .gltf bakes render differently"; fail=1; }

# 2. the switches: --no-embed .glb keeps the sidecar, --embed .gltf has none
"$bin" bake "$level" -o "$tmp/ne/out.glb" --no-embed "${small[@]}"; check "bake .glb --no-embed" 0 $?
[ -f "$tmp/ne/out.probe0.radiance.exr" ] && [ "$(files_in "$tmp/ne")" = $((1 + $(exrs_of "$tmp/gltf"))) ] && echo "ok: --no-embed writes the EXR beside the .glb" \
    || { echo "FAIL: --no-embed wrote $(ls "$tmp/ne")"; fail=1; }
"$bin" bake "$level" -o "$tmp/em/out.gltf" --embed "${small[@]}"; check "bake .gltf --embed" 0 $?
[ ! -e "$tmp/em/out.probe0.radiance.exr" ] && [ "$(files_in "$tmp/em")" = 2 ] && echo "ok: --embed puts the EXR into the .bin" \
    || { echo "FAIL: --embed wrote $(ls "$tmp/em")"; fail=1; }
validates ".glb --no-embed" "$tmp/ne/out.glb"
validates ".gltf --embed" "$tmp/em/out.gltf"
"$bin" render "$tmp/em/out.gltf" -o "$tmp/em.exr" --size 96x96 -q; check "render .gltf --embed" 0 $?
cmp -s "$tmp/em.exr" "$tmp/gltf.exr" || { echo "FAIL: --embed renders differently"; fail=1; }
[ -z "$(find "$tmp" -name '*.embed-*' -o -name '*.tmp-*')" ] || { echo "FAIL: temporary files left"; fail=1; }

# 3. compression: Draco in -> Draco out (the input's bytes), meshopt, none
draco_in="$here/../shared/data/corpus/RiggedFigure/glTF-Draco/RiggedFigure.gltf"
sky="$here/../shared/data/env/KernerEnvLatLong.exr"
if [ -f "$draco_in" ] && [ -f "$sky" ] && command -v node >/dev/null 2>&1; then
    inbin=$(stat -c %s "$(dirname "$draco_in")/RiggedFigure0.bin")
    "$bin" bake "$draco_in" -o "$tmp/dk/r.gltf" --sky "$sky" "${small[@]}"; check "bake a Draco input" 0 $?
    "$bin" bake "$draco_in" -o "$tmp/dn/r.gltf" --sky "$sky" --compression none "${small[@]}"; check "bake a Draco input, --compression none" 0 $?
    keep=$(stat -c %s "$tmp/dk/r.bin"); none=$(stat -c %s "$tmp/dn/r.bin")
    echo "RiggedFigure (Draco): input .bin $inbin bytes; baked, keep: $keep bytes; --compression none: $none bytes"
    # the kept .bin is the input's Draco bytes (each view at most 3 bytes of alignment apart)
    [ "$keep" -le $((inbin + 64)) ] && [ "$none" -gt "$keep" ] && echo "ok: Draco kept: the .bin stays the input's size" \
        || { echo "FAIL: Draco input: keep $keep bytes, none $none bytes, input $inbin bytes"; fail=1; }
    json_of "$tmp/dk/r.gltf" | node -e 'const j=JSON.parse(require("fs").readFileSync(0));
      if(!j.extensionsUsed.includes("KHR_draco_mesh_compression")||!j.extensionsRequired.includes("KHR_draco_mesh_compression")) throw new Error("lists");
      for(const m of j.meshes)for(const p of m.primitives) if(!p.extensions||!p.extensions.KHR_draco_mesh_compression) throw new Error("a primitive lost Draco");'
    check "Draco in, Draco out: KHR_draco_mesh_compression on every primitive" 0 $?
    json_of "$tmp/dn/r.gltf" | node -e 'const j=JSON.parse(require("fs").readFileSync(0));
      if((j.extensionsUsed||[]).includes("KHR_draco_mesh_compression")) throw new Error("Draco left");'
    check "--compression none: no Draco" 0 $?
    validates "Draco kept" "$tmp/dk/r.gltf"
    validates "Draco input, none" "$tmp/dn/r.gltf"
else
    echo "note: the corpus, its sky or node is missing: the Draco input checks are skipped"
fi
"$bin" bake "$level" -o "$tmp/mo/out.glb" -r "$tmp/mo.json" --compression meshopt "${small[@]}"; check "bake --compression meshopt" 0 $?
"$bin" bake "$level" -o "$tmp/mf/out.glb" --compression meshopt --draco-fallback "${small[@]}"; check "bake --compression meshopt --draco-fallback" 0 $?
if command -v node >/dev/null 2>&1; then
    json_of "$tmp/mo/out.glb" | node -e 'const j=JSON.parse(require("fs").readFileSync(0));
      if(!j.extensionsRequired.includes("EXT_meshopt_compression")) throw new Error("not required");
      if(!j.buffers[1]||j.buffers[1].uri!==undefined||!j.buffers[1].extensions.EXT_meshopt_compression.fallback) throw new Error("placeholder");
      if(!j.bufferViews.some(v=>v.extensions&&v.extensions.EXT_meshopt_compression)) throw new Error("no compressed view");'
    check "meshopt: required, placeholder buffer 1 marked fallback" 0 $?
    json_of "$tmp/mf/out.glb" | node -e 'const j=JSON.parse(require("fs").readFileSync(0));
      if((j.extensionsRequired||[]).includes("EXT_meshopt_compression")||!j.extensionsUsed.includes("EXT_meshopt_compression")||j.buffers.length!==1) throw new Error("fallback form");'
    check "meshopt with fallback: only in extensionsUsed, one buffer" 0 $?
    node -e 'const s=JSON.parse(require("fs").readFileSync(process.argv[1])).settings;
      if(s.compression!=="meshopt"||s.draco!==false) throw new Error(JSON.stringify(s));' "$tmp/mo.json"
    check "report: compression meshopt" 0 $?
fi
if [ $khronos = 1 ]; then
    node "$here/tests/tools/gltf_validate.mjs" "$tmp/mo/out.glb" "$tmp/mf/out.glb" >"$tmp/k.txt"; check "meshopt outputs: Khronos glTF-Validator" 0 $?
fi
"$bin" bake "$level" -o "$tmp/dr/out.glb" -r "$tmp/dr.json" --draco "${small[@]}"; check "bake --draco (= --compression draco)" 0 $?
if command -v node >/dev/null 2>&1; then
    node -e 'const s=JSON.parse(require("fs").readFileSync(process.argv[1])).settings;
      if(s.compression!=="draco"||s.draco!==true) throw new Error(JSON.stringify(s));' "$tmp/dr.json"
    check "report: --draco says compression draco and draco true" 0 $?
fi
validates "--draco .glb" "$tmp/dr/out.glb"
# the sample level, Draco-compressed by a bake, baked again: it stays Draco, its .bin the same size
# (--no-static-gi: no VPL set, so that the .bin holds the meshes alone; a second bake of a baked
# file appends its VPL accessors and keeps the first bake's)
"$bin" bake "$level" -o "$tmp/ds/d.gltf" --draco --no-static-gi "${small[@]}"; check "bake the sample level --draco (.gltf)" 0 $?
"$bin" bake "$tmp/ds/d.gltf" -o "$tmp/dk2/o.gltf" --no-static-gi "${small[@]}"; check "bake the Draco sample level again (keep)" 0 $?
"$bin" bake "$tmp/ds/d.gltf" -o "$tmp/dn2/o.gltf" --compression none --no-static-gi "${small[@]}"; check "... and with --compression none" 0 $?
din=$(stat -c %s "$tmp/ds/d.bin"); dk=$(stat -c %s "$tmp/dk2/o.bin"); dn=$(stat -c %s "$tmp/dn2/o.bin")
echo "sample level: plain .bin $(stat -c %s "$here/samples/cornell/cornell_sphere.bin") bytes; Draco input .bin $din bytes; baked again, keep: $dk bytes; none: $dn bytes"
[ "$dk" -le $((din + 64)) ] && [ "$dn" -gt "$dk" ] && echo "ok: the Draco sample level stays Draco" \
    || { echo "FAIL: Draco sample level: input $din, keep $dk, none $dn bytes"; fail=1; }
validates "Draco sample level baked again" "$tmp/dk2/o.gltf"
# quantized in, quantized out: the accessors keep their component types
quant="$here/../shared/data/corpus/Avocado/glTF-Quantized/Avocado.gltf"
if [ -f "$quant" ] && [ -f "$sky" ] && command -v node >/dev/null 2>&1; then
    "$bin" bake "$quant" -o "$tmp/qa/a.glb" --sky "$sky" "${small[@]}"; check "bake a quantized input" 0 $?
    node -e 'const fs=require("fs"),b=fs.readFileSync(process.argv[2]),o=JSON.parse(b.subarray(20,20+b.readUInt32LE(12)));
      const i=JSON.parse(fs.readFileSync(process.argv[1]));
      i.accessors.forEach((a,k)=>{const x=o.accessors[k];
        if(x.componentType!==a.componentType||!!x.normalized!==!!a.normalized) throw new Error("accessor "+k+" changed type");});
      if(!o.extensionsRequired.includes("KHR_mesh_quantization")) throw new Error("KHR_mesh_quantization dropped");' \
      "$quant" "$tmp/qa/a.glb"
    check "quantized in, quantized out: component types kept" 0 $?
fi
"$bin" bake "$level" -o "$tmp/x/out.glb" --compression zip "${small[@]}" 2>"$tmp/err.txt"; check "--compression zip refused" 1 $?
grep -q "keep, none, draco or meshopt" "$tmp/err.txt" || { echo "FAIL: --compression zip: $(cat "$tmp/err.txt")"; fail=1; }
[ ! -e "$tmp/x" ] || [ -z "$(ls -A "$tmp/x")" ] || { echo "FAIL: a refused bake wrote $(ls "$tmp/x")"; fail=1; }
"$bin" bake --help | grep -q -- "--compression MODE" && "$bin" bake --help | grep -q -- "--embed, --no-embed"
check "help names --compression and --embed" 0 $?

# 4. interrupted while writing a .glb: nothing is left (no .glb, no temporary EXR)
"$bin" bake "$level" -o "$tmp/i/out.glb" --metal silver=Ag --probe-size 64 --probe-spp 16 -q &
pid=$!; sleep 1; kill -INT $pid; wait $pid; rc=$?
if [ $rc -ne 0 ]; then
    [ -z "$(ls -A "$tmp/i" 2>/dev/null)" ] && echo "ok: interrupted .glb bake left nothing (exit $rc)" || { echo "FAIL: interrupted bake left $(ls -A "$tmp/i")"; fail=1; }
else
    echo "ok: the bake finished before the signal (nothing to check)"
fi
exit $fail
