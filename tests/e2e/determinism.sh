#!/usr/bin/env bash
# End-to-end: the same input and options give the same bytes, run after run. Each input is meshed
# twice, in every output format (Medit, TetGen, VTK, Gmsh, Abaqus/CalculiX), and the files are
# compared with cmp. Inputs: a float surface mesh (wedge1.smesh, 1 degree: the collar region and
# its adaptive rule), a PLC with a hole, a B-rep with a bore at second order (the curved midside
# nodes), and with the corpus, the CAD part tr8_bv1_ct.stp (the reader's child process).
set -u
cm=$1; data=$2; corpus=$3; work=$4
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

inputs=("$data/wedge1.smesh" "$data/box-with-hole.poly" "$data/box-with-bore.brep")
[ -e "$corpus/step/tr8_bv1_ct.stp" ] && inputs+=("$corpus/step/tr8_bv1_ct.stp")
for f in "${inputs[@]}"; do
  b=$(basename "$f"); b=${b%.*}
  options=() formats=(mesh node vtu msh inp)
  # Second order: the formats that hold 10-node tetrahedra.
  [ "$b" = box-with-bore ] && options=(--order 2) formats=(vtu inp)
  for run in 1 2; do
    mkdir -p "$run"
    for ext in "${formats[@]}"; do
      expect 0 "$b: run $run, .$ext ${options[*]}" -- "$cm" mesh "$f" -o "$run/$b.$ext" "${options[@]}"
    done
  done
  for out in 1/"$b".*; do
    if cmp -s "$out" "2/${out#1/}"; then
      echo "ok: $out identical in both runs"
    else
      echo "FAIL: $out differs between runs: $(cmp "$out" "2/${out#1/}" 2>&1 | head -1)"; fail=1
    fi
  done
done
exit $fail
