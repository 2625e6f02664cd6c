#!/usr/bin/env bash
# The 11-input regression of the refinement: wedges, slits and spikes down to 1 degree, TetGen's
# example, three CGAL parts and a box with a hole, each meshed with `collarmesh mesh --json
# --verify` at the defaults. One line per input: exit code, seconds, vertices, tetrahedra above
# mu (and of those in the collar region), the Delaunay and conformity verdicts. With REFERENCE=DIR
# (an earlier run's WORKDIR) it also says whether each mesh is byte-identical to that run's.
# Usage: bench/regression.sh COLLARMESH WORKDIR   (corpus: $CORPUS, default ../shared/corpus)
set -u
cm=$1; work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
corpus=${CORPUS:-$here/../shared/corpus}
mkdir -p "$work"
for f in "$corpus"/testingdrafts/{wedge-1,wedge-5,slit-1,slit-5,spike-10-10,spike-1-10}.smesh \
  "$corpus"/tetgen/example.poly "$corpus"/cgal/{star,step,cubes}.off "$here"/tests/data/box-with-hole.poly; do
  b=$(basename "$f"); b=${b%.*}
  t0=$(date +%s.%N)
  "$cm" mesh "$f" -o "$work/$b.mesh" --json --verify > "$work/$b.json" 2> "$work/$b.err"; rc=$?
  t1=$(date +%s.%N)
  same=""
  if [ -n "${REFERENCE:-}" ]; then
    if cmp -s "$work/$b.mesh" "${REFERENCE}/$b.mesh"; then same="same"; else same="DIFFERS"; fi
  fi
  /usr/bin/python3 - "$work/$b.json" "$b" "$rc" "$t0" "$t1" "$same" <<'PY'
import json, sys
path, name, rc, t0, t1, same = sys.argv[1:7]
try:
    d = json.load(open(path))
except Exception:
    print(f"{name:14s} rc {rc} (no report)")
    sys.exit()
def g(*keys):
    x = d
    for k in keys:
        if not isinstance(x, dict) or k not in x:
            return None
        x = x[k]
    return x
print(f"{name:14s} rc {rc} {float(t1) - float(t0):6.1f} s  vertices {g('counts', 'vertices')}  "
      f"above mu {g('quality', 'above_mu')} (in collar {g('quality', 'above_mu_in_collar')})  "
      f"Delaunay {g('verify', 'delaunay')}  conforming {g('verify', 'conformity')}  {same}")
PY
done
