#!/usr/bin/env bash
# cgpipe mesh convert: the bunny through every format (and both PLY/STL encodings) keeps its
# counts and geometry; a malformed input exits 1 with one line and writes no output file,
# and does not clobber an existing one.
set -euo pipefail
CGPIPE=$1
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_mesh_convert
rm -rf "$OUT"
mkdir -p "$OUT"
DATA=$CGPIPE_DATA_DIR

"$CGPIPE" mesh info "$DATA/bunny.obj" --json > "$OUT/ref.json"
for f in obj ply stl off gltf glb; do
  for b in "" --binary; do
    "$CGPIPE" mesh convert "$DATA/bunny.obj" "$OUT/bunny$b.$f" $b
    "$CGPIPE" mesh convert "$OUT/bunny$b.$f" "$OUT/back$b.$f.obj"
    "$CGPIPE" mesh info "$OUT/back$b.$f.obj" --json > "$OUT/back$b.$f.json"
    python3 - "$OUT/ref.json" "$OUT/back$b.$f.json" <<'PY'
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
for k in a:
    if isinstance(a[k], float):
        assert abs(a[k] - b[k]) <= 1e-9 * abs(a[k]), (k, a[k], b[k])
    else:
        assert a[k] == b[k], (sys.argv[2], k, a[k], b[k])
PY
  done
done
head -c 4 "$OUT/bunny--binary.ply" | grep -q ply
grep -q "format binary_little_endian" "$OUT/bunny--binary.ply"
grep -q "format ascii" "$OUT/bunny.ply"
[[ $(stat -c %s "$OUT/bunny--binary.stl") -eq $((84 + 50 * 3674)) ]]
head -c 5 "$OUT/bunny.stl" | grep -q solid
head -c 4 "$OUT/bunny.glb" | grep -q glTF

# Malformed input: exit 1, one line, no output file; an existing output is kept.
head -c 300 "$OUT/bunny--binary.stl" > "$OUT/trunc.stl"
for target in "$OUT/none.ply" "$OUT/bunny.off"; do
  before=$(md5sum < "$DATA/bunny.obj")
  [[ -f "$target" ]] && before=$(md5sum < "$target")
  set +e
  "$CGPIPE" mesh convert "$OUT/trunc.stl" "$target" 2> "$OUT/err.txt"
  rc=$?
  set -e
  [[ $rc -eq 1 ]] || { echo "expected exit 1, got $rc"; exit 1; }
  [[ $(wc -l < "$OUT/err.txt") -eq 1 ]] || { cat "$OUT/err.txt"; exit 1; }
  grep -q "^cgpipe: error: .*trunc.stl: STL: binary header claims 3674 triangles" "$OUT/err.txt" || { cat "$OUT/err.txt"; exit 1; }
  if [[ "$target" == *none.ply ]]; then [[ ! -e "$target" ]]; else [[ $(md5sum < "$target") == "$before" ]]; fi
done
ls "$OUT" | grep -q '\.tmp' && { echo "temporary file left"; exit 1; }
# Unknown output extension: exit 1 before reading.
set +e
"$CGPIPE" mesh convert "$DATA/bunny.obj" "$OUT/x.xyz" 2> "$OUT/err.txt"
rc=$?
set -e
[[ $rc -eq 1 ]] && grep -q "unknown mesh format" "$OUT/err.txt"
echo ok
