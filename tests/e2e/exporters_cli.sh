#!/usr/bin/env bash
# End-to-end: the FEM formats of `collarmesh mesh -o`, read by the tools our users read them
# with. bar.poly is meshed once per format and order; then
# - meshio (Debian's python3-meshio) reads the .vtu, .msh, .mesh and .inp with the mesh's own
#   counts of nodes, tetrahedra (4 or 10 nodes) and boundary triangles;
# - gmsh opens the .msh (`gmsh -check`);
# - CalculiX (ccx) runs a static job built on the .inp of 10-node tetrahedra: the bar clamped on
#   its node set Marker1, pulled by a pressure of -1 on the surface Marker2_S; the end's mean
#   axial displacement is L sigma / E = 10 / 210000 within 1%.
# Exit 77 (skipped) if meshio, gmsh or ccx is missing.
set -u
cm=$1; data=$2; work=$3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"; cd "$work" || exit 1
source "$here/lib.sh"
for tool in gmsh ccx; do
  command -v $tool > /dev/null || { echo "skipped: $tool is not installed"; exit 77; }
done
/usr/bin/python3 -c "import meshio" 2> /dev/null || { echo "skipped: meshio is not installed"; exit 77; }

for out in bar.mesh bar.vtu bar.msh bar.inp; do
  expect 0 "mesh bar.poly -o $out" -- "$cm" mesh "$data/bar.poly" -o $out --max-edge 0.4 --json
  cp out.txt $out.json
done
for out in bar2.vtu bar2.msh bar2.inp; do
  expect 0 "mesh bar.poly -o $out --order 2" -- "$cm" mesh "$data/bar.poly" -o $out --max-edge 0.4 --order 2 --json
  cp out.txt $out.json
done
expect 2 "order 2 into .mesh is a usage error" -- "$cm" mesh "$data/bar.poly" -o bar2.mesh --order 2
grep -q "second-order tetrahedra are written to .inp, .msh and .vtu" err.txt ||
  { echo "FAIL: the usage error does not say where order 2 goes"; fail=1; }

/usr/bin/python3 - <<'PY' || fail=1
import json, sys
import meshio
bad = 0
for name in ["bar.mesh", "bar.vtu", "bar.msh", "bar.inp", "bar2.vtu", "bar2.msh", "bar2.inp"]:
    report = json.load(open(name + ".json"))["counts"]
    m = meshio.read(name)
    second = name.startswith("bar2")
    tets = sum(len(c.data) for c in m.cells if c.type == ("tetra10" if second else "tetra"))
    tris = sum(len(c.data) for c in m.cells if c.type == ("triangle6" if second else "triangle"))
    want_tris = report["boundary_triangles"]
    nodes = len(m.points)
    # Order 2 adds one node per edge: V - E + F - T = 1 for a ball, so E = V + F - T - 1 with F
    # the faces (4 T + boundary) / 2.
    v, t = report["vertices"], report["tetrahedra"]
    want_nodes = v if not second else v + (v + (4 * t + want_tris) // 2 - t - 1)
    ok = tets == t and nodes == want_nodes and (tris == want_tris or name.endswith(".inp"))
    print(("ok" if ok else "FAIL") + f": meshio reads {name}: {nodes} nodes, {tets} tetrahedra, "
          f"{tris} triangles (the mesh: {want_nodes}, {t}, {want_tris})")
    bad += not ok
sys.exit(1 if bad else 0)
PY

expect 0 "gmsh -check opens bar.msh" -- gmsh -check bar.msh
expect 0 "gmsh -check opens bar2.msh" -- gmsh -check bar2.msh

cat > job.inp <<'INP'
*INCLUDE, INPUT=bar2.inp
*MATERIAL, NAME=STEEL
*ELASTIC
210000., 0.3
*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
*STEP
*STATIC
*BOUNDARY
Marker1, 1, 3, 0.
*DSLOAD
Marker2_S, P, -1.
*NODE PRINT, NSET=Marker2
U
*END STEP
INP
expect 0 "ccx runs the job on bar2.inp" -- ccx -i job
/usr/bin/python3 - <<'PY' || fail=1
import sys
ux = []
rows = False
for line in open("job.dat"):
    s = line.split()
    if "displacements" in line:
        rows = True
        continue
    if rows and len(s) == 4:
        try:
            ux.append(float(s[1]))
        except ValueError:
            pass
if not ux:
    print("FAIL: no displacements in job.dat"); sys.exit(1)
mean = sum(ux) / len(ux)
want = 10 / 210000
ok = abs(mean - want) <= 0.01 * want
print(("ok" if ok else "FAIL") + f": CalculiX: mean axial displacement of the loaded end {mean:.6g} "
      f"over {len(ux)} nodes, L sigma / E = {want:.6g} ({100 * (mean / want - 1):+.2f}%)")
sys.exit(0 if ok else 1)
PY
exit $fail
