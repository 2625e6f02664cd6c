#!/usr/bin/env bash
# End-to-end: `collarmesh inspect` on every corpus file (../shared/corpus). Every file must be a
# valid PLC (exit 0) but the three bad STEP files, which must fail with a message and no crash.
set -u
cm=$1; corpus=$2; work=$3
if [ ! -d "$corpus" ]; then echo "corpus $corpus absent: skipped"; exit 77; fi
mkdir -p "$work"
fail=0; n=0
for f in "$corpus"/testingdrafts/*.smesh "$corpus"/tetgen/*.poly "$corpus"/cgal/*.off "$corpus"/cgal/*.ply \
         "$corpus"/cgal/*.stl "$corpus"/step/*.stp "$corpus"/step/*.step; do
  [ -e "$f" ] || continue
  n=$((n + 1))
  base=$(basename "$f")
  start=$(date +%s%N)
  "$cm" inspect --json "$f" > "$work/$base.json" 2> "$work/$base.err"; rc=$?
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  case "$base" in
    bug33638.stp|bug25169_box-openshell.stp|bug33665.step)
      if [ $rc -eq 0 ] || [ $rc -ge 128 ] || [ ! -s "$work/$base.err" ]; then
        echo "FAIL: $base: exit $rc, expected a clean non-zero exit with a message"; fail=1
      else
        echo "ok: $base rejected (exit $rc): $(head -c 200 "$work/$base.err")"
      fi ;;
    *)
      if [ $rc -ne 0 ]; then
        echo "FAIL: $base: exit $rc: $(head -c 400 "$work/$base.err")"; fail=1
      else
        echo "ok: $base (${ms} ms)"
      fi ;;
  esac
done
# Float data computed in floats before it was written: the spur gear's two faces (415 triangles
# each, corners up to 29 float roundings off their planes) and its flank quads stay whole, and
# no pair of triangles of a split quad leaves the 1.33-degree angles that made the groom put
# 358878 points.
f="$corpus/cgal/pinion_small.off"
if [ -e "$f" ]; then
  j="$work/pinion_small.off.json"
  if /usr/bin/python3 - "$j" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
facets = d["counts"]["facets"]; least = d["angles"]["segment_segment"]["min_deg"]
ok = facets <= 260 and least >= 2.5
print(("ok" if ok else "FAIL") + f": pinion_small.off: {facets} facets (at most 260), least segment angle {least:.3g} degrees (at least 2.5)")
sys.exit(0 if ok else 1)
PY
  then :; else fail=1; fi
fi
echo "corpus: $n files"
exit $fail
