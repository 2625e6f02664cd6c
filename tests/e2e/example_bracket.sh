#!/usr/bin/env bash
# End-to-end: the bundled example part, made by the project, inspects as a valid PLC whose volume
# matches OpenCASCADE's.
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
