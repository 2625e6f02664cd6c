#!/usr/bin/env bash
# End-to-end: bad input (issue 7). For each class of error (unreadable, empty, truncated, wrong
# counts, NaN/Inf, indices out of range, huge declared counts, binary garbage in a text format,
# duplicate or degenerate facets, intersecting facets, non-planar facet, open surface, broken
# STEP) in each format it applies to, `collarmesh inspect` must give the exact exit code and a
# message that names the file and the line or element, within the time and memory of a small
# file (a declared count is never allocated before the file shows it holds that much).
# The inputs are made here from a unit cube; "garbage" bytes come from a seeded generator.
# Usage: bad_input_cli.sh COLLARMESH WORK [CORPUS]; with CORPUS, also the STEP file that crashes
# OpenCASCADE's reader (step/bug33665.step): exit 3, the crash named.
set -u
here=$(cd "$(dirname "$0")" && pwd)
cm=$(realpath "$1"); work=$2; corpus=${3:-}
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
. "$here/lib.sh"

/usr/bin/python3 - <<'PY'
import random
import struct

rng = random.Random(7)
garbage = lambda n: rng.randbytes(n)
V = ["0 0 0", "1 0 0", "1 1 0", "0 1 0", "0 0 1", "1 0 1", "1 1 1", "0 1 1"]
F = ["0 3 2 1", "4 5 6 7", "0 1 5 4", "1 2 6 5", "2 3 7 6", "3 0 4 7"]


def write(name, text):
    open(name, "wb").write(text if isinstance(text, bytes) else text.encode())


def off(name, v=V, f=F, header=None):
    header = header or "%d %d 0" % (len(v), len(f))
    write(name, "OFF\n%s\n%s\n%s\n" % (header, "\n".join(v), "\n".join("4 " + x for x in f)))


off("truncated.off", f=F[:3], header="8 6 0")
off("more-faces.off", header="8 7 0")
off("fewer-faces.off", header="8 5 0")
off("nan.off", v=V[:3] + ["nan 1 0"] + V[4:])
off("inf.off", v=V[:3] + ["0 inf 0"] + V[4:])
off("index.off", f=F[:5] + ["3 0 4 8"])
off("negative-index.off", f=F[:5] + ["3 0 4 -1"])
off("duplicate.off", f=F + ["0 3 2 1"], header="8 7 0")
off("degenerate.off", f=F + ["0 0 1 1"], header="8 7 0")
off("open.off", f=F[:5])
write("empty.off", "")
write("header-only.off", "OFF\n")
write("no-faces.off", "OFF\n0 0 0\n")
off("huge.off", header="4000000000 4000000000 0")
off("negative-count.off", header="-8 6 0")
write("garbage-body.off", b"OFF\n8 6 0\n" + garbage(400))
write("garbage.off", garbage(2000))
shifted = ["%g %g %g" % tuple(float(c) + 0.5 for c in x.split()) for x in V]
off("intersecting.off", v=V + shifted,
    f=F + [" ".join(str(int(i) + 8) for i in x.split()) for x in F])
write("non-planar.poly", "8 3 0 0\n" + "".join("%d %s\n" % (i, x) for i, x in
      enumerate(V[:6] + ["1 1 1.3"] + V[7:])) + "6 0\n" + "".join("1\n4 %s\n" % x for x in F)
      + "0\n0\n")

obj_faces = "".join("f %s\n" % " ".join(str(int(i) + 1) for i in x.split()) for x in F[:5])
write("index.obj", "".join("v %s\n" % x for x in V) + obj_faces + "f 1 5 99\n")
write("nan.obj", "v nan 0 0\n" + "".join("v %s\n" % x for x in V[1:]) + obj_faces)
write("garbage.obj", garbage(3000))
write("empty.obj", "")

def facet(a, b, c):
    return ("facet normal 0 0 0\n outer loop\n  vertex %s\n  vertex %s\n  vertex %s\n endloop\n"
            "endfacet\n" % (a, b, c))
stl = ""
for x in F:
    q = [V[int(i)] for i in x.split()]
    stl += facet(q[0], q[1], q[2]) + facet(q[0], q[2], q[3])
