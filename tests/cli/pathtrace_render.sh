#!/usr/bin/env bash
# cgpipe render --renderer pathtrace: the Cornell box example renders to PNG and to linear
# HDR PFM, traces spp camera rays per pixel (--stats), is the same image for 1 and 2
# threads, runs the Whitted example scene too, and refuses what it cannot do with SPEC.md's
# one-line errors.
set -u
CGPIPE=${1:?usage: pathtrace_render.sh PATH_TO_CGPIPE}
OUT=${CGPIPE_TEST_OUT:-/tmp}/cli_pathtrace_render
rm -rf "$OUT" && mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }
SCENE=examples/41-cornell-box/scene.json
[ -f "$SCENE" ] || fail "run from the repository root ($SCENE)"

# PNG + depth AOV + stats: 32x32 pixels x 4 spp = 4096 camera rays, NEE shadow rays, bounces.
"$CGPIPE" render "$SCENE" --width 32 --height 32 --set render.spp=4 -o "$OUT/a.png" --aov depth="$OUT/d.pfm" \
  --stats --threads 1 > "$OUT/stats.json" 2> "$OUT/a.err" || fail "render: exit $? $(cat "$OUT/a.err")"
[ -s "$OUT/a.png" ] || fail "no PNG"
head -c 2 "$OUT/d.pfm" | grep -qx 'Pf' || fail "depth AOV is not a 1-channel PFM"
grep -q '"primary":4096' "$OUT/stats.json" || fail "camera rays: $(cat "$OUT/stats.json")"
grep -q '"shadow":[1-9]' "$OUT/stats.json" || fail "no NEE rays: $(cat "$OUT/stats.json")"
grep -q '"reflected":[1-9]' "$OUT/stats.json" || fail "no bounces: $(cat "$OUT/stats.json")"

# Same image with 2 threads (exact).
"$CGPIPE" render "$SCENE" --width 32 --height 32 --set render.spp=4 -o "$OUT/b.png" --threads 2 \
  --ref "$OUT/a.png" --max-diff 0 2> "$OUT/b.err" || fail "2 threads differ: $(cat "$OUT/b.err")"

# -o OUT.pfm: the linear radiance (3 channels); the light's pixels exceed 1 (HDR, not clamped).
"$CGPIPE" render "$SCENE" --width 32 --height 32 --set render.spp=1 -o "$OUT/hdr.pfm" 2> "$OUT/h.err" \
  || fail "pfm output: $(cat "$OUT/h.err")"
head -c 2 "$OUT/hdr.pfm" | grep -qx 'PF' || fail "-o .pfm is not a 3-channel PFM"
python3 - "$OUT/hdr.pfm" <<'PY' || fail "PFM holds no radiance above 1"
import struct, sys
data = open(sys.argv[1], 'rb').read()
parts = data.split(b'\n', 3)
w, h = map(int, parts[1].split()); scale = float(parts[2])
end = '<' if scale < 0 else '>'
vals = struct.unpack(end + 'f' * (w * h * 3), parts[3][:w * h * 12])
sys.exit(0 if max(vals) > 1.5 else 1)
PY

# --passes 4 (progressive, -o rewritten after each pass): 4 + 4 + 4 + 4 samples; --passes 1 is the plain render.
"$CGPIPE" render "$SCENE" --width 32 --height 32 --set render.spp=16 --passes 4 -o "$OUT/p.png" --stats \
  > "$OUT/p.json" 2> "$OUT/p.err" || fail "passes: $(cat "$OUT/p.err")"
grep -q '"primary":16384' "$OUT/p.json" || fail "passes camera rays: $(cat "$OUT/p.json")"
"$CGPIPE" render "$SCENE" --width 32 --height 32 --set render.spp=4 --passes 1 -o "$OUT/p1.png" \
  --ref "$OUT/a.png" --max-diff 0 2> "$OUT/p1.err" || fail "--passes 1 differs: $(cat "$OUT/p1.err")"
"$CGPIPE" render "$SCENE" --width 8 --height 8 --set render.spp=2 --passes 3 -o "$OUT/p3.png" 2> "$OUT/p3.err"; rc=$?
[ $rc -eq 1 ] && grep -q '^cgpipe: error: .*passes' "$OUT/p3.err" || fail "passes > spp: exit $rc $(cat "$OUT/p3.err")"
"$CGPIPE" render examples/40-raytrace/scene.json --width 8 --height 8 --passes 2 -o "$OUT/p4.png" 2> "$OUT/p4.err"; rc=$?
[ $rc -eq 1 ] && grep -q '^cgpipe: error: .*passes' "$OUT/p4.err" || fail "passes with raytrace: exit $rc $(cat "$OUT/p4.err")"

# --renderer pathtrace on the Whitted example (planes, tori, cylinders, glass, point and spot lights).
"$CGPIPE" render examples/40-raytrace/scene.json --renderer pathtrace --width 24 --height 18 --set render.spp=2 \
  -o "$OUT/w.png" --stats > "$OUT/w.json" 2> "$OUT/w.err" || fail "Whitted scene: $(cat "$OUT/w.err")"
grep -q '"primary":864' "$OUT/w.json" || fail "Whitted scene camera rays: $(cat "$OUT/w.json")"
grep -q '"refracted":[1-9]' "$OUT/w.json" || fail "no refraction through the glass: $(cat "$OUT/w.json")"

# Errors: --trace-pixel (Whitted only), a raster-only AOV; exit 1, one line, no output file.
"$CGPIPE" render "$SCENE" --width 8 --height 8 -o "$OUT/e.png" --trace-pixel 1,1 > /dev/null 2> "$OUT/e.err"; rc=$?
[ $rc -eq 1 ] || fail "trace-pixel with pathtrace: exit $rc"
[ "$(wc -l < "$OUT/e.err")" -eq 1 ] && grep -q '^cgpipe: error: .*trace-pixel' "$OUT/e.err" || fail "message: $(cat "$OUT/e.err")"
[ -e "$OUT/e.png" ] && fail "output written despite the error"
"$CGPIPE" render "$SCENE" --width 8 --height 8 --aov overdraw="$OUT/o.pfm" 2> "$OUT/o.err"; rc=$?
[ $rc -eq 1 ] || fail "overdraw with pathtrace: exit $rc"
grep -q '^cgpipe: error: .*raster only' "$OUT/o.err" || fail "overdraw message: $(cat "$OUT/o.err")"
"$CGPIPE" render "$SCENE" --width 8 --height 8 --set render.spp=0 -o "$OUT/z.png" 2> "$OUT/z.err"; rc=$?
[ $rc -eq 1 ] || fail "spp 0: exit $rc"
[ "$(wc -l < "$OUT/z.err")" -eq 1 ] && grep -q '^cgpipe: error: .*spp' "$OUT/z.err" || fail "spp 0 message: $(cat "$OUT/z.err")"
echo "pathtrace_render: ok"
