#!/usr/bin/env bash
# The Whitted comparison of issue 6: examples/40-raytrace/scene.json rendered by cgpipe and
# its equivalent whitted_scene.pov by POV-Ray 3.7 (Debian's povray) at 1920x1080, both with
# 4 samples per pixel (cgpipe: stratified 2x2; POV-Ray: +AM1 +A0.0 +R2, every pixel 2x2),
# depth 6 bounces, with 1 and 2 threads. Prints wall and CPU seconds and the ratios.
# usage: whitted_vs_povray.sh [path/to/cgpipe] [width height]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
cgpipe=${1:-$root/build/release/bin/cgpipe}
w=${2:-1920}
h=${3:-1080}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
command -v povray >/dev/null || { echo "povray not found (apt-get install povray)"; exit 1; }

# Prints "wall cpu" seconds of a command (CPU = user + system of the command).
measure() {
  local TIMEFORMAT='%R %U %S' r u s
  { time "$@" >"$out/log" 2>&1; } 2>"$out/time" || { cat "$out/log"; exit 1; }
  read -r r u s <"$out/time"
  echo "$r $(echo "$u + $s" | bc -l)"
}

for threads in ${THREADS:-1 2}; do
  read -r cw cc < <(measure "$cgpipe" --threads "$threads" render "$root/examples/40-raytrace/scene.json" \
    -o "$out/cgpipe.png" --width "$w" --height "$h")
  read -r pw pc < <(measure povray "+I$here/whitted_scene.pov" "+O$out/povray.png" "+W$w" "+H$h" \
    "+WT$threads" -D -V +A0.0 +AM1 +R2 File_Gamma=1.0)
  printf "whitted %dx%d, %d thread(s): cgpipe %.2f s wall / %.2f s CPU | POV-Ray %.2f s wall / %.2f s CPU | " \
    "$w" "$h" "$threads" "$cw" "$cc" "$pw" "$pc"
  printf "cgpipe %.2fx faster (wall), %.2fx (CPU)\n" "$(echo "$pw / $cw" | bc -l)" "$(echo "$pc / $cc" | bc -l)"
done
