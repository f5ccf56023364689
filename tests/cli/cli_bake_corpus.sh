#!/usr/bin/env bash
# cli_bake_corpus.sh BURNISH: the baker's metal decisions on third-party
# models of the corpus (../shared/data/corpus next to the checkout; exit 77,
# skipped, when it is absent), every node dynamic under a sky:
#   - DamagedHelmet (glTF-Binary): metallicFactor 1 with a metallicRoughness
#     texture; the roughness range of its metal comes from the texels, so the
#     report must not say 1.00..1.00 (the factor's);
#   - Avocado (glTF-Quantized): metallicFactor 1 (the default) but a texture
#     whose metallic channel is 0 over the fruit: not a metal.
set -u
bin=$1
. "$(dirname "$0")/lib.sh"
corpus="$here/../shared/data/corpus"
sky="$here/../shared/data/env/KernerEnvLatLong.exr"
helmet="$corpus/DamagedHelmet/glTF-Binary/DamagedHelmet.glb"
avocado="$corpus/Avocado/glTF-Quantized/Avocado.gltf"
if [ ! -f "$helmet" ] || [ ! -f "$avocado" ] || [ ! -f "$sky" ]; then
    echo "skipped: the corpus or the sky is not in ../shared/data"
    exit 77
fi
small=(--probe-size 16 --probe-spp 1 --vpl-paths 500 --vpl-bake 64 --vpl-out 64 --sky "$sky")
"$bin" bake "$helmet" -o "$tmp/h/out.glb" --dynamic '*' -r "$tmp/h/report.json" "${small[@]}" >"$tmp/h.out" 2>"$tmp/h.err"
check "bake DamagedHelmet --dynamic '*'" 0 $?
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  const metals=r.dynamicObjects.filter(d=>d.metal);
  if(!metals.length) throw new Error("no dynamic metal");
  for(const d of metals){ const [a,b]=d.roughness;
    if(!(a<b)) throw new Error(d.name+": roughness "+a+".."+b+" (the factor, not the texels)");
    console.log("ok: "+d.name+": roughness "+a.toFixed(2)+".."+b.toFixed(2)); }
  if(r.metals.length!==1) throw new Error("one conductor material");' "$tmp/h/report.json"
check "DamagedHelmet: the roughness range from the texture" 0 $?
grep -q "roughness 1.00..1.00" "$tmp/h/report.json" && { echo "FAIL: the report still says roughness 1.00..1.00"; fail=1; }
"$bin" bake "$avocado" -o "$tmp/a/out.gltf" --dynamic '*' -r "$tmp/a/report.json" "${small[@]}" >"$tmp/a.out" 2>"$tmp/a.err"
check "bake Avocado (quantized) --dynamic '*'" 0 $?
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  if(r.metals.length!==0) throw new Error("Avocado must not be a metal: "+JSON.stringify(r.metals));
  if(r.dynamicObjects.some(d=>d.metal)) throw new Error("a dynamic metal");
  if(!r.dynamicObjects.some(d=>d.probe)) throw new Error("the dielectric avocado must get a probe");
  if(!r.notes.some(n=>/not a conductor/.test(n))) throw new Error("no note why it is not a conductor");' "$tmp/a/report.json"
check "Avocado: not a metal, a diffuse-only probe" 0 $?
exit $fail