write("truncated.stl", "solid c\n" + stl[:700])
write("nan.stl", "solid c\n" + stl.replace("1 1 1", "nan 1 1", 1) + "endsolid c\n")
write("huge-binary.stl", b"\0" * 80 + struct.pack("<I", 4000000000) + b"\0" * 100)
write("short-binary.stl", b"\0" * 80 + struct.pack("<I", 12) + b"\0" * 100)
write("empty.stl", "")

ply_head = ("ply\nformat ascii 1.0\nelement vertex %s\nproperty float x\nproperty float y\n"
            "property float z\nelement face 6\nproperty list uchar int vertex_indices\n"
            "end_header\n")
write("huge.ply", ply_head % "4000000000" + "\n".join(V) + "\n")
write("truncated.ply", ply_head % "8" + "\n".join(V) + "\n4 0 3 2 1\n")
write("index.ply", ply_head % "8" + "\n".join(V) + "\n" + "\n".join("4 " + x for x in F[:5])
      + "\n4 0 3 2 77\n")
write("garbage.ply", b"ply\nformat ascii 1.0\n" + garbage(500))

nodes = "8 3 0 0\n" + "".join("%d %s\n" % (i, x) for i, x in enumerate(V))
facets = "6 0\n" + "".join("1\n4 %s\n" % x for x in F) + "0\n0\n"
write("truncated.poly", nodes + "6 0\n1\n4 0 3 2 1\n1\n")
write("index.poly", nodes + facets.replace("4 2 3 7 6", "4 2 3 7 66"))
write("node-count.poly", nodes.replace("8 3 0 0", "9 3 0 0", 1) + facets)
write("huge.poly", "4000000000 3 0 0\n0 0 0 0\n")
write("two-d.poly", nodes.replace("8 3 0 0", "8 2 0 0", 1) + facets)
write("nan.poly", nodes.replace("1 1 0 0", "1 nan 0 0", 1) + facets)
write("garbage.poly", b"8 3 0 0\n" + garbage(1000))
write("huge.smesh", nodes + "4000000000 0\n4 0 3 2 1\n")
write("huge.node", "4000000000 3 0 0\n0 0 0 0\n")

medit = "MeshVersionFormatted 2\nDimension 3\nVertices\n%s\n"
write("huge.mesh", medit % "4000000000" + "0 0 0 0\nEnd\n")
write("index.mesh", medit % "8" + "".join("%s 0\n" % x for x in V) + "Quadrilaterals\n6\n"
      + "".join("%s 1\n" % " ".join(str(int(i) + 1) for i in x.split()) for x in F[:5])
      + "1 2 3 99 1\nEnd\n")
write("truncated.mesh", medit % "8" + "\n".join("%s 0" % x for x in V[:4]))

write("garbage.step", b"ISO-10303-21;\nHEADER;\n" + garbage(800))
write("empty.step", "")
write("text.step", "this is not a STEP file\n")
write("truncated.step", "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nENDSEC;\nDATA;\n"
      "#1=CARTESIAN_POINT('',(0.,0.,0.));\n")
write("garbage.brep", garbage(600))
PY
mkdir a-folder.off

# bad FILE CODE PATTERN WHAT: inspect FILE exits CODE, and stderr matches the extended regular
# expression PATTERN (which starts with the file and its line where the format has lines).
# Each run is bounded: 60 s and 4 GB of address space, so that a reader allocating what a huge
# count declares fails (exit 1, "out of memory") instead of passing. Under ASan, which reserves
# terabytes of address space for its shadow, the sanitized build sets COLLARMESH_TEST_ULIMIT=0
# and ASan's allocator refuses more than 4 GB itself (max_allocation_size_mb).
bad() {
  local file=$1 want=$2 pattern=$3 what=$4
  ( [ "${COLLARMESH_TEST_ULIMIT:-1}" = 0 ] || ulimit -v 4000000
    timeout 60 "$cm" inspect "$file" ) >out.txt 2>err.txt; local got=$?
  if [ "$got" != "$want" ]; then
    echo "FAIL: $what ($file): exit $got, expected $want: $(head -c 400 err.txt)"; fail=1
  elif ! grep -Eq -- "$pattern" err.txt; then
    echo "FAIL: $what ($file): the message does not match '$pattern': $(head -c 400 err.txt)"
    fail=1
  else
    echo "ok: $what: exit $got: $(grep -E -- "$pattern" err.txt | head -1 | cut -c1-150)"
  fi
}

