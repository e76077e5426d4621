#!/usr/bin/env bash
# cgpipe clip on a line file: stdout and -o give the clipped segments (SPEC.md section 5).
set -euo pipefail
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/clip_lines"
rm -rf "$OUT" && mkdir -p "$OUT"
cat > "$OUT/lines.json" <<'JSON'
{"algorithm": "cohen-sutherland", "window": [0, 0, 10, 10],
 "lines": [[[-5, 5], [15, 5]], [[20, 20], [30, 30]], [[12, 12], [-2, -2]], [[-1, 9], [1, 11]]]}
JSON
check() {
  python3 - "$1" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
want = [[[0, 5], [10, 5]], None, [[10, 10], [0, 0]], [[0, 10], [0, 10]]]
assert d == {"lines": want}, d
PY
}
"$CGPIPE" clip "$OUT/lines.json" > "$OUT/stdout.json"
check "$OUT/stdout.json"
"$CGPIPE" clip "$OUT/lines.json" -o "$OUT/out.json"
check "$OUT/out.json"
# Liang-Barsky gives the same.
sed 's/cohen-sutherland/liang-barsky/' "$OUT/lines.json" > "$OUT/lb.json"
"$CGPIPE" clip "$OUT/lb.json" > "$OUT/lb_out.json"
check "$OUT/lb_out.json"
# Malformed JSON: exit 1, one line FILE:LINE.
printf '{"algorithm": "liang-barsky",\n "window": [0, 0, 1, 1],\n "lines": [[[0, 0], [1, 1]],\n}\n' > "$OUT/bad.json"
set +e
"$CGPIPE" clip "$OUT/bad.json" -o "$OUT/bad_out.json" 2> "$OUT/err.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "expected exit 1, got $rc"; exit 1; }
[ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || { echo "expected one error line"; cat "$OUT/err.txt"; exit 1; }
grep -Eq "^cgpipe: error: $OUT/bad.json:[0-9]+: " "$OUT/err.txt" || { cat "$OUT/err.txt"; exit 1; }
[ ! -e "$OUT/bad_out.json" ] || { echo "output written on error"; exit 1; }
echo ok
