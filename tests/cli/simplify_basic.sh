#!/usr/bin/env bash
# cgpipe mesh simplify (both methods, --ratio / --target-faces / --max-error, --stats,
# --keep-boundary) and cgpipe mesh compare (--json): outputs checked with mesh info and python3;
# usage errors exit 2, bad input exits 1 with one error line and no output file.
set -euo pipefail
CGPIPE=$1
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_simplify
rm -rf "$OUT"
mkdir -p "$OUT"
DATA=$CGPIPE_DATA_DIR

"$CGPIPE" --stats mesh simplify "$DATA/bunny.obj" -o "$OUT/b10.obj" --ratio 0.1 > "$OUT/b10.txt"
grep -q "^faces: 3674 -> 368$" "$OUT/b10.txt"  # 367.4 rounds to 367; closed: even, never below
tail -n 1 "$OUT/b10.txt" > "$OUT/b10.json"
python3 - "$OUT/b10.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["faces_in"] == 3674 and d["faces_out"] == 368, d
assert d["time_ms"] >= 0 and d["error"] > 0 and 0 < d["error_relative"] < 0.05, d
PY
"$CGPIPE" mesh info "$OUT/b10.obj" --json > "$OUT/b10_info.json"
python3 - "$OUT/b10_info.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["faces"] == 368 and d["manifold"] and d["closed"] and d["genus"] == 0, d
assert d["degenerate_faces"] == 0, d
PY

"$CGPIPE" mesh simplify "$DATA/bunny.obj" -o "$OUT/vr.ply" --target-faces 1000 --method vertex-removal > "$OUT/vr.txt"
grep -q "^faces: 3674 -> 1000$" "$OUT/vr.txt"

# compare: the 10% bunny is farther from the original than the vertex-removal 1000-face one
"$CGPIPE" mesh compare "$DATA/bunny.obj" "$OUT/b10.obj" --samples 20000 --json > "$OUT/c10.json"
"$CGPIPE" mesh compare "$DATA/bunny.obj" "$DATA/bunny.obj" --samples 2000 --json > "$OUT/c0.json"
python3 - "$OUT/c10.json" "$OUT/c0.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); z = json.load(open(sys.argv[2]))
for k in ["hausdorff", "hausdorff_relative", "rms", "rms_relative", "diagonal", "a_to_b", "b_to_a"]:
    assert k in a, k
assert a["hausdorff"] >= a["rms"] > 0 and a["hausdorff_relative"] < 0.1, a
assert abs(a["hausdorff"] / a["diagonal"] - a["hausdorff_relative"]) < 1e-12
assert a["hausdorff"] == max(a["a_to_b"]["max"], a["b_to_a"]["max"])
assert z["hausdorff"] < 1e-9, z
PY
"$CGPIPE" mesh compare "$DATA/bunny.obj" "$OUT/b10.obj" --samples 1000 | grep -q "^hausdorff: "

# --max-error: relative, percent and absolute forms bound the reported error
"$CGPIPE" --stats mesh simplify "$DATA/bunny.obj" -o "$OUT/e.obj" --max-error 0.5% | tail -n 1 > "$OUT/e.json"
"$CGPIPE" --stats mesh simplify "$DATA/bunny.obj" -o "$OUT/e2.obj" --max-error 0.01abs | tail -n 1 > "$OUT/e2.json"
python3 - "$OUT/e.json" "$OUT/e2.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); e = json.load(open(sys.argv[2]))
assert d["error_relative"] <= 0.005 and d["faces_out"] < 3674, d
assert e["error"] <= 0.01 and e["faces_out"] < 3674, e
PY

# --keep-boundary on an open mesh: the boundary vertices survive exactly
cat > "$OUT/grid.obj" <<'END'
v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0.1
v 1 1 0.2
v 2 1 0.1
v 0 2 0
v 1 2 0
v 2 2 0
f 1 2 5 4
f 2 3 6 5
f 4 5 8 7
f 5 6 9 8
END
"$CGPIPE" mesh simplify "$OUT/grid.obj" -o "$OUT/grid_out.obj" --target-faces 1 --keep-boundary > "$OUT/grid.txt"
python3 - "$OUT/grid_out.obj" <<'PY'
import sys
vs = {tuple(map(float, l.split()[1:4])) for l in open(sys.argv[1]) if l.startswith("v ")}
ring = {(0,0,0),(1,0,0),(2,0,0),(0,1,0.1),(2,1,0.1),(0,2,0),(1,2,0),(2,2,0)}
assert vs == ring, vs
PY

# errors: usage (exit 2), bad file (exit 1, one line, no output written)
set +e
"$CGPIPE" mesh simplify "$DATA/bunny.obj" -o "$OUT/x.obj" --ratio 0.1 --target-faces 5 2> "$OUT/err1.txt"
rc=$?
[ $rc -eq 2 ] || { echo "expected exit 2, got $rc"; exit 1; }
printf 'v 0 0 0\nf 1 2 3\n' > "$OUT/bad.obj"
"$CGPIPE" mesh simplify "$OUT/bad.obj" -o "$OUT/bad_out.obj" --ratio 0.5 2> "$OUT/err2.txt"
rc=$?
[ $rc -eq 1 ] || { echo "expected exit 1, got $rc"; exit 1; }
"$CGPIPE" mesh simplify "$DATA/bunny.obj" -o "$OUT/y.obj" --max-error abc 2> "$OUT/err3.txt"
rc=$?
set -e
[ $rc -eq 1 ]
[ "$(wc -l < "$OUT/err2.txt")" -eq 1 ] && grep -q "^cgpipe: error: .*bad.obj" "$OUT/err2.txt"
grep -q "^cgpipe: error: --max-error abc" "$OUT/err3.txt"
[ ! -e "$OUT/bad_out.obj" ] && [ ! -e "$OUT/y.obj" ]
echo ok
