#!/usr/bin/env bash
# corpus_test.sh BURNISH CORPUS_COMPARE CORPUS_DIR SKY OUT_DIR [FILTER]: every
# glTF model of the corpus (third-party files as pipelines carry them:
# CORPUS_DIR/SOURCES.md) run as a user would, twice:
#   alone    bake -o .glb with every mesh node dynamic (--dynamic '*') and a sky;
#   cornell  the model placed as one dynamic object in the Cornell sample level
#            (samples/cornell/place_in_cornell.mjs), baked to .gltf;
# then, for each bake: `burnish validate` (0 errors), the Khronos glTF-Validator
# (0 errors), the node/mesh/material/animation/skin/texture counts and every
# input extension kept (gltf_summary.py), `burnish render` and `burnish
# reference` of the same frame, compared by corpus_compare.
#
# Outcome per model and mode: "ok" (baked, validated, kept, a lit frame that
# matches the reference within the tolerances below), "refused" (bake exit 2
# or 3 with a message that names a JSON pointer: what is unsupported) or FAIL
# with the reason. One line per run, a summary line, and OUT_DIR/corpus.md, the
# table of docs/CORPUS.md. Exit 1 if any FAIL. FILTER (a grep -E pattern on
# the model's path) runs a subset.
#
# Tolerances (frame against reference, over the pixels either covers, in
# what a user sees: the PNG encoding of `burnish render`, clamp to [0, 1] and
# the sRGB transfer function; corpus_compare.c):
#   SRGB_RMSE_MAX 0.15 (15 % of the display range). The sample level itself,
#     the Cornell box with its metal sphere and box and no corpus model, baked
#     and compared with these same settings, measures 0.051 (the BASELINE line
#     this script prints first): the error of the runtime's methods plus the
#     reference's noise at REF_SPP = 64 with the small probes used here
#     (PROBE_SIZE 32, 1 ray per texel, so that 40 bakes fit in the test's
#     time). A model may add twice that much again: 3 x 0.051 = 0.154.
#   SRGB_RATIO within [0.8, 1.25]: the mean display luminance of the runtime
#     frame over the reference's; a bias of 20 % either way (1 / 0.8 = 1.25),
#     a little over twice the baseline's own (measured 1.086).
#   "lit": at least one pixel of the runtime frame with luminance > 1e-4.
# A frame's relative RMSE in linear radiance (docs/BENCHMARKS.md's measure) is
# printed too; it is not a criterion here: a visible emitter dominates it.
# CORPUS_REFERENCE (optional): another burnish for the reference frames, to
# measure an older build's bakes and frames against the current reference.
set -u
burnish=$1 compare=$2 corpus=$3 sky=$4 out=$5 filter=${6:-.}
reference=${CORPUS_REFERENCE:-$burnish}
here=$(cd "$(dirname "$0")/../.." && pwd)
SRGB_RMSE_MAX=0.15 RATIO_MIN=0.8 RATIO_MAX=1.25
PROBE_SIZE=32 SIZE=96x96 REF_SPP=64
[ -d "$corpus" ] || { echo "corpus_test: $corpus not found, skipped"; exit 77; }
command -v node >/dev/null 2>&1 || { echo "corpus_test: node not found, skipped"; exit 77; }
[ -d "$here/node_modules/gltf-validator" ] || { echo "corpus_test: node_modules/gltf-validator missing, skipped"; exit 77; }
rm -rf "$out"
mkdir -p "$out"
summary="python3 $here/tests/corpus/gltf_summary.py"
table="$out/corpus.md"
printf '| model | alone (every mesh node dynamic, a sky) | in the Cornell level |\n|---|---|---|\n' >"$table"
n_ok=0 n_refused=0 n_fail=0 runs=0

