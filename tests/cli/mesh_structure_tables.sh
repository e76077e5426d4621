#!/usr/bin/env bash
# cgpipe mesh structure: the four tables of a quad + triangle mesh, refusals and limits.
set -u
CG="$1"
OUT="${CGPIPE_TEST_OUT:-/tmp}/mesh_structure"
mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > "$OUT/sq.obj" <<'OBJ'
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
f 1 2 3 4
f 2 5 3
OBJ
"$CG" mesh structure "$OUT/sq.obj" --as indexed > "$OUT/indexed.txt" || fail "indexed exit"
grep -qE '^ +f0 +v0 v1 v2 v3$' "$OUT/indexed.txt" || fail "indexed face row"
"$CG" mesh structure "$OUT/sq.obj" --as winged-edge > "$OUT/we.txt" || fail "winged-edge exit"
# the shared edge v1-v2: left face f0, right face f1, wings e1 e3 e5 e4
grep -qE '^ +e2 +v1 +v2 +f0 +f1 +e1 +e3 +e5 +e4$' "$OUT/we.txt" || fail "winged-edge row e2"
[ "$(grep -cE '^ +e[0-9]+ ' "$OUT/we.txt")" = 6 ] || fail "winged-edge: 6 edges expected"
"$CG" mesh structure "$OUT/sq.obj" --as half-edge > "$OUT/he.txt" || fail "half-edge exit"
[ "$(grep -cE '^ +h[0-9]+ +h' "$OUT/he.txt")" = 12 ] || fail "half-edge: 12 half-edges expected"
grep -qE '^ +h4 +h5 +h6 +h2 +v2 +f0 +e2$' "$OUT/he.txt" || fail "half-edge row h4"
"$CG" mesh structure "$OUT/sq.obj" --as triangle-neighbor > "$OUT/tn.txt" || fail "tn exit"
grep -qE '^ +t0 +v0 +v1 +v2 +t2 +t1 +-$' "$OUT/tn.txt" || fail "triangle-neighbor row t0"
# a bowtie is refused naming the vertex, and repaired on request
cat > "$OUT/bowtie.obj" <<'OBJ'
v 0 0 0
v 1 0 0
v 0.5 1 0
v 0 2 0
v 1 2 0
f 1 2 3
f 3 5 4
OBJ
"$CG" mesh structure "$OUT/bowtie.obj" --as half-edge > /dev/null 2> "$OUT/err.txt"
[ $? = 1 ] || fail "bowtie should exit 1"
grep -q "bowtie.obj: non-manifold vertex 2" "$OUT/err.txt" || fail "bowtie message: $(cat "$OUT/err.txt")"
"$CG" mesh structure "$OUT/bowtie.obj" --as half-edge --repair > "$OUT/rep.txt" || fail "repair exit"
grep -qE '^ +v5 ' "$OUT/rep.txt" || fail "repair should add vertex v5"
# too many faces for a table
"$CG" mesh structure "$CGPIPE_DATA_DIR/bunny.obj" --as indexed --max-faces 100 > /dev/null 2> "$OUT/err2.txt"
[ $? = 1 ] || fail "max-faces should exit 1"
grep -q "3674 faces is too many" "$OUT/err2.txt" || fail "max-faces message"
"$CG" mesh structure "$OUT/sq.obj" --as bogus > /dev/null 2>&1
[ $? = 2 ] || fail "bad --as should exit 2"
echo ok
