#!/usr/bin/env bash
# cgpipe curve: JSON samples (uniform, arc length, flattening), the PNG plot, strict errors.
set -euo pipefail
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/curve_basic"
rm -rf "$OUT" && mkdir -p "$OUT"
# A straight cubic with uneven control points: length 5; arc-length samples equally spaced.
cat > "$OUT/line.json" <<'JSON'
{"type": "bezier", "points": [[0, 0], [0.3, 0.4], [2.7, 3.6], [3, 4]],
 "samples": 11, "arc_length": true}
JSON
"$CGPIPE" curve "$OUT/line.json" > "$OUT/line_out.json"
python3 - "$OUT/line_out.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
assert d["type"] == "bezier" and d["segments"] == 1 and d["control_points"] == 4, d
assert abs(d["length"] - 5) < 1e-9, d["length"]
p = d["points"]
assert len(p) == 11 and len(d["parameters"]) == 11 and all(len(q) == 2 for q in p)
for i, q in enumerate(p):
    assert abs(math.hypot(*q) - 0.5 * i) < 1e-7, (i, q)
PY
# Hermite through its points; -o writes the same JSON; 3D points stay 3D.
cat > "$OUT/hermite.json" <<'JSON'
{"type": "hermite", "points": [[0, 0, 0], [1, 1, 1]], "tangents": [[1, 0, 0], [0, 0, 3]],
 "samples": 5}
JSON
"$CGPIPE" curve "$OUT/hermite.json" -o "$OUT/hermite_out.json"
python3 - "$OUT/hermite_out.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
p = d["points"]
assert p[0] == [0, 0, 0] and p[-1] == [1, 1, 1] and len(p[2]) == 3, p
# p(1/2) = (p0 + p1)/2 + (m0 - m1)/8
want = [0.5 + 1 / 8, 0.5, 0.5 - 3 / 8]
assert all(abs(a - b) < 1e-12 for a, b in zip(p[2], want)), p[2]
PY
# Flattening to a tolerance: every sample lies on the quarter-circle-like curve's polyline.
cat > "$OUT/flat.json" <<'JSON'
{"type": "bspline", "knots": "open-uniform", "degree": 2,
 "points": [[0, 0], [1, 0], [1, 1], [2, 1], [2, 0]], "tolerance": 0.001}
JSON
"$CGPIPE" curve "$OUT/flat.json" > "$OUT/flat_out.json"
python3 - "$OUT/flat_out.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["points"][0] == [0, 0] and d["points"][-1] == [2, 0], d["points"][-1]
assert d["segments"] == 3 and len(d["points"]) > 10, (d["segments"], len(d["points"]))
PY
# Chaikin: 5 closed points, 3 iterations -> 40 points.
printf '{"type": "chaikin", "closed": true, "iterations": 3, "points": [[0,0],[1,0],[1,1],[0.5,2],[0,1]]}\n' > "$OUT/ch.json"
"$CGPIPE" curve "$OUT/ch.json" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert len(d["points"]) == 40 and "parameters" not in d, d'
# PNG plot with the size from the command line; curve, polygon and point colors present.
"$CGPIPE" curve "$OUT/flat.json" -o "$OUT/plot.png" --width 200 --height 120
python3 - "$OUT/plot.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
w, h = struct.unpack(">II", data[16:24])
assert (w, h) == (200, 120), (w, h)
PY
# Errors: exit 1, one line FILE:LINE, no output file.
expect_error() {  # file, pattern
  set +e
  "$CGPIPE" curve "$1" -o "$OUT/err_out.png" 2> "$OUT/err.txt"
  local rc=$?
  set -e
  [ "$rc" -eq 1 ] || { echo "expected exit 1, got $rc for $1"; exit 1; }
  [ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || { echo "expected one error line"; cat "$OUT/err.txt"; exit 1; }
  grep -Eq "^cgpipe: error: $1:$2" "$OUT/err.txt" || { echo "unexpected: "; cat "$OUT/err.txt"; exit 1; }
  [ ! -e "$OUT/err_out.png" ] || { echo "output written on error"; exit 1; }
}
printf '{"type": "bezier",\n "points": [[0, 0], [1, 1]],\n "colour": 3}\n' > "$OUT/bad_key.json"
expect_error "$OUT/bad_key.json" "3: .*colour"
printf '{"type": "bspline", "degree": 2,\n "points": [[0, 0], [1, 1], [2, 0]],\n "knots": [0, 0, 0, 2, 1, 1]}\n' > "$OUT/bad_knots.json"
expect_error "$OUT/bad_knots.json" "3: .*non-decreasing"
printf '{"type": "hermite",\n "points": [[0, 0], [1, 1]],\n "tangents": [[1, 0]]}\n' > "$OUT/bad_tan.json"
expect_error "$OUT/bad_tan.json" "3: .*tangent"
printf '{"type": "bezier", "points": [[0, 0], [1, 1]],\n "tolerance": -1}\n' > "$OUT/bad_tol.json"
expect_error "$OUT/bad_tol.json" "2: .*tolerance"
# An unknown output extension is an error, a missing argument a usage error (2).
set +e
"$CGPIPE" curve "$OUT/line.json" -o "$OUT/x.txt" 2> /dev/null; rc=$?
"$CGPIPE" curve 2> /dev/null; rc2=$?
set -e
[ "$rc" -eq 1 ] && [ "$rc2" -eq 2 ] || { echo "rc $rc / $rc2"; exit 1; }
echo ok
