#!/usr/bin/env bash
# cli_fresnel.sh BURNISH: the burnish command end to end for the Fresnel
# commands: help, version, exit codes, data-dir errors, outputs.
set -u
bin=$1
. "$(dirname "$0")/lib.sh"

"$bin" --help >"$tmp/out" 2>&1; check "--help" 0 $?
grep -q "exit codes" "$tmp/out" || { echo "FAIL: --help lacks the exit code table"; fail=1; }
"$bin" --version >"$tmp/out" 2>&1; check "--version" 0 $?
grep -Eq '^burnish [0-9]+\.[0-9]+\.[0-9]+$' "$tmp/out" || { echo "FAIL: --version format"; fail=1; }
"$bin" >/dev/null 2>&1; check "no command" 1 $?
"$bin" frobnicate >/dev/null 2>&1; check "unknown command" 1 $?
"$bin" metals --bogus >/dev/null 2>&1; check "unknown option" 1 $?
"$bin" metals --fresnel-error 2 >/dev/null 2>&1; check "out-of-range option" 1 $?
"$bin" metals --help >/dev/null 2>&1; check "metals --help" 0 $?
"$bin" metals --data-dir "$tmp/nowhere" >/dev/null 2>&1; check "missing data dir" 2 $?

"$bin" metals >"$tmp/metals.txt"; check "metals" 0 $?
[ "$(grep -cE '^(Ag|Al|Au|Co|Cr|Cu|Fe|Mo|Ni|Pb|Pd|Pt|Ti|V |W |Zn)' "$tmp/metals.txt")" = 16 ] || { echo "FAIL: metals lists 16"; fail=1; }
"$bin" metals --json >"$tmp/metals.json"; check "metals --json" 0 $?
node -e 'const d=JSON.parse(require("fs").readFileSync(process.argv[1]));
  if (d.metals.length!==16) throw new Error("16 metals");
  for (const m of d.metals) { if (m.fresnel.maxError>0.005) throw new Error(m.symbol+" over budget");
    if (!(m.f0.length===3 && m.ior.length===3 && m.extinction.length===3)) throw new Error("arrays"); }' "$tmp/metals.json"
check "metals --json parses, 16 metals within budget" 0 $?

# A malformed table: the message names file, line and column; exit 2.
mkdir -p "$tmp/data/metals" "$tmp/data/cie"
cp "$here"/data/metals/*.csv "$tmp/data/metals/"; cp "$here"/data/cie/*.csv "$tmp/data/cie/"
sed -i '3s/.*/400,abc,3/' "$tmp/data/metals/Cu.csv"
"$bin" metals --data-dir "$tmp/data" >/dev/null 2>"$tmp/err"; check "malformed metal table" 2 $?
grep -q "Cu.csv:3:5" "$tmp/err" || { echo "FAIL: message lacks Cu.csv:3:5: $(cat "$tmp/err")"; fail=1; }

# The bench (few evaluations: this is a test of the command, not a measurement).
"$bin" bench fresnel --evals 4096 --runs 1 --csv "$tmp/f.csv" --markdown "$tmp/f.md" --plot "$tmp/f.png" >"$tmp/bench.txt" 2>/dev/null
check "bench fresnel" 0 $?
for f in f.csv f.md f.png; do [ -s "$tmp/$f" ] || { echo "FAIL: $f not written"; fail=1; }; done
[ "$(grep -c '^error,' "$tmp/f.csv")" = $((16 * 7 * 3)) ] || { echo "FAIL: csv rows"; fail=1; }
grep -q "Targets:" "$tmp/bench.txt" || { echo "FAIL: no targets"; fail=1; }
[ "$(grep -cE '^  (PASS|FAIL) ' "$tmp/bench.txt")" = 7 ] || { echo "FAIL: 7 target lines"; fail=1; }
# An output that cannot be written: exit 4, nothing left behind.
"$bin" bench fresnel --evals 4096 --runs 1 --csv "$tmp/no/such/dir/f.csv" >/dev/null 2>&1; check "unwritable output" 4 $?
[ -z "$(ls "$tmp" | grep tmp-)" ] || { echo "FAIL: temp files left"; fail=1; }
"$bin" bench fresnel --samples 10 >/dev/null 2>&1; check "too few samples" 1 $?
"$bin" bench nothing >/dev/null 2>&1; check "unknown study" 1 $?
exit $fail
