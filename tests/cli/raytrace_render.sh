#!/usr/bin/env bash
# cgpipe render --renderer raytrace: writes the image and AOVs, counts rays in --stats,
# prints one pixel's ray tree, is deterministic across thread counts, and refuses bad input
# with SPEC.md's one-line errors.
set -u
CGPIPE=${1:?usage: raytrace_render.sh PATH_TO_CGPIPE}
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_raytrace_render
rm -rf "$OUT" && mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }
SCENE=examples/40-raytrace/scene.json
[ -f "$SCENE" ] || fail "run from the repository root ($SCENE)"

# Image, depth AOV, stats: 40x30 pixels x 4 AA samples = 4800 primary rays.
"$CGPIPE" render "$SCENE" --width 40 --height 30 -o "$OUT/a.png" --aov depth="$OUT/d.pfm" --stats --threads 1 \
  > "$OUT/stats.json" 2> "$OUT/a.err" || fail "render: exit $? $(cat "$OUT/a.err")"
[ -s "$OUT/a.png" ] || fail "no PNG"
head -c 2 "$OUT/d.pfm" | grep -qx 'Pf' || fail "depth AOV is not a 1-channel PFM"
grep -q '"primary":4800' "$OUT/stats.json" || fail "primary rays: $(cat "$OUT/stats.json")"
grep -q '"refracted":[1-9]' "$OUT/stats.json" || fail "no refracted rays: $(cat "$OUT/stats.json")"
grep -q '"max_ray_depth":[1-6],' "$OUT/stats.json" || fail "max depth: $(cat "$OUT/stats.json")"

# Same image with 2 threads (exact).
"$CGPIPE" render "$SCENE" --width 40 --height 30 -o "$OUT/b.png" --threads 2 --ref "$OUT/a.png" --max-diff 0 \
  2> "$OUT/b.err" || fail "2 threads differ: $(cat "$OUT/b.err")"

# max_depth 0 via --set: no child rays at all.
"$CGPIPE" render "$SCENE" --width 20 --height 10 -o "$OUT/c.png" --set render.max_depth=0 --stats > "$OUT/c.json" \
  || fail "max_depth 0"
grep -q '"reflected":0,"refracted":0' "$OUT/c.json" || fail "max_depth 0 traced children: $(cat "$OUT/c.json")"

# The ray tree of the glass sphere's center pixel: primary hit, refracted child.
"$CGPIPE" render "$SCENE" --width 64 --height 48 -o "$OUT/t.png" --trace-pixel 34,17 > "$OUT/tree.json" \
  || fail "trace-pixel: exit $?"
grep -q '"kind": "primary"' "$OUT/tree.json" || fail "tree has no primary ray"
grep -q '"kind": "refracted"' "$OUT/tree.json" || fail "tree through the glass has no refracted ray: $(head -40 "$OUT/tree.json")"

# Errors: a pixel outside the image, a raster-only AOV; exit 1, one line, no output file.
"$CGPIPE" render "$SCENE" --width 8 --height 8 -o "$OUT/e.png" --trace-pixel 8,0 > /dev/null 2> "$OUT/e.err"; rc=$?
[ $rc -eq 1 ] || fail "bad trace pixel: exit $rc"
[ "$(wc -l < "$OUT/e.err")" -eq 1 ] && grep -q '^cgpipe: error: .*trace-pixel' "$OUT/e.err" || fail "bad pixel message: $(cat "$OUT/e.err")"
[ -e "$OUT/e.png" ] && fail "output written despite the error"
"$CGPIPE" render "$SCENE" --width 8 --height 8 --aov overdraw="$OUT/o.pfm" 2> "$OUT/o.err"; rc=$?
[ $rc -eq 1 ] || fail "overdraw with raytrace: exit $rc"
grep -q '^cgpipe: error: .*raster only' "$OUT/o.err" || fail "overdraw message: $(cat "$OUT/o.err")"
echo "raytrace_render: ok"
