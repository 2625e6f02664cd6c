#!/usr/bin/env bash
# End-to-end: `collarmesh mesh` on the small inputs of tests/data, each mesh judged by
# `collarmesh verify` (Delaunay with exact predicates, conformity to every facet and segment):
# - cube.off and box-with-hole.poly (angles of 90 degrees and more): Delaunay, conforming; the
#   cube with no tetrahedron above mu = 2; the box's cavity (a hole point) removed;
# - wedge.smesh (5.7 degrees) and wedge1.smesh (1 degree): terminate, Delaunay, conforming; the
#   tetrahedra above mu are counted, with how many verify finds in the collar region;
# - prism-tilted-quad.poly (double data, a quad 1e-8 out of plane, a short edge): conforming;
# - the three output formats, the seed's parameters, the usage errors, and the vertex guard.
set -u
cm=$1; data=$2; work=$3
mkdir -p "$work"; cd "$work" || exit 1
fail=0
check() { # file output extra-args...
  local f=$1 out=$2; shift 2
  "$cm" mesh "$data/$f" -o "$out" --json "$@" > "$out.mesh.json" 2> "$out.err"; local rc=$?
  if [ $rc -ne 0 ]; then echo "FAIL: mesh $f: exit $rc: $(head -c 400 "$out.err")"; fail=1; return 1; fi
  "$cm" verify --json "$data/$f" "$out" > "$out.verify.json"; rc=$?
  if [ $rc -ne 0 ]; then echo "FAIL: verify $f: exit $rc"; fail=1; return 1; fi
  /usr/bin/python3 - "$out.mesh.json" "$out.verify.json" "$f" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); v = json.load(open(sys.argv[2]))
q = v["quality"]
print("%-20s %6d vertices %7d tets; above mu %5d (%.3g%%), in collar region %5d; Delaunay %s, conforming %s"
      % (sys.argv[3], m["counts"]["vertices"], m["counts"]["tetrahedra"], q["above_mu"],
         100 * q["fraction_above_mu"], q["above_mu_in_collar"], v["delaunay"]["holds"],
         v["conformity"]["holds"]))
# mesh's own count and verify's agree
sys.exit(0 if m["quality"]["above_mu"] == q["above_mu"] and v["holds"] else 1)
PY
  [ $? -eq 0 ] || { echo "FAIL: $f: mesh and verify disagree, or verify fails"; fail=1; return 1; }
}
check cube.off cube.mesh
check box-with-hole.poly box.node
check wedge.smesh wedge.mesh
"$cm" mesh "$data/wedge.smesh" -o wedge.vtu > /dev/null 2>&1 || { echo "FAIL: mesh -o wedge.vtu"; fail=1; }
check wedge1.smesh wedge1.mesh
check prism-tilted-quad.poly prism.mesh

/usr/bin/python3 - <<'PY' || fail=1
import json
c = json.load(open("cube.mesh.verify.json"))
assert c["quality"]["above_mu"] == 0, "cube: tetrahedra above mu"
b = json.load(open("box.node.mesh.json"))
assert b["domain"]["in_holes"] > 0, "box-with-hole: nothing removed in the cavity"
assert b["counts"]["regions"] == 1, "box-with-hole: %d regions" % b["counts"]["regions"]
for f in ("wedge.mesh", "wedge1.mesh"):
    m = json.load(open(f + ".mesh.json"))
    assert m["refine"]["sharp_segments"] > 0, f + ": no sharp segment found"
print("cube: none above mu; box: cavity removed, one region; wedges: sharp segments found")
PY
for f in box.node box.ele box.face wedge.vtu; do [ -s "$f" ] || { echo "FAIL: $f not written"; fail=1; }; done

# Usage: no output file, unknown output extension.
"$cm" mesh "$data/cube.off" > /dev/null 2>&1; [ $? -eq 2 ] || { echo "FAIL: mesh without -o"; fail=1; }
"$cm" mesh "$data/cube.off" -o x.stl > /dev/null 2> ext.err; rc=$?
[ $rc -ne 0 ] || { echo "FAIL: mesh -o x.stl succeeded"; fail=1; }
# The seed's parameters: an inconsistent set is refused (exit 2) with the inequality named; a
# consistent one other than the defaults meshes.
"$cm" mesh "$data/cube.off" -o phi.mesh --phi 10 > /dev/null 2> phi.err; rc=$?
[ $rc -eq 2 ] && grep -q "2 gamma_e sin(phi) >= 1" phi.err ||
  { echo "FAIL: mesh --phi 10: exit $rc: $(cat phi.err)"; fail=1; }
check cube.off cube45.mesh --beta 2.5 --gamma-n 1.8 --gamma-e 2.15 --gamma-p 2.36 --phi 45
# The vertex guard in each stage that adds points (the cube: 8 input points, 32 groomed, 128 with
# the collar, 268 meshed): exit 7, the stage named, no mesh written. 8 once ended in an internal
# error (the groom's report walked a segment not split yet); the collar had no guard.
guard() { # max-points stage-text
  rm -f guard.mesh
  "$cm" mesh "$data/cube.off" -o guard.mesh --max-points "$1" > /dev/null 2> guard.err; local rc=$?
  if [ $rc -ne 7 ] || ! grep -q "$2" guard.err || [ -e guard.mesh ]; then
    echo "FAIL: mesh --max-points $1: exit $rc, $(head -c 300 guard.err)"; fail=1
  fi
}
guard 8 "groom stopped at the vertex guard"
guard 60 "collar stopped at the vertex guard"
guard 200 "refine: the vertex guard stopped"
exit $fail
