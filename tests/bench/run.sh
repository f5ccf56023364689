#!/usr/bin/env bash
# tests/bench/run.sh RELEASE_BUILD_DIR: every benchmark, on a release build.
# Writes docs/img/*.png, build/bench/*.csv and the generated tables embedded
# in docs/*.md (between "<!-- BEGIN bench X -->" and "<!-- END bench X -->").
set -euo pipefail
build=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
bin="$build/cli/burnish"
out="$here/build/bench"
mkdir -p "$out" "$here/docs/img"

# splice FILE NAME GENERATED: replace the marked block of FILE with GENERATED.
splice() {
    local file=$1 name=$2 gen=$3
    awk -v b="<!-- BEGIN bench $name -->" -v e="<!-- END bench $name -->" -v g="$gen" '
        $0 == b { print; while ((getline line < g) > 0) print line; skip = 1; next }
        $0 == e { skip = 0 }
        !skip { print }' "$file" >"$file.tmp" && mv "$file.tmp" "$file"
}

echo "== bench fresnel"
"$bin" bench fresnel --csv "$out/fresnel.csv" --markdown "$out/fresnel.md" --plot "$here/docs/img/fresnel.png" | tee "$out/fresnel.txt"
splice "$here/docs/fresnel.md" fresnel "$out/fresnel.md"

echo "== fresnel dip sweep (the exponent of the rational model's dip term)"
for d in 1 2 3 4 5 6; do "$build/tests/bench/fresnel_dip_sweep_$d"; done | tee "$out/fresnel_dip_sweep.txt"
{ echo '```'; cat "$out/fresnel_dip_sweep.txt"; echo '```'; } >"$out/fresnel_dip_sweep.md"
splice "$here/docs/fresnel.md" fresnel-dip "$out/fresnel_dip_sweep.md"

echo "== GGX prefilter: ours vs Filament cmgen vs a brute-force convolution"
# cmgen comes with libfilament-tools (scripts/deps-extra.txt); without it only ours is reported.
env_kerner="$here/../shared/data/env/KernerEnvLatLong.exr"
if [ -f "$env_kerner" ]; then
    "$build/tests/bench/bench_prefilter" --env "$env_kerner" --out "$out" --runs 5 --texels 256 \
        --cmgen "$(command -v cmgen || echo none)" | tee "$out/prefilter.txt"
else
    echo "bench_prefilter: $env_kerner not found (../shared/data next to the checkout): skipped"
fi
