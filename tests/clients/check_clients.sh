#!/usr/bin/env bash
# check_clients.sh BURNISH: baked outputs load in third-party clients with the
# right counts: the Khronos glTF-Validator (0 errors), Blender 3.4's importer
# (headless) and three.js GLTFLoader under Node. Expected counts come from the
# file's own JSON: nodes reachable from the scene, nodes with a mesh, materials
# the meshes use. Skips (77) a client that is not installed.
set -u
bin=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
small=(--probe-size 16 --vpl-paths 1000 --vpl-bake 256 --vpl-out 64 -q)
"$bin" bake "$here/samples/cornell/cornell_sphere.gltf" -o "$tmp/cornell.gltf" --metal silver=Ag "${small[@]}" || exit 1
"$bin" bake "$here/samples/cornell/cornell_sphere.gltf" -o "$tmp/cornell.glb" --metal silver=Ag "${small[@]}" || exit 1
"$bin" bake "$here/samples/cornell/cornell_sphere.gltf" -o "$tmp/cornell_draco.gltf" --metal silver=Ag --draco-fallback "${small[@]}" || exit 1
files=("$tmp/cornell.gltf" "$tmp/cornell.glb" "$tmp/cornell_draco.gltf")

node "$here/tests/tools/gltf_validate.mjs" "${files[@]}" || fail=1

expect() { # FILE -> "nodes meshObjects materials"
    node -e '
const fs=require("fs"); const f=process.argv[1]; let d=fs.readFileSync(f);
const j = d.subarray(0,4).toString()==="glTF" ? JSON.parse(d.subarray(20,20+d.readUInt32LE(12))) : JSON.parse(d);
const seen=new Set(); const walk=(n)=>{ if(seen.has(n)) return; seen.add(n); (j.nodes[n].children||[]).forEach(walk); };
(j.scenes[j.scene||0].nodes||[]).forEach(walk);
const meshNodes=[...seen].filter(n=>j.nodes[n].mesh!==undefined);
const mats=new Set(); meshNodes.forEach(n=>j.meshes[j.nodes[n].mesh].primitives.forEach(p=>p.material!==undefined&&mats.add(p.material)));
console.log(seen.size, meshNodes.length, mats.size);' "$1"
}

for f in "${files[@]}"; do
    read -r en em emat <<<"$(expect "$f")"
    out=$(node "$here/tests/clients/three_load.mjs" "$f" 2>/dev/null | tail -1)
    if node -e 'const r=JSON.parse(process.argv[1]); const [n,m,mat]=process.argv.slice(2).map(Number);
        if(r.nodes!==n||r.meshObjects!==m||r.materials!==mat||!r.rootExtension||r.probes<1) process.exit(1);' "$out" "$en" "$em" "$emat"; then
        echo "ok: three.js $(basename "$f"): $out"
    else
        echo "FAIL: three.js $(basename "$f"): $out, expected nodes $en, mesh objects $em, materials $emat, the extension"; fail=1
    fi
    case "$f" in *draco*)
        # Debian's Blender 3.4 ships without its Draco library (libextern_draco.so,
        # docs/ecosystem.md §4.3): it cannot import KHR_draco_mesh_compression at all
        echo "skip: Blender $(basename "$f"): Debian's Blender has no Draco decoder"
        continue ;;
    esac
    if command -v blender >/dev/null 2>&1; then
        bl=$(timeout 300 blender -b --factory-startup --python "$here/tests/clients/blender_import.py" -- "$f" 2>/dev/null | grep '^BURNISH_COUNTS ' | cut -d' ' -f2-)
        if [ -n "$bl" ] && node -e 'const r=JSON.parse(process.argv[1]); const [m,mat]=process.argv.slice(2).map(Number);
            if(r.result[0]!=="FINISHED"||r.mesh_objects!==m||r.materials!==mat) process.exit(1);' "$bl" "$em" "$emat"; then
            echo "ok: Blender $(basename "$f"): $bl"
        else
            echo "FAIL: Blender $(basename "$f"): ${bl:-no result}, expected mesh objects $em, materials $emat"; fail=1
        fi
    else
        echo "skip: Blender is not installed (scripts/setup-deps.sh installs it)"
    fi
done
exit $fail
