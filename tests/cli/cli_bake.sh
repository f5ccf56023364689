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
  const tall=r.dynamicObjects.find(d=>d.name==="tall_box"); if(!tall||tall.probe) throw new Error("tall box must be skipped");' "$tmp/a/report.json"
check "report: stages, the skipped tall box" 0 $?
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
pid=$!; sleep 1; kill -INT $pid; wait $pid; rc=$?
if [ $rc -ne 0 ]; then
    [ -z "$(ls -A "$tmp/i" 2>/dev/null)" ] && echo "ok: interrupted bake left nothing (exit $rc)" || { echo "FAIL: interrupted bake left $(ls "$tmp/i")"; fail=1; }
else
    echo "ok: the bake finished before the signal (nothing to check)"
fi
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
