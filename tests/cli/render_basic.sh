#!/usr/bin/env bash
# cgpipe render end to end: showcase, JSON scene, mesh file, AOVs, --ref, --stats, errors.
set -u
CGPIPE="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/render_basic"
mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }

# the showcase, small, with AOVs and stats
"$CGPIPE" --stats render -o "$OUT/show.png" --width 96 --height 72 --set render.aa.method=none \
  --aov depth="$OUT/d.pfm" --aov normal="$OUT/n.pfm" --aov overdraw="$OUT/o.png" --repeat 2 > "$OUT/stats.json" \
  || fail "showcase render"
[ -s "$OUT/show.png" ] || fail "no png"
head -c 2 "$OUT/d.pfm" | grep -q Pf || fail "depth is not a 1-channel PFM"
head -c 2 "$OUT/n.pfm" | grep -q PF || fail "normal is not a 3-channel PFM"
grep -q '"frame_ms":{"median":' "$OUT/stats.json" || fail "stats lack frame_ms"
grep -q '"total_ms"' "$OUT/stats.json" || fail "stats lack total_ms"
grep -q '"repeat":2' "$OUT/stats.json" || fail "stats lack repeat"

# --ref: the same render passes, another fails with exit 1
"$CGPIPE" render -o "$OUT/again.png" --width 96 --height 72 --set render.aa.method=none \
  --ref "$OUT/show.png" --max-diff 0 2> "$OUT/ref.err" || fail "identical render did not match its reference"
"$CGPIPE" render -o "$OUT/flat.png" --width 96 --height 72 --set render.shading=flat --set render.aa.method=none \
  --ref "$OUT/show.png" --max-diff 1 2> "$OUT/ref2.err"
[ $? -eq 1 ] || fail "a different render passed --ref"
grep -q "cgpipe: error: .*show.png: render differs from the reference" "$OUT/ref2.err" || fail "ref error line: $(cat "$OUT/ref2.err")"

# a JSON scene file
cat > "$OUT/tri.json" <<'JSON'
{"image": {"width": 40, "height": 30, "background": [0, 0, 0]},
 "camera": {"eye": [0, 0, 3], "target": [0, 0, 0]},
 "render": {"shading": "flat"},
 "lights": [{"type": "ambient", "color": [1, 1, 1]}],
 "materials": {"white": {"ka": [1, 1, 1], "kd": [0, 0, 0]}},
 "objects": [{"box": {"min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}, "material": "white"}]}
JSON
"$CGPIPE" render "$OUT/tri.json" -o "$OUT/tri.png" || fail "json scene"
# a mesh file, directly
if [ -n "${CGPIPE_DATA_DIR:-}" ] && ls "$CGPIPE_DATA_DIR"/*.obj > /dev/null 2>&1; then
  m=$(ls "$CGPIPE_DATA_DIR"/*.obj | head -1)
  "$CGPIPE" render "$m" -o "$OUT/mesh.png" --width 64 --height 48 || fail "mesh scene $m"
fi

# errors: a missing mesh (1, nothing written), unknown AOV (2), nothing to write (2), bad scene key (1)
rm -f "$OUT/x.png"
printf '{"objects": [\n{"mesh": "no-such-mesh.obj"}]}\n' > "$OUT/missing.json"
"$CGPIPE" render "$OUT/missing.json" -o "$OUT/x.png" 2> "$OUT/e1"; [ $? -eq 1 ] || fail "missing mesh exit"
grep -q "no-such-mesh.obj" "$OUT/e1" || fail "missing mesh message: $(cat "$OUT/e1")"
[ ! -e "$OUT/x.png" ] || fail "failed render wrote a file"
"$CGPIPE" render -o "$OUT/x.png" --aov bogus=x.pfm 2> /dev/null; [ $? -eq 2 ] || fail "unknown aov exit"
"$CGPIPE" render 2> /dev/null; [ $? -eq 2 ] || fail "no output exit"
"$CGPIPE" render "$OUT/tri.json" -o "$OUT/x.png" --set render.nonsense=1 2> "$OUT/e3"; [ $? -eq 1 ] || fail "bad key exit"
grep -q "^cgpipe: error: " "$OUT/e3" || fail "bad key message"

# csg objects are ray traced only: the raster renderer says so at the object's line
rm -f "$OUT/x.png"
"$CGPIPE" render examples/42-csg/scene.json -o "$OUT/x.png" --renderer raster 2> "$OUT/e4"; [ $? -eq 1 ] || fail "csg raster exit"
grep -q "scene.json:[0-9]*: csg objects are ray traced only" "$OUT/e4" || fail "csg raster message: $(cat "$OUT/e4")"
[ ! -e "$OUT/x.png" ] || fail "failed csg render wrote a file"

# the shadow map AOV: the first light's depth map (a point light: six faces side by side)
"$CGPIPE" render examples/50-shadows/scene.json --width 64 --height 48 --set render.shadow_map.size=32 \
  --set render.aa.method=none -o "$OUT/sh.png" --aov shadowmap="$OUT/sm.pfm" || fail "shadowmap aov"
head -c 20 "$OUT/sm.pfm" | tr '\n' ' ' | grep -q "^Pf 192 32 " || fail "shadowmap aov size: $(head -c 20 "$OUT/sm.pfm")"
"$CGPIPE" render examples/50-shadows/scene.json --renderer raytrace -o "$OUT/x.png" --aov shadowmap="$OUT/x.pfm" \
  2> /dev/null; [ $? -eq 1 ] || fail "shadowmap aov with the ray tracer"
echo OK
