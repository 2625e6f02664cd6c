#!/usr/bin/env bash
# `collarmesh mesh --verify` on every corpus file `inspect` accepts (the list of
# tests/e2e/corpus_groom.sh), LIMIT seconds each (default 300). One row per file: exit code,
# vertices, tetrahedra, % above mu = 2, above mu, of those in the collar region, left stuck, left
# beyond the hull, Delaunay (D1) and conformity (C1) verdicts, seconds. Not in the test suite:
# some inputs take longer than CI allows (issue 4 note).
# Usage: bench/corpus_mesh.sh COLLARMESH CORPUS WORKDIR [FILE...]   (FILEs: only those, in that order)
set -u
cm=$1; corpus=$2; work=$3; limit=${LIMIT:-300}
shift 3
mkdir -p "$work"
if [ $# -gt 0 ]; then files=("$@"); else
  files=("$corpus"/testingdrafts/*.smesh "$corpus"/tetgen/*.poly "$corpus"/cgal/*.off "$corpus"/cgal/*.ply
         "$corpus"/cgal/*.stl "$corpus"/step/*.stp "$corpus"/step/*.step)
fi
for f in "${files[@]}"; do
  [ -e "$f" ] || continue
  base=$(basename "$f")
  case "$base" in bug33638.stp|bug25169_box-openshell.stp|bug33665.step) continue ;; esac
  start=$(date +%s%N)
  timeout "$limit" "$cm" mesh "$f" -o "$work/$base.mesh" --json --verify > "$work/$base.json" 2> "$work/$base.err"; rc=$?
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  row=$(/usr/bin/python3 - "$work/$base.json" <<'PY' 2>/dev/null
import json, sys
d = json.load(open(sys.argv[1]))
q = d['quality']; r = d['refine']; v = d.get('verify', {})
print("%8d %8d %7.4f %6d %6d %4d %4d D%d C%d" % (d['counts']['vertices'], d['counts']['tetrahedra'],
      100 * q['fraction_above_mu'], q['above_mu'], q['above_mu_in_collar'], r['left_stuck'],
      r['left_unsplittable'], v.get('delaunay', 0), v.get('conformity', 0)))
PY
)
  printf '%-32s %4d %s %8.2f\n' "$base" "$rc" "$row" "$(awk "BEGIN { print $ms / 1000 }")"
done
