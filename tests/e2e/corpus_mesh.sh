#!/usr/bin/env bash
# End-to-end: `collarmesh mesh` on corpus files, each mesh judged by `collarmesh verify`. A
# selection that CI can afford (about 5 minutes on one core; the whole corpus takes hours:
# bench/corpus_mesh.sh), chosen for what broke before or what the issue asks of:
# - the testing drafts' smallest angles (slit-1, spike-10-10, wedge-1: 1 degree) and TetGen's
#   example: every tetrahedron above mu in the collar region;
# - parts with no angle below 90 degrees (cubes.off, tr8_bv1_ct.stp): no tetrahedron above mu;
# - float surfaces whose faces the import merges, makes flat, or splits again: am.off (a notched
#   cube of 7320 triangles, 9 facets), step.off, hole.off, star.off, and double-torus-example.off
#   (quads flat only to their roundings: a merge without the split broke conformity there);
# - pinion_small.off, CGAL's gear, at mu = 2 without the sliver phase;
# - bm2_ec_lever-A.stp, a part with a fold 0.78 degrees apart along a segment.
# Each file must mesh (exit 0), and `collarmesh verify` on the mesh must hold (Delaunay, conforming)
# and agree with the mesh's report. A file gets COLLARMESH_MESH_TIMEOUT seconds (default 600) for
# each of the two.
set -u
cm=$1; corpus=$2; work=$3
if [ ! -d "$corpus" ]; then echo "corpus $corpus absent: skipped"; exit 77; fi
mkdir -p "$work"
limit=${COLLARMESH_MESH_TIMEOUT:-600}
fail=0
run() { # relative-path none-above-mu(0|1) [mesh options...]
  local f=$corpus/$1 none=$2 base; base=$(basename "$1")
  shift 2
  local start; start=$(date +%s%N)
  timeout "$limit" "$cm" mesh "$f" -o "$work/$base.mesh" --json "$@" > "$work/$base.json" 2> "$work/$base.err"
  local rc=$?
  local s; s=$(awk "BEGIN { print ($(date +%s%N) - $start) / 1e9 }")
  if [ $rc -ne 0 ]; then
    echo "FAIL: $1: mesh exit $rc after $s s: $(grep -E 'FAILS|error' "$work/$base.err" | head -c 600)"
    fail=1; return
  fi
  timeout "$limit" "$cm" verify --json "$f" "$work/$base.mesh" > "$work/$base.verify.json" 2> "$work/$base.verify.err"
  rc=$?
  s=$(awk "BEGIN { print ($(date +%s%N) - $start) / 1e9 }")
  if [ $rc -ne 0 ]; then
    echo "FAIL: $1: verify exit $rc: $(grep -E 'FAILS|error' "$work/$base.verify.err" | head -c 600)"
    fail=1; return
  fi
  /usr/bin/python3 - "$work/$base.json" "$work/$base.verify.json" "$base" "$none" "$s" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1])); v = json.load(open(sys.argv[2])); q = v["quality"]
print("%-28s %8d vertices %8d tets; above mu %6d (%.3g%%), in collar region %6d; %.1f s with verify"
      % (sys.argv[3], m["counts"]["vertices"], m["counts"]["tetrahedra"], q["above_mu"],
         100 * q["fraction_above_mu"], q["above_mu_in_collar"], float(sys.argv[5])))
ok = True
def need(cond, what):
    global ok
    if not cond:
        print("FAIL: %s: %s" % (sys.argv[3], what)); ok = False
need(v["delaunay"]["holds"] and v["conformity"]["holds"], "verify: not Delaunay or not conforming")
need(m["quality"]["above_mu"] == q["above_mu"], "mesh and verify count different tetrahedra above mu")
need(q["above_mu"] == q["above_mu_in_collar"], "a tetrahedron above mu outside the collar region")
if sys.argv[4] == "1":
    need(q["above_mu"] == 0, "angles of 90 degrees and more, yet tetrahedra above mu")
sys.exit(0 if ok else 1)
PY
}
run testingdrafts/slit-1.smesh 0
run testingdrafts/spike-10-10.smesh 0
run testingdrafts/wedge-1.smesh 0
run tetgen/example.poly 0
run cgal/cubes.off 1
run step/tr8_bv1_ct.stp 1
run cgal/star.off 0
run cgal/hole.off 0
run cgal/step.off 0
run cgal/am.off 0
run cgal/double-torus-example.off 0
# The CGAL gear (notched gear faces and a bore): flat cells across a notch were kept as regions of
# their own; about 2.5 minutes with verify, the sliver phase off to halve it.
run cgal/pinion_small.off 0 --min-dihedral 0
# A cylinder tangent to a plane from the same side, tessellated 0.78 degrees apart: the fold's
# wedge is in the collar region; before it was, the quality phase refined the wedge to its
# thickness and passed any vertex guard. About 2 minutes with verify.
run step/bm2_ec_lever-A.stp 0
exit $fail
