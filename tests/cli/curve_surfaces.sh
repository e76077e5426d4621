#!/usr/bin/env bash
# cgpipe curve on surfaces: the teapot .bpt welds into a mesh whose boundary is exactly its
# 16 unshared patch borders; a sweep JSON gives a closed mesh; errors name file and line.
set -euo pipefail
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/curve_surfaces"
rm -rf "$OUT" && mkdir -p "$OUT"
"$CGPIPE" curve "$CGPIPE_DATA_DIR/teapot.bpt" -o "$OUT/teapot.obj" --tessellation 5 > "$OUT/teapot.json"
python3 - "$OUT/teapot.json" "$OUT/teapot.obj" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["patches"] == 32 and d["boundary_edges"] == 16 * 5 and d["boundary_loops"] == 6, d
faces = sum(1 for l in open(sys.argv[2]) if l.startswith("f "))
assert faces == d["triangles"], (faces, d)
PY
"$CGPIPE" mesh info "$OUT/teapot.obj" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["boundary_edges"] == 80 and d["edge_manifold"], d'
cat > "$OUT/sweep.json" <<'JSON'
{"sweep": {"section": [[0.2, 0], [0, 0.2], [-0.2, 0], [0, -0.2]],
           "spine": {"bspline": [[0, 0, 0], [1, 1, 0], [2, 0, 0], [3, 1, 0]]},
           "samples": 20, "twist": 45}}
JSON
"$CGPIPE" curve "$OUT/sweep.json" -o "$OUT/sweep.ply" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["closed"] and d["vertices"] == 80 and d["triangles"] == 19*8 + 4, d'
# Errors: a bad .bpt names its line; a bad sweep key too; nothing is written.
printf '1\n3 3\n0 0 0\n' > "$OUT/short.bpt"
printf '{"sweep": {"section": [[0, 0], [1, 0], [0, 1]],\n "spine": {"polyline": [[0, 0, 0], [0, 0, 1]]},\n "twirl": 3}}\n' > "$OUT/bad_sweep.json"
for f in short.bpt:3 bad_sweep.json:3; do
  set +e
  "$CGPIPE" curve "$OUT/${f%%:*}" -o "$OUT/bad.obj" 2> "$OUT/err.txt"; rc=$?
  set -e
  [ "$rc" -eq 1 ] || { echo "expected exit 1 for $f, got $rc"; exit 1; }
  grep -q "^cgpipe: error: $OUT/${f%%:*}:${f##*:}: " "$OUT/err.txt" || { cat "$OUT/err.txt"; exit 1; }
  [ ! -e "$OUT/bad.obj" ] || { echo "output written on error"; exit 1; }
done
echo ok
