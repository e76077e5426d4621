#!/usr/bin/env bash
# cgpipe clip on polygon files: Sutherland-Hodgman results checked by value, a non-convex
# clip refused with one line naming the file and the word "convex" (SPEC.md section 5).
set -euo pipefail
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/clip_polygons"
rm -rf "$OUT" && mkdir -p "$OUT"
# A U whose arms the clip cuts: two polygons of area 15 each, CCW, closing point not repeated.
cat > "$OUT/u.json" <<'JSON'
{"algorithm": "sutherland-hodgman", "operation": "intersection",
 "subject": [[[[0, 0], [10, 0], [10, 10], [7, 10], [7, 3], [3, 3], [3, 10], [0, 10], [0, 0]]]],
 "clip": [[[[-1, 5], [11, 5], [11, 12], [-1, 12]]]]}
JSON
"$CGPIPE" clip "$OUT/u.json" -o "$OUT/u_out.json"
python3 - "$OUT/u_out.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
polys = d["result"]
def area(r):
    return 0.5 * sum(r[i-1][0] * r[i][1] - r[i][0] * r[i-1][1] for i in range(len(r)))
assert len(polys) == 2, polys
for p in polys:
    assert len(p) == 1 and len(p[0]) == 4, p
    assert p[0][0] != p[0][-1]
    assert area(p[0]) == 15, p
assert sorted(min(x for x, _ in p[0]) for p in polys) == [0, 7], polys
PY
# Difference with a hole: square minus an inner square = one polygon with a CW hole.
cat > "$OUT/diff.json" <<'JSON'
{"algorithm": "sutherland-hodgman", "operation": "difference",
 "subject": [[[[0, 0], [10, 0], [10, 10], [0, 10]]]], "clip": [[[[2, 2], [5, 2], [5, 5], [2, 5]]]]}
JSON
"$CGPIPE" clip "$OUT/diff.json" > "$OUT/diff_out.json"
python3 - "$OUT/diff_out.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
def area(r):
    return 0.5 * sum(r[i-1][0] * r[i][1] - r[i][0] * r[i-1][1] for i in range(len(r)))
(p,) = d["result"]
assert len(p) == 2 and area(p[0]) == 100 and area(p[1]) == -9, p
PY
# Non-convex clip: exit 1, one line naming the file and "convex", no output file.
cat > "$OUT/concave.json" <<'JSON'
{"algorithm": "sutherland-hodgman", "operation": "intersection",
 "subject": [[[[0, 0], [10, 0], [10, 10], [0, 10]]]],
 "clip": [[[[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]]]]}
JSON
set +e
"$CGPIPE" clip "$OUT/concave.json" -o "$OUT/concave_out.json" 2> "$OUT/err.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "expected exit 1, got $rc"; exit 1; }
[ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || { echo "expected one error line"; cat "$OUT/err.txt"; exit 1; }
grep -q "^cgpipe: error: $OUT/concave.json:3: .*convex" "$OUT/err.txt" || { cat "$OUT/err.txt"; exit 1; }
[ ! -e "$OUT/concave_out.json" ] || { echo "output written on error"; exit 1; }
# An unknown key names its line.
printf '{"algorithm": "sutherland-hodgman",\n "subject": [], "clip": [[[[0,0],[1,0],[0,1]]]],\n "extra": 1}\n' > "$OUT/unknown.json"
set +e
"$CGPIPE" clip "$OUT/unknown.json" 2> "$OUT/err2.txt" > /dev/null
rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "^cgpipe: error: $OUT/unknown.json:3: .*extra" "$OUT/err2.txt" || { cat "$OUT/err2.txt"; exit 1; }
echo ok
