#!/usr/bin/env bash
# End-to-end: bench/run, the benchmark against TetGen, on two small inputs and a short sweep.
# It checks what the tables hold (both meshers ran, both were verified, the floor was timed, the
# sweep grew and was plotted), never how fast anything was: the bench is the judge of speed.
set -u
cm=$1; floor=$2; data=$3; work=$4
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
command -v tetgen >/dev/null || { echo "tetgen absent (scripts/install-deps installs it): skipped"; exit 77; }
/usr/bin/python3 -c "import matplotlib" 2>/dev/null || { echo "matplotlib absent: skipped"; exit 77; }
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
bench="$here/../../bench/run"

expect 0 "bench/run on cube.off and box-with-hole.poly, 2 rounds" -- /usr/bin/python3 "$bench" \
  --rounds 2 --collarmesh "$cm" --floor "$floor" --out out "$data/cube.off" "$data/box-with-hole.poly"
grep -q "^| cube.off | ok |" out/table.md || { echo "FAIL: no cube.off row in table.md"; cat out/table.md; fail=1; }
/usr/bin/python3 - out/table.csv <<'PY' || fail=1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = len(rows) == 2
for r in rows:
    for key in ("ours_s", "tetgen_s", "floor_s", "ours_mb", "tetgen_mb", "time_ratio", "over_floor"):
        ok &= r[key] != "" and float(r[key]) > 0
    ok &= r["status"] == "ok"
    ok &= r["ours_conforming"] == r["tetgen_conforming"] == "True"
    ok &= float(r["ours_not_delaunay"]) == 0.0  # ours is Delaunay; TetGen's is reported as it is
    ok &= int(r["ours_vertices"]) >= 8 and int(r["tetgen_vertices"]) >= 8
    ok &= 0 <= float(r["ours_above_mu"]) <= 1 and 0 <= float(r["tetgen_above_mu"]) <= 1
print("ok: table.csv rows" if ok else "FAIL: table.csv rows %r" % rows)
sys.exit(0 if ok else 1)
PY
grep -q "total .* against TetGen's" out/table.md || { echo "FAIL: no totals"; fail=1; }

expect 0 "bench/run --sweep-only on cube.off" -- /usr/bin/python3 "$bench" --sweep-only \
  --sweep "$data/cube.off" --sweep-tetrahedra 100 1000 10000 --collarmesh "$cm" --floor "$floor" --out out
/usr/bin/python3 - out/sweep.csv <<'PY' || fail=1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ours = [int(r["ours_tetrahedra"]) for r in rows]
theirs = [int(r["tetgen_tetrahedra"]) for r in rows]
ok = len(rows) == 3 and ours == sorted(ours) and theirs == sorted(theirs) and ours[-1] > 5 * ours[0]
ok &= all(float(r["floor_s"]) > 0 for r in rows)
print("ok: sweep grows %r, TetGen %r" % (ours, theirs) if ok else "FAIL: sweep rows %r" % rows)
sys.exit(0 if ok else 1)
PY
head -c 200 out/sweep.svg | grep -q "<svg" || { echo "FAIL: sweep.svg is no SVG"; fail=1; }

expect 2 "bench/run with a collarmesh that is not built" -- /usr/bin/python3 "$bench" \
  --collarmesh "$work/none" --out out "$data/cube.off"
grep -q "is not built" err.txt || { echo "FAIL: no message for a missing build"; cat err.txt; fail=1; }
exit $fail