# 3: unreadable.
bad missing.off 3 "missing.off: no such file" "missing file"
bad a-folder.off 3 "a-folder.off: .*directory" "a folder"
bad garbage.xyz 3 "garbage.xyz" "unknown extension"

# 4: empty, truncated, wrong counts.
for f in empty.off empty.obj empty.stl; do bad $f 4 "$f: empty file" "empty"; done
bad empty.step 4 "empty.step: the file is empty" "empty STEP"
bad header-only.off 4 "header-only.off:2: unexpected end of file" "header only"
bad no-faces.off 4 "no-faces.off: no faces" "no faces"
bad truncated.off 4 "truncated.off:14: face 3: unexpected end of file" "truncated OFF"
bad truncated.stl 4 "truncated.stl:53: triangle 7: a vertex line needs three coordinates" \
  "truncated STL"
bad truncated.ply 4 "truncated.ply:19: face 1: unexpected end of file" "truncated PLY"
bad truncated.poly 4 "truncated.poly:10: number of facets 6 is more than" "truncated .poly"
bad truncated.mesh 4 "truncated.mesh:4: Vertices count 8 is more than" "truncated .mesh"
bad truncated.step 4 "truncated.step:8: OpenCASCADE's STEP reader refuses the file" \
  "truncated STEP"
bad more-faces.off 4 "more-faces.off:17: face 6: unexpected end of file \(the header declares 8 vertices and 7 faces; 8 and 6 were read\)" \
  "fewer faces than declared"
bad fewer-faces.off 4 "fewer-faces.off:16: .* after the 5 faces the header declares" \
  "more faces than declared"
bad node-count.poly 4 "node-count.poly:10: node number 6 out of sequence: expected 8" \
  "more nodes declared than given"
bad short-binary.stl 4 "short-binary.stl: binary STL: the header declares 12 triangles, which take 84 \+ 50 x 12 = 684 bytes, but the file has 184" \
  "binary STL shorter than its count"
bad two-d.poly 4 "two-d.poly:1: dimension is 2" "a 2D .poly"
bad negative-count.off 4 "negative-count.off:2: expected the vertex, face and edge counts" \
  "negative count"

# 4: NaN and infinity.
bad nan.off 4 "nan.off:6: vertex 3: .*'nan'" "NaN in OFF"
bad inf.off 4 "inf.off:6: vertex 3: .*'inf'" "infinity in OFF"
bad nan.obj 4 "nan.obj:1: vertex 0: coordinate 'nan' is not a finite number" "NaN in OBJ"
bad nan.stl 4 "nan.stl:20: triangle 2: coordinate 'nan' is not a finite number" "NaN in STL"
bad nan.poly 4 "nan.poly:3: x coordinate is not a finite number: 'nan'" "NaN in .poly"

# 4: indices out of range.
bad index.off 4 "index.off:16: face 5: vertex index 8 out of range \(8 vertices\)" "OFF index"
bad negative-index.off 4 "negative-index.off:16: face 5: vertex index -1 out of range" \
  "negative OFF index"
bad index.obj 4 "index.obj:14: face 5: vertex index 99 out of range \(8 vertices; OBJ indices start at 1\)" \
  "OBJ index"
bad index.ply 4 "index.ply:23: face 5: vertex index 77 out of range" "PLY index"
bad index.poly 4 "index.poly:20: vertex index 66 out of range: nodes are numbered 0 to 7" \
  ".poly index"
bad index.mesh 4 "index.mesh:20: quadrilateral 6: vertex index 99 out of range \[1, 8\]" \
  ".mesh index"