# one run: mode input output-extension -> sets $result (ok/refused/FAIL: ...)
run() {
    local mode=$1 input=$2 ext=$3 dir=$4
    local baked="$dir/baked.$ext" flags=()
    [ "$mode" = alone ] && flags=(--dynamic '*' --sky "$sky")
    "$burnish" bake "$input" -o "$baked" "${flags[@]}" --probe-size $PROBE_SIZE --probe-spp 1 \
        --vpl-paths 2000 --vpl-bake 512 --threads 2 -q >"$dir/bake.log" 2>&1
    local rc=$?
    if [ $rc = 2 ] || [ $rc = 3 ]; then
        # a refusal names what is unsupported and where: a JSON pointer and
        # the words of the loader's refusals (bn_gltf.h)
        local msg
        msg=$(grep -m1 'burnish bake: ' "$dir/bake.log" | sed 's/^burnish bake: [^:]*: //')
        if echo "$msg" | grep -Eq '/[A-Za-z]+(/[0-9A-Za-z_]+)*' &&
            echo "$msg" | grep -Eqi 'unsupported|not supported|cannot honour|burnish reads|cannot decode'; then
            result="refused (exit $rc): $msg"; return
        fi
        result="FAIL: bake exit $rc, a message that does not say what is unsupported: $msg"; return
    fi
    [ $rc = 0 ] || { result="FAIL: bake exit $rc: $(tail -1 "$dir/bake.log")"; return; }
    "$burnish" validate "$baked" >"$dir/validate.log" 2>&1 || { result="FAIL: burnish validate: $(head -3 "$dir/validate.log" | tr '\n' ' ')"; return; }
    node "$here/tests/tools/gltf_validate.mjs" "$baked" >"$dir/khronos.log" 2>&1 || { result="FAIL: Khronos validator: $(head -3 "$dir/khronos.log" | tr '\n' ' ')"; return; }
    local before after
    before=$($summary "$input") after=$($summary "$baked")
    [ "$before" = "$after" ] || { result="FAIL: not kept: input $before, bake $after"; return; }
    local skyref=()
    [ "$mode" = alone ] && skyref=(--sky "$sky")
    "$burnish" render "$baked" -o "$dir/rt.exr" --size $SIZE -q >"$dir/render.log" 2>&1 || { result="FAIL: render: $(tail -1 "$dir/render.log")"; return; }
    "$reference" reference "$baked" -o "$dir/ref.exr" --size $SIZE --spp $REF_SPP --background black "${skyref[@]}" \
        --threads 2 >"$dir/reference.log" 2>&1 || { result="FAIL: reference: $(tail -1 "$dir/reference.log")"; return; }
    local m
    m=$("$compare" "$dir/rt.exr" "$dir/ref.exr") || { result="FAIL: compare: $m"; return; }
    echo "$m" >"$dir/compare.txt"
    local lit ratio rmse rel
    lit=$(echo "$m" | sed 's/.*lit=\([^ ]*\).*/\1/') ratio=$(echo "$m" | sed 's/.*srgb_ratio=\([^ ]*\).*/\1/')
    rmse=$(echo "$m" | sed 's/.*srgb_rmse=\([^ ]*\).*/\1/') rel=$(echo "$m" | sed 's/.*rel_rmse=\([^ ]*\).*/\1/')
    awk -v l="$lit" 'BEGIN { exit !(l > 0) }' || { result="FAIL: black frame ($m)"; return; }
    awk -v r="$ratio" -v a=$RATIO_MIN -v b=$RATIO_MAX 'BEGIN { exit !(r >= a && r <= b) }' ||
        { result="FAIL: mean off the reference: sRGB ratio $ratio outside [$RATIO_MIN, $RATIO_MAX] (sRGB RMSE $rmse)"; return; }
    awk -v r="$rmse" -v t=$SRGB_RMSE_MAX 'BEGIN { exit !(r <= t) }' ||
        { result="FAIL: sRGB RMSE $rmse > $SRGB_RMSE_MAX (ratio $ratio)"; return; }
    result="ok: sRGB RMSE $rmse, ratio $ratio (linear rel RMSE $rel), lit $lit"
}

# the baseline: the sample level alone, the same settings
mkdir -p "$out/baseline"
run cornell "$here/samples/cornell/cornell_sphere.gltf" gltf "$out/baseline"
printf '%-60s %-8s %s\n' "BASELINE samples/cornell/cornell_sphere.gltf" cornell "$result"
case $result in ok*) ;; *) n_fail=$((n_fail + 1)) ;; esac

while IFS= read -r model; do
    rel=${model#"$corpus"/}
    echo "$rel" | grep -Eq "$filter" || continue
    id=$(echo "$rel" | tr '/' '_')
    cells=()
    for mode in alone cornell; do
        dir="$out/$id/$mode"
        mkdir -p "$dir"
        if [ "$mode" = alone ]; then
            run alone "$model" glb "$dir"
        elif node "$here/samples/cornell/place_in_cornell.mjs" "$model" "$dir/in" >"$dir/place.log" 2>&1; then
            run cornell "$dir/in/cornell_placed.gltf" gltf "$dir"
        else
            result="FAIL: placing: $(tail -1 "$dir/place.log")"
        fi
        runs=$((runs + 1))
        case $result in
            ok*) n_ok=$((n_ok + 1)) ;;
            refused*) n_refused=$((n_refused + 1)) ;;
            *) n_fail=$((n_fail + 1)) ;;
        esac
        printf '%-60s %-8s %s\n' "$rel" "$mode" "$result"
        cells+=("$(echo "$result" | sed 's/|/\\|/g')")
    done
    printf '| %s | %s | %s |\n' "$rel" "${cells[0]}" "${cells[1]}" >>"$table"
done < <(find "$corpus" \( -name '*.gltf' -o -name '*.glb' \) | LC_ALL=C sort)

echo "corpus: $runs runs: $n_ok ok, $n_refused refused, $n_fail FAIL (table: $table)"
[ $n_fail = 0 ]
