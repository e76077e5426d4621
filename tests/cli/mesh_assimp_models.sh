#!/usr/bin/env bash
# Every mesh of Debian's assimp-testmodels in a format cgpipe reads either loads (exit 0) or
# fails cleanly: exit 1, exactly one stderr line "cgpipe: error: FILE...", within 30 s.
set -u
cgpipe=$1
dir=/usr/share/assimp/models
if [[ ! -d $dir ]]; then
  echo "assimp-testmodels not installed (scripts/setup installs it): skipped"
  exit 0
fi
ok=0 clean=0 bad=0
while IFS= read -r -d '' f; do
  err=$(timeout 30 "$cgpipe" mesh info "$f" 2>&1 >/dev/null)
  rc=$?
  lines=$(printf '%s' "$err" | grep -c .)
  if [[ $rc -eq 0 ]]; then
    ok=$((ok + 1))
  elif [[ $rc -eq 1 && $lines -eq 1 && $err == "cgpipe: error: $f"* ]]; then
    clean=$((clean + 1))
  else
    echo "FAIL: $f: exit $rc, stderr: $err"
    bad=$((bad + 1))
  fi
done < <(find "$dir" -type f \( -iname '*.obj' -o -iname '*.ply' -o -iname '*.stl' -o -iname '*.off' \
  -o -iname '*.gltf' -o -iname '*.glb' \) -print0)
echo "assimp-testmodels: $ok loaded, $clean refused cleanly, $bad bad"
[[ $bad -eq 0 && $ok -gt 50 ]]
