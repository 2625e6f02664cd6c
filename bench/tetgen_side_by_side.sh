#!/usr/bin/env bash
# Side by side with TetGen (Debian's `tetgen`): for each input, `collarmesh mesh` at mu = 2 and
# `tetgen -pq` (radius-edge 2) on exactly our PLC (`collarmesh inspect --write-plc`), both judged
# by `collarmesh verify`. One row per input: vertices, tetrahedra, fraction above mu (ours with
# how many in the collar region and outside it), Delaunay / conforming verdicts, seconds, vertex ratio.
# Usage: bench/tetgen_side_by_side.sh COLLARMESH WORKDIR INPUT... (timeout per run: $LIMIT, 300 s)
# bench/run is the benchmark (rounds, medians, memory, the floor); this one-pass table stays for
# the figures the READMEs quote from it, and for its split of tetrahedra above mu by the collar region.
set -u
cm=$1; work=$2; shift 2
limit=${LIMIT:-300}
mkdir -p "$work"
printf '%-22s | %8s %8s %7s %6s %6s %3s %7s | %8s %8s %7s %3s %7s | %5s\n' input v t "above%" "incol" "outcol" DC s \
  tg_v tg_t "above%" DC s ratio
for f in "$@"; do
  b=$(basename "$f"); d="$work/$b"; mkdir -p "$d"
  t0=$(date +%s.%N)
  timeout "$limit" "$cm" mesh "$f" -o "$d/ours.mesh" > /dev/null 2>&1; rc=$?
  t1=$(date +%s.%N)
  "$cm" inspect --write-plc "$d/plc.poly" "$f" > /dev/null 2>&1
  (cd "$d" && timeout "$limit" tetgen -pqQ plc.poly > /dev/null 2>&1); trc=$?
  t2=$(date +%s.%N)
  [ $rc -eq 0 ] && "$cm" verify --json "$f" "$d/ours.mesh" > "$d/ours.json" 2> /dev/null
  [ $trc -eq 0 ] && "$cm" verify --json "$f" "$d/plc.1.ele" > "$d/tetgen.json" 2> /dev/null
  /usr/bin/python3 - "$b" "$d" "$rc" "$trc" "$t0" "$t1" "$t2" <<'PY'
import json, sys, os
b, d, rc, trc = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
t0, t1, t2 = map(float, sys.argv[5:8])
def load(n):
    p = os.path.join(d, n)
    return json.load(open(p)) if os.path.exists(p) and os.path.getsize(p) else None
o, t = (load("ours.json") if rc == 0 else None), (load("tetgen.json") if trc == 0 else None)
def cols(j, ours):
    if j is None: return "%8s %8s %7s %6s %6s %3s" % ("-", "-", "-", "-", "-", "exit") if ours else "%8s %8s %7s %3s" % ("-", "-", "-", "-")
    q = j["quality"]; dc = ("D" if j["delaunay"]["holds"] else "d") + ("C" if j["conformity"]["holds"] else "c")
    if ours: return "%8d %8d %7.3f %6d %6d %3s" % (j["counts"]["vertices"], j["counts"]["tetrahedra"], 100 * q["fraction_above_mu"], q["above_mu_in_collar"], q["above_mu"] - q["above_mu_in_collar"], dc)
    return "%8d %8d %7.3f %3s" % (j["counts"]["vertices"], j["counts"]["tetrahedra"], 100 * q["fraction_above_mu"], dc)
ratio = "%5.2f" % (o["counts"]["vertices"] / t["counts"]["vertices"]) if o and t else "-"
print("%-22s | %s %7.1f | %s %7.1f | %s" % (b, cols(o, True), t1 - t0, cols(t, False), t2 - t1, ratio))
PY
done
