#!/usr/bin/env bash
# cgpipe mesh subdivide: all three schemes on the cube cage (counts, closed, manifold, genus via
# mesh info), --stats, levels 0, and the error exits (Loop on quads names the face, usage errors
# exit 2, a non-manifold input exits 1 with one error line, an oversized result is refused).
set -euo pipefail
CGPIPE=$1
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_subdivide
rm -rf "$OUT"
mkdir -p "$OUT"
CAGE=examples/33-subdivision/cube.obj

"$CGPIPE" --stats mesh subdivide "$CAGE" -o "$OUT/cc2.obj" --scheme catmull-clark --levels 2 > "$OUT/cc2.txt"
grep -q "^faces: 6 -> 96$" "$OUT/cc2.txt"
grep -q "^vertices: 8 -> 98$" "$OUT/cc2.txt"
tail -n 1 "$OUT/cc2.txt" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["faces_out"]==96 and d["vertices_out"]==98 and d["time_ms"]>=0, d'
"$CGPIPE" mesh info "$OUT/cc2.obj" --json | python3 -c '
import json, sys
d = json.load(sys.stdin)
assert d["faces"] == 96 and d["manifold"] and d["closed"] and d["genus"] == 0, d
# The cube (-1..1)^3 shrinks inside itself under Catmull-Clark but keeps its symmetry.
lo, hi = d["bbox"]["min"], d["bbox"]["max"]
assert all(abs(a + b) < 1e-5 for a, b in zip(lo, hi)), d["bbox"]
assert all(0.5 < b < 1 for b in hi), d["bbox"]
'

# Loop needs triangles: the error names the face; after triangulating it works.
set +e
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/bad.obj" --scheme loop 2> "$OUT/loop_err.txt"
rc=$?
set -e
[ $rc -eq 1 ]
grep -q "face 0 has 4 vertices" "$OUT/loop_err.txt"
[ "$(wc -l < "$OUT/loop_err.txt")" -eq 1 ]
[ ! -e "$OUT/bad.obj" ]

"$CGPIPE" mesh subdivide "$OUT/cc2.obj" -o "$OUT/same.obj" --levels 0 | grep -q "^faces: 96 -> 96$"

python3 - "$OUT/tri.obj" <<'PY'
import sys
# The cube cage triangulated: 12 triangles.
v = [(x, y, z) for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]
q = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]
with open(sys.argv[1], "w") as f:
    for p in v: f.write("v %g %g %g\n" % p)
    for a, b, c, d in q: f.write("f %d %d %d\nf %d %d %d\n" % (a, b, c, a, c, d))
PY
for s in loop butterfly; do
  "$CGPIPE" mesh subdivide "$OUT/tri.obj" -o "$OUT/$s.ply" --scheme $s --levels 3 | grep -q "^faces: 12 -> 768$"
  "$CGPIPE" mesh info "$OUT/$s.ply" --json | python3 -c '
import json, sys
d = json.load(sys.stdin)
assert d["faces"] == 768 and d["vertices"] == 386 and d["closed"] and d["manifold"] and d["genus"] == 0, d
'
done
# Non-manifold input (three triangles on one edge): exit 1, one line naming the edge.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n' > "$OUT/fin.obj"
set +e
"$CGPIPE" mesh subdivide "$OUT/fin.obj" -o "$OUT/fin_out.obj" --scheme loop 2> "$OUT/fin_err.txt"
rc=$?
set -e
[ $rc -eq 1 ]
grep -q "^cgpipe: error: .*fin.obj: non-manifold edge (0, 1): shared by 3 faces" "$OUT/fin_err.txt"

# Too many faces: refused before any allocation.
set +e
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/huge.obj" --levels 14 2> "$OUT/huge_err.txt"
rc=$?
set -e
[ $rc -eq 1 ]
grep -q "the limit is 50000000" "$OUT/huge_err.txt"

# Usage errors exit 2.
set +e
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/x.obj" --scheme sqrt3 2> /dev/null
rc=$?
set -e
[ $rc -eq 2 ]
echo ok
