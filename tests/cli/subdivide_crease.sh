#!/usr/bin/env bash
# cgpipe mesh subdivide with sharp edges: --crease-angle 45 keeps the cube cage a cube (all 12
# edges sharp, corners fixed: the bbox stays [-1, 1]^3, where the smooth result shrinks), a
# --crease-angle above 90 tags nothing (same file as without), --crease V0,V1[,S] tags one edge,
# and a crease that is not an edge or a malformed one is an error naming it.
set -euo pipefail
CGPIPE=$1
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_subdivide_crease
rm -rf "$OUT"
mkdir -p "$OUT"
CAGE=examples/33-subdivision/cube.obj

"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/sharp.obj" --levels 3 --crease-angle 45 | grep -q "^faces: 6 -> 384$"
"$CGPIPE" mesh info "$OUT/sharp.obj" --json | python3 -c '
import json, sys
d = json.load(sys.stdin)
lo, hi = d["bbox"]["min"], d["bbox"]["max"]
assert all(abs(a + 1) < 1e-6 for a in lo) and all(abs(b - 1) < 1e-6 for b in hi), d["bbox"]
assert d["closed"] and d["manifold"] and d["genus"] == 0, d
'
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/smooth.obj" --levels 3
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/wide.obj" --levels 3 --crease-angle 100
cmp "$OUT/smooth.obj" "$OUT/wide.obj"

# One infinitely sharp edge and one of sharpness 0 (the same as none).
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/one.obj" --levels 2 --crease 0,1
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/zero.obj" --levels 2 --crease 0,1,0
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/plain.obj" --levels 2
cmp "$OUT/zero.obj" "$OUT/plain.obj"
! cmp -s "$OUT/one.obj" "$OUT/plain.obj"

set +e
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/bad.obj" --crease 0,7 2> "$OUT/bad_err.txt"
rc=$?
"$CGPIPE" mesh subdivide "$CAGE" -o "$OUT/bad2.obj" --crease 0,x 2> "$OUT/bad2_err.txt"
rc2=$?
set -e
[ $rc -eq 1 ] && [ $rc2 -ne 0 ]
grep -q "cube.obj: crease (0, 7) is not an edge of the mesh" "$OUT/bad_err.txt"
grep -q "expected V0,V1 or V0,V1,S" "$OUT/bad2_err.txt"
[ ! -e "$OUT/bad.obj" ]
echo ok
