#!/usr/bin/env bash
# cgpipe mesh info --json on the bunny and on a cube (values checked in python3), text mode,
# and a malformed mesh: one-line error with file and line, exit 1.
set -euo pipefail
CGPIPE=$1
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_mesh_info
mkdir -p "$OUT"
DATA=$CGPIPE_DATA_DIR

"$CGPIPE" mesh info "$DATA/bunny.obj" --json > "$OUT/bunny.json"
python3 - "$OUT/bunny.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
keys = ["vertices", "faces", "edges", "boundary_edges", "boundary_loops", "components",
        "euler_characteristic", "genus", "edge_manifold", "vertex_manifold", "manifold",
        "oriented", "closed", "degenerate_faces", "bbox", "area", "volume"]
assert sorted(d) == sorted(keys), sorted(d)
assert d["vertices"] == 1839 and d["faces"] == 3674, d
assert d["edges"] == 3674 * 3 // 2, d                       # closed triangle mesh: E = 3F/2
assert d["euler_characteristic"] == 1839 - d["edges"] + 3674 == 2
assert d["genus"] == 0 and d["closed"] and d["manifold"] and d["oriented"], d
assert d["boundary_edges"] == 0 and d["boundary_loops"] == 0 and d["components"] == 1
assert d["volume"] is not None and d["volume"] > 0
lo, hi = d["bbox"]["min"], d["bbox"]["max"]
assert all(l < h for l, h in zip(lo, hi))
PY
# bbox against the OBJ's own vertex lines
python3 - "$OUT/bunny.json" "$DATA/bunny.obj" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
vs = [list(map(float, l.split()[1:4])) for l in open(sys.argv[2]) if l.startswith("v ")]
for k in range(3):
    assert abs(min(v[k] for v in vs) - d["bbox"]["min"][k]) < 1e-6
    assert abs(max(v[k] for v in vs) - d["bbox"]["max"][k]) < 1e-6
PY

# A 2x3x4 box as OFF quads: area 52, volume 24.
cat > "$OUT/box.off" <<'END_OFF'
OFF
8 6 12
0 0 0
2 0 0
0 3 0
2 3 0
0 0 4
2 0 4
0 3 4
2 3 4
4 0 2 3 1
4 4 5 7 6
4 0 1 5 4
4 2 6 7 3
4 0 4 6 2
4 1 3 7 5
END_OFF
"$CGPIPE" mesh info "$OUT/box.off" --json > "$OUT/box.json"
python3 - "$OUT/box.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["vertices"] == 8 and d["faces"] == 6 and d["edges"] == 12, d
assert d["euler_characteristic"] == 2 and d["genus"] == 0 and d["closed"], d
assert abs(d["area"] - 52) < 1e-9 and abs(d["volume"] - 24) < 1e-9, d
assert d["bbox"] == {"min": [0, 0, 0], "max": [2, 3, 4]}, d
PY
# Open box (one face removed): boundary, no volume.
sed -e 's/^8 6 12/8 5 12/' -e '/^4 1 3 7 5/d' "$OUT/box.off" > "$OUT/open.off"
"$CGPIPE" mesh info "$OUT/open.off" --json > "$OUT/open.json"
python3 -c "
import json; d = json.load(open('$OUT/open.json'))
assert d['boundary_edges'] == 4 and d['boundary_loops'] == 1 and not d['closed'] and d['volume'] is None, d
assert d['genus'] == 0 and d['euler_characteristic'] == 1, d"

"$CGPIPE" mesh info "$OUT/box.off" | grep -q "genus *0"

# Malformed: out-of-range index on line 5.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n' > "$OUT/bad.obj"
set +e
"$CGPIPE" mesh info "$OUT/bad.obj" > "$OUT/bad.out" 2> "$OUT/bad.err"
rc=$?
set -e
[[ $rc -eq 1 ]] || { echo "expected exit 1, got $rc"; exit 1; }
[[ $(wc -l < "$OUT/bad.err") -eq 1 ]] || { echo "expected one error line"; cat "$OUT/bad.err"; exit 1; }
grep -q "^cgpipe: error: .*bad.obj:5: .*out of range" "$OUT/bad.err" || { cat "$OUT/bad.err"; exit 1; }
[[ ! -s "$OUT/bad.out" ]]
# Usage errors exit 2: mesh requires a subcommand.
set +e
"$CGPIPE" mesh > /dev/null 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "mesh without subcommand: exit $rc"; exit 1; }
echo ok
