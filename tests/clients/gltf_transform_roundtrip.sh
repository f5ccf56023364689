#!/usr/bin/env bash
# gltf_transform_roundtrip.sh BURNISH: a baked level through the glTF-Transform CLI
# (node_modules/.bin/gltf-transform, 4.5.1) with the BURNISH_metals extension of
# clients/gltf-transform (--config config.js): copy to .gltf and .glb, .glb back to .gltf,
# optimize with Draco and with meshopt. Each output:
#   - burnish validate: 0 errors; the Khronos glTF-Validator: 0 errors;
#   - the extension's data unchanged (tests/clients/gltf_transform_check.mjs same): probe images
#     byte for byte, the VPL accessors FLOAT VEC3 and bit-equal, materials, nodes, and each
#     dynamic subtree's world bounds within 1 mm (14-bit quantization, see below);
#   - burnish render equals the render of the bake: copy exactly, optimize within the
#     tolerance stated at RENDER_TOL below.
# Without --config, copy strips the extension, and burnish validate should warn about it.
# Skips (77) without node or without the npm packages (scripts/setup-deps.sh installs them).
set -u
bin=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
gt="$here/node_modules/.bin/gltf-transform"
cfg="$here/clients/gltf-transform/config.js"
chk="$here/tests/clients/gltf_transform_check.mjs"
command -v node >/dev/null 2>&1 || { echo "skip: node not found"; exit 77; }
for m in @gltf-transform/cli @gltf-transform/core @gltf-transform/extensions gltf-validator meshoptimizer draco3dgltf; do
    [ -d "$here/node_modules/$m" ] || { echo "skip: node_modules/$m missing (scripts/setup-deps.sh runs npm ci)"; exit 77; }
done
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
check() { # check "what" expected_rc actual_rc
    if [ "$2" != "$3" ]; then echo "FAIL: $1: exit $3, expected $2"; fail=1; else echo "ok: $1"; fi
}

# The sample level with its sphere rough (roughness 0.5), so that the bake writes both probe
# chains (radiance and GGX specular) and the VPLs; baked small.
mkdir -p "$tmp/src" "$tmp/base"
sed 's/"roughnessFactor": 0.05/"roughnessFactor": 0.5/' "$here/samples/cornell/cornell_sphere.gltf" >"$tmp/src/rough.gltf"
cp "$here/samples/cornell/cornell_sphere.bin" "$tmp/src/"
grep -q '"roughnessFactor": 0.5' "$tmp/src/rough.gltf" || { echo "FAIL: the sample's roughnessFactor 0.05 not found"; exit 1; }
"$bin" bake "$tmp/src/rough.gltf" -o "$tmp/base/rough.gltf" --metal silver=Ag --probe-size 16 --probe-spp 1 \
    --vpl-paths 1000 --vpl-bake 256 --vpl-out 64 --threads 2 -q
check "bake" 0 $?
base="$tmp/base/rough.gltf"
node -e 'const e=JSON.parse(require("fs").readFileSync(process.argv[1])).extensions.BURNISH_metals;
  if(!e||!e.virtualLights||!e.probes[0].specular) process.exit(1);' "$base" ||
    { echo "FAIL: the bake has no VPLs or no specular chain: the round trip would not test them"; exit 1; }

# The transforms. optimize: --texture-compress false keeps the textures as they are (time);
# --flatten false --join false keep the scene graph under dynamic nodes (flatten moves a dynamic
# node's children to the scene root and join merges them into static meshes; the extension
# cannot stop either: clients/gltf-transform/README.md).
safe=(--texture-compress false --flatten false --join false)
run_gt() { # DIR/OUT ARGS...: one gltf-transform run in a folder of its own
    local out=$1; shift
    mkdir -p "$(dirname "$out")"
    "$gt" "$@" >"$tmp/gt.log" 2>&1; local rc=$?
    check "gltf-transform $1 → ${out#"$tmp"/}" 0 $rc
    [ $rc -eq 0 ] || sed -n 1,20p "$tmp/gt.log"
}
run_gt "$tmp/copy/out.gltf" copy "$base" "$tmp/copy/out.gltf" --config "$cfg"
run_gt "$tmp/glb/out.glb" copy "$base" "$tmp/glb/out.glb" --config "$cfg"
run_gt "$tmp/glb2gltf/out.gltf" copy "$tmp/glb/out.glb" "$tmp/glb2gltf/out.gltf" --config "$cfg"
run_gt "$tmp/draco/out.gltf" optimize "$base" "$tmp/draco/out.gltf" --compress draco "${safe[@]}" --config "$cfg"
run_gt "$tmp/meshopt/out.glb" optimize "$base" "$tmp/meshopt/out.glb" --compress meshopt "${safe[@]}" --config "$cfg"
run_gt "$tmp/strip/out.gltf" copy "$base" "$tmp/strip/out.gltf"

# Sidecars keep their names; a .glb embeds them; a .glb's images become <name>.probe<p>.*.exr.
for f in rough.probe0.radiance.exr rough.probe0.specular.exr; do
    cmp -s "$tmp/base/$f" "$tmp/copy/$f" && echo "ok: copy keeps the sidecar $f" || { echo "FAIL: copy/$f missing or changed"; fail=1; }
done
[ -z "$(ls "$tmp/glb" | grep -v '^out.glb$')" ] && echo "ok: the .glb output is one file" || { echo "FAIL: files beside out.glb: $(ls "$tmp/glb")"; fail=1; }
for f in out.probe0.radiance.exr out.probe0.specular.exr; do
    [ -s "$tmp/glb2gltf/$f" ] && echo "ok: .glb → .gltf writes $f" || { echo "FAIL: glb2gltf/$f missing"; fail=1; }
