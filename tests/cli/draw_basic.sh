#!/usr/bin/env bash
# cgpipe draw: an example renders to a PNG; malformed drawings fail with one error line
# naming FILE:LINE, exit 1, and leave no output file.
set -u
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/draw_basic"
mkdir -p "$OUT"
rm -f "$OUT"/*.png
fail() { echo "FAIL: $*" >&2; exit 1; }

"$CGPIPE" draw examples/01-lines/drawing.json -o "$OUT/lines.png" || fail "example did not render"
[ -s "$OUT/lines.png" ] || fail "no PNG written"
head -c 8 "$OUT/lines.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "output is not a PNG"

# Unknown key: named, with its line.
printf '{"width": 20, "height": 10,\n "shapes": [\n  {"line": [[0,0],[5,5]], "colour": [1,0,0]}\n ]}\n' > "$OUT/bad_key.json"
"$CGPIPE" draw "$OUT/bad_key.json" -o "$OUT/bad_key.png" 2> "$OUT/err.txt"
rc=$?
[ $rc -eq 1 ] || fail "unknown key: exit $rc, want 1"
[ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || fail "unknown key: want one stderr line, got: $(cat "$OUT/err.txt")"
grep -q "^cgpipe: error: $OUT/bad_key.json:3: .*colour" "$OUT/err.txt" || fail "unknown key message: $(cat "$OUT/err.txt")"
[ ! -e "$OUT/bad_key.png" ] || fail "output left behind after an error"

# Malformed JSON.
printf '{"width": 20,\n "height": 10,\n "shapes": [ {"line": [[0,0],[5,5]]} \n' > "$OUT/bad_json.json"
"$CGPIPE" draw "$OUT/bad_json.json" -o "$OUT/bad_json.png" 2> "$OUT/err.txt"
[ $? -eq 1 ] || fail "malformed JSON: exit code"
[ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || fail "malformed JSON: one line"
grep -q "^cgpipe: error: $OUT/bad_json.json:[0-9]*: " "$OUT/err.txt" || fail "malformed JSON message: $(cat "$OUT/err.txt")"
[ ! -e "$OUT/bad_json.png" ] || fail "output left behind"

# Absurd size, bad enum, bad subsamples: exit 1, one line with the file.
for body in '{"width": 100000000, "height": 100000000}' \
            '{"width": 10, "height": 10, "shapes": [{"line": [[0,0],[1,1]], "algorithm": "xiaolin"}]}' \
            '{"width": 10, "height": 10, "antialias": {"method": "box", "subsamples": 5}}'; do
  echo "$body" > "$OUT/bad.json"
  "$CGPIPE" draw "$OUT/bad.json" -o "$OUT/bad.png" 2> "$OUT/err.txt"
  [ $? -eq 1 ] || fail "bad drawing accepted: $body"
  [ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || fail "want one line for: $body"
  grep -q "^cgpipe: error: $OUT/bad.json:1: " "$OUT/err.txt" || fail "message for $body: $(cat "$OUT/err.txt")"
  [ ! -e "$OUT/bad.png" ] || fail "output left behind for $body"
done

# An existing output is not clobbered by a failed run.
echo keep > "$OUT/keep.png"
"$CGPIPE" draw "$OUT/bad.json" -o "$OUT/keep.png" 2>/dev/null
[ "$(cat "$OUT/keep.png")" = keep ] || fail "failed run clobbered the output"

# Missing argument: usage error, exit 2.
"$CGPIPE" draw 2>/dev/null
[ $? -eq 2 ] || fail "usage error should exit 2"
echo "draw_basic: ok"
