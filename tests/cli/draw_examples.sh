#!/usr/bin/env bash
# Every bundled example drawing renders, and a huge line and circle finish at once.
set -u
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/draw_examples"
mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }
n=0
for f in examples/0*/drawing*.json; do
  name=$(echo "$f" | tr '/' '_')
  "$CGPIPE" draw "$f" -o "$OUT/$name.png" || fail "$f did not render"
  [ -s "$OUT/$name.png" ] || fail "$f: no PNG"
  n=$((n + 1))
done
[ $n -ge 6 ] || fail "expected at least 6 example drawings, found $n"
printf '{"width": 64, "height": 64, "shapes": [{"line": [[-1e15, -1e15], [1e15, 1e15]]}, {"circle": {"center": [0, -999999999968], "radius": 1e12}}]}\n' > "$OUT/huge.json"
timeout 10 "$CGPIPE" draw "$OUT/huge.json" -o "$OUT/huge.png" || fail "huge line/circle failed or hung"
echo "draw_examples: ok ($n drawings)"