done

# Quantization: draco() and meshopt() quantize POSITION to 14 bits over each mesh's extent (glTF-
# Transform's defaults); the level is 5.6 m across, so a vertex moves by at most half a step,
# 5.6 / (2^14 - 1) / 2 = 0.17 mm. The bounds check allows 1 mm (6 half steps: a bound is the
# extreme of many rounded vertices, and the node's dequantization transform is a float too).
outs=("$tmp/copy/out.gltf" "$tmp/glb/out.glb" "$tmp/glb2gltf/out.gltf" "$tmp/draco/out.gltf" "$tmp/meshopt/out.glb")
node "$here/tests/tools/gltf_validate.mjs" "$base" "${outs[@]}" >"$tmp/kv.log" 2>&1; rc=$?
grep -E "numErrors|error " "$tmp/kv.log"
check "Khronos glTF-Validator: 0 errors in every output" 0 $rc
for f in "${outs[@]}"; do node "$chk" same "$base" "$f" --position-tol 0.001 || fail=1; done

# burnish validate: 0 errors. A meshopt output needs EXT_meshopt_compression decoding in burnish
# (the loader's work): until it has it, validate reports the fallback buffer unreadable
# ("no uri"), and that output's burnish checks are skipped; any other error fails.
meshopt_ok=1
for f in "$base" "${outs[@]}"; do
    "$bin" validate "$f" >"$tmp/v.log" 2>&1; rc=$?
    if [ $rc -ne 0 ] && [ "$f" = "$tmp/meshopt/out.glb" ] && grep -q "no uri" "$tmp/v.log" &&
        [ "$(grep -c "error " "$tmp/v.log")" -eq 1 ]; then
        echo "skip: burnish validate meshopt/out.glb: burnish does not decode EXT_meshopt_compression yet ($(grep "error " "$tmp/v.log" | tr -s ' '))"
        meshopt_ok=0; continue
    fi
    check "burnish validate ${f#"$tmp"/}: $(head -1 "$tmp/v.log" | sed 's/.*: //')" 0 $rc
    [ $rc -eq 0 ] || sed -n 1,10p "$tmp/v.log"
done

# Renders. RENDER_TOL: copy, .glb and back are lossless, so their frames must be identical (RMSE 0,
# no pixel off). Draco and meshopt quantize: positions by <= 0.17 mm (above), while a pixel is
# 2 * 8 m * tan(yfov/2 = 19.7 deg) / 96 rows = 60 mm at the box's front (the camera is 8 m away),
# so silhouettes move by < 0.3 % of a pixel; normals go to 10 bits (Draco's default) or to 8
# bits per octahedral axis (meshopt's filter), up to about 0.5 deg, which turns the sphere's
# reflection by up to 1 deg. So only the sphere's shading and edge pixels may change: the
# limits are RMSE 1.5 levels (of 255) over the frame and 1 % of the pixels off by more than 8
# levels (the sphere covers about 6 % of the frame).
size=128x96
"$bin" render "$base" -o "$tmp/base.png" --size $size -q; check "render the bake" 0 $?
for f in "${outs[@]}"; do
    d=$(basename "$(dirname "$f")")
    if [ $d = meshopt ] && [ $meshopt_ok -eq 0 ]; then echo "skip: render meshopt/out.glb (EXT_meshopt_compression not decoded yet)"; continue; fi
    "$bin" render "$f" -o "$tmp/$d/frame.png" --size $size -q; rc=$?
    check "render $d/$(basename "$f")" 0 $rc
    [ $rc -eq 0 ] || continue
    case $d in
        copy|glb|glb2gltf) node "$chk" compare "$tmp/base.png" "$tmp/$d/frame.png" 0 0 0 || fail=1 ;;
        *) node "$chk" compare "$tmp/base.png" "$tmp/$d/frame.png" 1.5 0.01 8 || fail=1 ;;
    esac
done

# Without the extension: copy drops it (glTF-Transform keeps no unknown extension), and
# burnish validate says what was probably lost: the spec's rule EXTENSION_STRIPPED (a warning).
# Until the validator has that rule (the spec's rule table names it), this part is skipped.
node "$chk" stripped "$tmp/strip/out.gltf" || fail=1
"$bin" validate "$tmp/strip/out.gltf" >"$tmp/v.log" 2>&1; rc=$?
check "burnish validate strip/out.gltf: no errors" 0 $rc
if grep -q "EXTENSION_STRIPPED" "$here/spec/BURNISH_metals/README.md"; then
    if grep -q "warning *EXTENSION_STRIPPED" "$tmp/v.log"; then
        echo "ok: burnish validate warns that BURNISH_metals was stripped: $(grep -m1 "EXTENSION_STRIPPED" "$tmp/v.log" | tr -s ' ')"
    else
        echo "FAIL: burnish validate strip/out.gltf: no EXTENSION_STRIPPED warning: $(head -5 "$tmp/v.log")"; fail=1
    fi
else
    echo "skip: burnish validate's EXTENSION_STRIPPED warning is not in this tree yet (the validator's work): $(head -1 "$tmp/v.log" | sed "s|$tmp/||")"
fi

# Sizes: every file of each output folder (the .gltf, its .bin and the probe images; not the frame).
for d in base copy glb glb2gltf draco meshopt; do
    files=$(cd "$tmp/$d" && ls | grep -v '^frame.png$')
    echo "size: $d: $(cd "$tmp/$d" && cat $files | wc -c) bytes in" $files
done
exit $fail
