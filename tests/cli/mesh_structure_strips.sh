#!/usr/bin/env bash
# cgpipe mesh strips: counts on the bunny, the JSON strips decode to its triangles.
set -u
CG="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/mesh_strips"
mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$CG" mesh strips "$CGPIPE_DATA_DIR/bunny.obj" -o "$OUT/bunny.json" > "$OUT/out.txt" || fail "exit"
grep -q "^triangles: 3674$" "$OUT/out.txt" || fail "triangle count: $(cat "$OUT/out.txt")"
ipt=$(sed -n 's/^indices per triangle: //p' "$OUT/out.txt")
awk -v x="$ipt" 'BEGIN { exit !(x > 1.0 && x < 1.9) }' || fail "indices per triangle $ipt"
# decode the JSON strips independently and compare with the OBJ's triangles
python3 - "$OUT/bunny.json" "$CGPIPE_DATA_DIR/bunny.obj" <<'PY' || fail "decoded strips differ"
import json, sys
d = json.load(open(sys.argv[1]))
got = []
for s in d["strips"]:
    for i in range(len(s) - 2):
        t = (s[i], s[i+1], s[i+2]) if i % 2 == 0 else (s[i+1], s[i], s[i+2])
        if len(set(t)) == 3:
            k = t.index(min(t)); got.append(t[k:] + t[:k])
want = []
for line in open(sys.argv[2]):
    if line.startswith("f "):
        v = [int(x.split("/")[0]) - 1 for x in line.split()[1:]]
        for j in range(1, len(v) - 1):
            t = (v[0], v[j], v[j+1]); k = t.index(min(t)); want.append(t[k:] + t[:k])
assert sorted(got) == sorted(want), (len(got), len(want))
assert d["triangles"] == len(want)
PY
"$CG" mesh strips "$CGPIPE_DATA_DIR/bunny.obj" --fans > "$OUT/fans.txt" || fail "fans exit"
grep -q "^fans: " "$OUT/fans.txt" || fail "fans output"
"$CG" mesh strips "$OUT/missing.obj" > /dev/null 2>&1
[ $? = 1 ] || fail "missing file should exit 1"
echo ok
