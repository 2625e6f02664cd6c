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
echo "corpus: $n files"
exit $fail
