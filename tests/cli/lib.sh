# lib.sh: what the cli_*.sh tests share, sourced after `set -u`: $here (the
# repository root), $tmp (a fresh directory, removed on exit), $fail (0 until
# a check fails; the script ends with `exit $fail`) and check.
here=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { # check "what" expected_rc actual_rc
    if [ "$2" != "$3" ]; then echo "FAIL: $1: exit $3, expected $2"; fail=1; else echo "ok: $1"; fi
}