# 4: huge declared counts, refused from the file's size, never allocated.
bad huge.off 4 "huge.off:17: vertex 14: unexpected end of file \(the header declares 4000000000 vertices" \
  "huge OFF counts"
bad huge.ply 4 "huge.ply:18: vertex 8: unexpected end of file \(the header declares 4000000000 vertices" \
  "huge PLY count"
bad huge-binary.stl 4 "huge-binary.stl: binary STL: the header declares 4000000000 triangles" \
  "huge binary STL count"
bad huge.poly 4 "huge.poly:1: number of nodes 4000000000 is more than the 15 bytes left" \
  "huge .poly count"
bad huge.node 4 "huge.node:1: number of nodes 4000000000 is more than" "huge .node count"
bad huge.smesh 4 "huge.smesh:10: number of facets 4000000000 is more than" "huge .smesh count"
bad huge.mesh 4 "huge.mesh:4: Vertices count 4000000000 is more than" "huge .mesh count"

# 4: binary garbage in a text format (and a garbage CAD file).
bad garbage.off 4 "garbage.off:1: not an OFF file" "garbage OFF"
bad garbage-body.off 4 "garbage-body.off:3: binary data \(NUL byte\) in a text file" \
  "garbage after an OFF header"
bad garbage.obj 4 "garbage.obj:[0-9]+: binary data \(NUL byte\) in a text file" "garbage OBJ"
bad garbage.ply 4 "garbage.ply:3: unknown PLY header line" "garbage PLY header"
bad garbage.poly 4 "garbage.poly:[0-9]+: binary data \(NUL byte\) in a text file" "garbage .poly"
bad garbage.step 4 "garbage.step:4: OpenCASCADE's STEP reader refuses the file" "garbage STEP"
bad text.step 4 "text.step:2: OpenCASCADE's STEP reader refuses the file" "text as STEP"
bad garbage.brep 4 "garbage.brep: OpenCASCADE cannot read this as a BREP file" "garbage BREP"

# 4 and 5: degenerate, duplicate, intersecting, non-planar facets; open surface.
bad degenerate.off 4 "degenerate.off:17: face 6: only 2 distinct vertices" "degenerate face"
bad duplicate.off 5 "duplicate.off: not a valid PLC .*\[duplicate\] facet 0 \(line 11, input face 0\) and facet 6 \(line 17, input face 6\) have the same corners" \
  "duplicate facet"
bad intersecting.off 5 "intersecting.off: not a valid PLC .*\[intersection\] facet [0-9]+ \(line [0-9]+, input face [0-9]+\) and facet [0-9]+ \(line [0-9]+, input face [0-9]+\) intersect" \
  "intersecting facets"
bad non-planar.poly 5 "non-planar.poly: not a valid PLC .*\[non_planar\] facet 1 \(plc_facet 2, line 13\): not planar: corner 4 \(0, 0, 1\) lies 0.0734 from the facet's plane" \
  "non-planar facet"
bad open.off 5 "open.off: not a valid PLC .*\[open\] open surface: the edge .* bounds only facet [0-9]+ \(line [0-9]+, input face [0-9]+\)" \
  "open surface"

# 3: a STEP file that crashes OpenCASCADE's reader (in its child process).
if [ -n "$corpus" ] && [ -f "$corpus/step/bug33665.step" ]; then
  bad "$corpus/step/bug33665.step" 3 \
    "bug33665.step: OpenCASCADE's reader crashed \(signal 11: Segmentation fault\) while reading this file" \
    "STEP that crashes OpenCASCADE"
else
  echo "skip: the STEP file that crashes OpenCASCADE (no corpus)"
fi

# The same errors through `mesh`, which reads as inspect does: a sample.
expect 4 "mesh on a truncated OFF" -- "$cm" mesh truncated.off -o never.mesh
grep -q "truncated.off:14: face 3" err.txt || { echo "FAIL: mesh: $(head -c 300 err.txt)"; fail=1; }
expect 5 "mesh on an open surface" -- "$cm" mesh open.off -o never.mesh
[ -e never.mesh ] && { echo "FAIL: never.mesh written for a bad input"; fail=1; }
exit $fail
