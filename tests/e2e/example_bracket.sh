#!/usr/bin/env bash
# End-to-end: the bundled example part, made by the project, inspects as a valid PLC whose volume
# matches OpenCASCADE's, meshes, and `verify` finds the mesh Delaunay and conforming with no
# tetrahedron above mu = 2 (the bracket has no input angle below 90 degrees), and no sliver: no
# dihedral angle below the sliver phase's default bound of 5 degrees.
set -u
cm=$1; maker=$2; work=$3
mkdir -p "$work"; cd "$work" || exit 1
"$maker" bracket.step || { echo "FAIL: make_example_bracket"; exit 1; }
"$cm" inspect --json bracket.step > bracket.json || { echo "FAIL: inspect exit $?"; exit 1; }
/usr/bin/python3 - <<'PY'
import json, sys
d = json.load(open("bracket.json"))
v = d["volume"]
print("bracket: %d facets, %d segments, volume %.6g vs OpenCASCADE %.6g (rel %.2e), theta* %.3f deg"
      % (d["counts"]["facets"], d["counts"]["segments"], v["enclosed"], v["reference"],
         v["relative_difference"], d["angles"]["theta_star_deg"]))
sys.exit(0 if d["valid"] and v["relative_difference"] < 0.01 else 1)
PY
[ $? -eq 0 ] || exit 1
"$cm" mesh bracket.step -o bracket.mesh --json > mesh.json 2> mesh.err || { echo "FAIL: mesh exit $?"; cat mesh.err; exit 1; }
"$cm" verify --json bracket.step bracket.mesh > verify.json || { echo "FAIL: verify exit $?"; exit 1; }
/usr/bin/python3 - <<'PY'
import json, sys
m = json.load(open("mesh.json")); v = json.load(open("verify.json"))
q = v["quality"]
print("bracket mesh: %d vertices, %d tetrahedra, %d above mu; verify: Delaunay %s, conforming %s, "
      "%d above mu, least dihedral angle %.3g deg, %d slivers below %g deg"
      % (m["counts"]["vertices"], m["counts"]["tetrahedra"], m["quality"]["above_mu"],
         v["delaunay"]["holds"], v["conformity"]["holds"], q["above_mu"], q["min_dihedral_deg"],
         q["slivers"], q["sliver_deg"]))
sys.exit(0 if v["holds"] and q["above_mu"] == 0 and q["slivers"] == 0
         and q["min_dihedral_deg"] >= 5 else 1)
PY
