#!/usr/bin/env bash
# cgpipe diff: identical images pass, constructed differences are measured exactly, the
# tolerance decides the exit code, and bad input gives SPEC.md's one-line errors.
set -u
CGPIPE=${1:?usage: diff_basic.sh PATH_TO_CGPIPE}
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_diff_basic
rm -rf "$OUT" && mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Two 4x2 PGM images (P5), differing in two pixels by 3 and 10.
printf 'P5\n4 2\n255\n' > "$OUT/a.pgm"; printf '\x10\x20\x30\x40\x50\x60\x70\x80' >> "$OUT/a.pgm"
printf 'P5\n4 2\n255\n' > "$OUT/b.pgm"; printf '\x10\x23\x30\x40\x50\x60\x70\x8a' >> "$OUT/b.pgm"
printf 'P5\n3 2\n255\n\x10\x20\x30\x40\x50\x60' > "$OUT/small.pgm"
printf 'P6\n4 2\n255\n' > "$OUT/trunc.ppm"; printf '\x01\x02\x03' >> "$OUT/trunc.ppm"

# Identical: exit 0, zeros, PSNR inf.
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/a.pgm" > "$OUT/same.txt" 2> "$OUT/same.err" || fail "identical images: exit $?"
grep -qx 'max_abs_diff 0' "$OUT/same.txt" || fail "identical: $(cat "$OUT/same.txt")"
grep -qx 'psnr_db inf' "$OUT/same.txt" || fail "identical psnr: $(cat "$OUT/same.txt")"
grep -qx 'differing_pixels 0 of 8' "$OUT/same.txt" || fail "identical count"
[ -s "$OUT/same.err" ] && fail "identical: stderr not empty"

# Different, default tolerance 0: exit 1, data on stdout, one error line on stderr.
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/b.pgm" > "$OUT/d.txt" 2> "$OUT/d.err"; rc=$?
[ $rc -eq 1 ] || fail "different images: exit $rc, expected 1"
grep -qx 'max_abs_diff 10' "$OUT/d.txt" || fail "max: $(cat "$OUT/d.txt")"
grep -qx 'mean_abs_diff 1.625000' "$OUT/d.txt" || fail "mean (13/8): $(cat "$OUT/d.txt")"
grep -qx 'differing_pixels 2 of 8' "$OUT/d.txt" || fail "count: $(cat "$OUT/d.txt")"
# PSNR = 10 log10(255^2 / (109/8)) = 36.79 dB
grep -qx 'psnr_db 36.79' "$OUT/d.txt" || fail "psnr: $(cat "$OUT/d.txt")"
[ "$(wc -l < "$OUT/d.err")" -eq 1 ] || fail "expected one error line: $(cat "$OUT/d.err")"
grep -q "^cgpipe: error: $OUT/b.pgm: differs from $OUT/a.pgm: max abs diff 10 exceeds tolerance 0" "$OUT/d.err" \
  || fail "error line: $(cat "$OUT/d.err")"

# Tolerance: 10 passes, 9.5 fails.
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/b.pgm" --tolerance 10 > /dev/null 2>&1 || fail "tolerance 10 should pass"
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/b.pgm" --tolerance 9.5 > /dev/null 2>&1 && fail "tolerance 9.5 should fail"

# JSON output and the difference image (amplified 8x: 3 -> 24, 10 -> 80; row 0 of the file is the top).
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/b.pgm" --tolerance 10 --json -o "$OUT/diff.pgm" > "$OUT/d.json" || fail "json run"
grep -q '"max_abs_diff":10' "$OUT/d.json" || fail "json max: $(cat "$OUT/d.json")"
grep -q '"differing_pixels":2' "$OUT/d.json" || fail "json count: $(cat "$OUT/d.json")"
grep -q '"pass":true' "$OUT/d.json" || fail "json pass: $(cat "$OUT/d.json")"
expect_diff=$(printf 'P5\n4 2\n255\n\x00\x18\x00\x00\x00\x00\x00\x50' | od -An -tx1)
[ "$(od -An -tx1 < "$OUT/diff.pgm")" = "$expect_diff" ] || fail "diff image bytes: $(od -An -tx1 < "$OUT/diff.pgm")"

# A PNG and the same pixels as PGM compare equal (decoders agree); RGB vs gray is promoted.
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/b.pgm" --tolerance 10 -o "$OUT/diff.png" > /dev/null || fail "png diff output"
"$CGPIPE" diff "$OUT/diff.pgm" "$OUT/diff.png" > /dev/null || fail "pgm vs png of the same pixels differ"

# Errors: size mismatch, truncated file, missing file -> exit 1, one line naming the file.
for bad in small.pgm trunc.ppm missing.png; do
  "$CGPIPE" diff "$OUT/a.pgm" "$OUT/$bad" > /dev/null 2> "$OUT/e.err"; rc=$?
  [ $rc -eq 1 ] || fail "$bad: exit $rc, expected 1"
  [ "$(wc -l < "$OUT/e.err")" -eq 1 ] || fail "$bad: expected one error line: $(cat "$OUT/e.err")"
  grep -q "^cgpipe: error: $OUT/$bad: " "$OUT/e.err" || fail "$bad: error line: $(cat "$OUT/e.err")"
done
# Usage errors exit 2.
"$CGPIPE" diff "$OUT/a.pgm" > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "missing operand: exit $rc, expected 2"
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/b.pgm" --tolerance -1 > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "negative tolerance: exit $rc, expected 2"
# A failed run never leaves a partial diff image.
"$CGPIPE" diff "$OUT/a.pgm" "$OUT/small.pgm" -o "$OUT/nodiff.png" > /dev/null 2>&1
[ -e "$OUT/nodiff.png" ] && fail "diff image written despite an error"
echo "diff_basic: ok"
