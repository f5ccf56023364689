#!/usr/bin/env bash
# cli_validate.sh BURNISH: `burnish validate` end to end: exit codes, text and
# JSON reports (Khronos glTF-Validator shape), --max-issues.
set -u
bin=$1
fx="$(cd "$(dirname "$0")/.." && pwd)/validator"
. "$(dirname "$0")/lib.sh"

"$bin" validate "$fx/good_base.gltf" >"$tmp/out"; check "valid file" 0 $?
grep -q "0 errors" "$tmp/out" || { echo "FAIL: summary line"; fail=1; }
"$bin" validate "$fx/PROBE_UNUSED.gltf" >/dev/null; check "warnings only" 0 $?
"$bin" validate "$fx/FRESNEL_INCONSISTENT.gltf" >"$tmp/out"; check "has errors" 3 $?
grep -q "FRESNEL_INCONSISTENT" "$tmp/out" || { echo "FAIL: code in text report"; fail=1; }
"$bin" validate "$fx/JSON_SYNTAX.gltf" >/dev/null; check "cannot parse" 2 $?
"$bin" validate "$fx/GLB_CONTAINER.glb" >/dev/null; check "bad GLB" 2 $?
"$bin" validate "$tmp/none.gltf" >/dev/null; check "missing file" 2 $?
"$bin" validate >/dev/null 2>&1; check "no file" 1 $?
"$bin" validate --max-issues x "$fx/good_base.gltf" >/dev/null 2>&1; check "bad option" 1 $?
"$bin" validate "$fx/good_base.gltf" "$fx/METALLIC_NOT_ONE.gltf" "$fx/ONE_OF.gltf" >/dev/null; check "worst of several" 3 $?
"$bin" validate --json "$fx/ACCESSOR_TYPE.gltf" >"$tmp/r.json"; check "--json" 3 $?
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  if (r.issues.numErrors!==1||r.issues.messages.length!==1) throw new Error("counts");
  const m=r.issues.messages[0];
  if (m.code!=="ACCESSOR_TYPE"||m.severity!==0||m.pointer!=="/extensions/BURNISH_metals/virtualLights/flux") throw new Error(JSON.stringify(m));
  if (typeof r.info.probeCount!=="number"||r.issues.truncated!==false) throw new Error("info");' "$tmp/r.json"
check "--json report shape" 0 $?
"$bin" validate --json "$fx/good_base.gltf" "$fx/ONE_OF.gltf" >"$tmp/a.json"
node -e 'const a=JSON.parse(require("fs").readFileSync(process.argv[1])); if(!Array.isArray(a)||a.length!==2) throw 1' "$tmp/a.json"
check "--json with several files is an array" 0 $?
"$bin" validate --json --max-issues 1 "$fx/DYNAMIC_WITHOUT_PROBE.gltf" >"$tmp/t.json"
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1])); if(r.issues.messages.length!==1) throw 1' "$tmp/t.json"
check "--max-issues keeps N" 0 $?
# core glTF rules and what a stripping tool leaves (spec rules 48 to 55)
"$bin" validate "$fx/EXTENSION_STRIPPED.gltf" >"$tmp/out"; check "stripped extension: a warning" 0 $?
grep -q "warning EXTENSION_STRIPPED" "$tmp/out" || { echo "FAIL: stripped extension not named"; fail=1; }
grep -q "probably" "$tmp/out" || { echo "FAIL: stripped extension: what was lost"; fail=1; }
"$bin" validate "$fx/COMPRESSED_DATA_INVALID.gltf" >"$tmp/out"; check "Draco payload that does not decode" 3 $?
grep -q "COMPRESSED_DATA_INVALID  */meshes/0/primitives/0/extensions/KHR_draco_mesh_compression" "$tmp/out" ||
  { echo "FAIL: decode failure pointer"; cat "$tmp/out"; fail=1; }
"$bin" validate "$fx/ASSET_VERSION_major3.gltf" >"$tmp/out"; check "glTF 3.0 is an error" 3 $?
"$bin" validate "$fx/good_instancing.gltf" >/dev/null; check "instanceProbes, one per instance" 0 $?
"$bin" validate "$fx/INSTANCE_PROBES.gltf" >/dev/null; check "instanceProbes of the wrong length" 3 $?
"$bin" validate "$fx/UNSUPPORTED_EXTENSION.gltf" >"$tmp/out"; check "a required extension burnish cannot honour" 3 $?
grep -q "UNSUPPORTED_EXTENSION  */extensionsRequired/0 *EXT_no_such_extension" "$tmp/out" ||
  { echo "FAIL: unsupported extension not named"; cat "$tmp/out"; fail=1; }
"$bin" validate "$fx/EXTENSION_NOT_INTERPRETED.gltf" >"$tmp/out"; check "a used extension burnish approximates" 0 $?
grep -q "info    EXTENSION_NOT_INTERPRETED */extensionsUsed/1 *KHR_materials_clearcoat" "$tmp/out" ||
  { echo "FAIL: how the extension is treated"; cat "$tmp/out"; fail=1; }
# a real meshopt file (gltfpack -c, ../shared/data/corpus), and a copy whose first compressed
# bufferView lost its header byte: the decode rule (53) names that bufferView
helmet="$here/../shared/data/corpus/DamagedHelmet/glTF-Meshopt/DamagedHelmet.glb"
if [ -f "$helmet" ]; then
    "$bin" validate "$helmet" >"$tmp/out"; check "meshopt corpus file" 0 $?
    node -e 'const fs=require("fs"); const b=fs.readFileSync(process.argv[1]);
      const jl=b.readUInt32LE(12), j=JSON.parse(b.subarray(20,20+jl).toString());
      const bin=20+jl+8, i=j.bufferViews.findIndex(v=>v.extensions&&v.extensions.EXT_meshopt_compression);
      const m=j.bufferViews[i].extensions.EXT_meshopt_compression;
      if (m.buffer!==0) throw new Error("compressed data not in the BIN chunk");
      b[bin+(m.byteOffset||0)]=0; fs.writeFileSync(process.argv[2], b); console.log(i);' \
      "$helmet" "$tmp/broken.glb" >"$tmp/view"
    "$bin" validate "$tmp/broken.glb" >"$tmp/out"; check "meshopt payload that does not decode" 3 $?
    grep -q "COMPRESSED_DATA_INVALID  */bufferViews/$(cat "$tmp/view")/extensions/EXT_meshopt_compression" "$tmp/out" ||
      { echo "FAIL: meshopt decode failure pointer"; cat "$tmp/out"; fail=1; }
else
    echo "skip: $helmet not present"
fi
exit $fail
