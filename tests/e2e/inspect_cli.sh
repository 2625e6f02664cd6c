#!/usr/bin/env bash
# End-to-end: `collarmesh inspect` on inputs made here; each documented exit code, the JSON keys,
# and the --write-plc round trip.
set -u
cm=$1; data=$2; work=$3
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
mkdir -p "$work"; cd "$work" || exit 1

cp "$data/cube.off" "$data/twocubes.off" "$data/wedge.smesh" .
cp "$data/open-box.off" open.off
sed '11s/.*/4 0 3 2 99/' cube.off > badindex.off
printf 'wedge\n' > unknown.xyz
sed '5s/.*/3 1 1 nan/' wedge.smesh > nan.smesh

expect 0 "--help" -- "$cm" --help
grep -q "Exit codes" out.txt || { echo "FAIL: --help does not list the exit codes"; fail=1; }
expect 2 "no subcommand" -- "$cm"
expect 0 "valid cube" -- "$cm" inspect cube.off
expect 0 "valid cube, json" -- "$cm" inspect --json cube.off
cp out.txt cube.json
[ "$(json_get cube.json "['counts']['facets']")" = 6 ] || { echo "FAIL: cube facets"; fail=1; }
[ "$(json_get cube.json "['angles']['facet_facet']['min_deg']")" = 90.0 ] || { echo "FAIL: cube facet_facet.min_deg"; fail=1; }
[ "$(json_get cube.json "['volume']['enclosed'] and abs(d['volume']['enclosed'] - 1) < 1e-12")" = True ] || { echo "FAIL: cube volume"; fail=1; }
expect 0 "two cubes sharing a face" -- "$cm" inspect --json twocubes.off
cp out.txt twocubes.json
[ "$(json_get twocubes.json "['counts']['facets']")" = 11 ] || { echo "FAIL: two cubes: facets != 11"; fail=1; }
[ "$(json_get twocubes.json "['counts']['segments']")" = 20 ] || { echo "FAIL: two cubes: segments != 20"; fail=1; }
expect 3 "missing file" -- "$cm" inspect does-not-exist.off
expect 3 "unknown extension" -- "$cm" inspect unknown.xyz
expect 4 "out-of-range index" -- "$cm" inspect badindex.off
expect 4 "NaN coordinate" -- "$cm" inspect nan.smesh
grep -q "nan.smesh:5:" err.txt || { echo "FAIL: NaN error does not say file:line"; cat err.txt; fail=1; }
expect 4 "NaN coordinate, json" -- "$cm" inspect --json nan.smesh
[ "$(json_get out.txt "['error']['kind']")" = malformed ] || { echo "FAIL: json error kind"; fail=1; }
expect 5 "open surface" -- "$cm" inspect open.off
grep -q "open surface" err.txt || { echo "FAIL: open surface not named"; cat err.txt; fail=1; }
expect 0 "open surface allowed" -- "$cm" inspect --allow-open open.off

# --write-plc round trip: the same counts and angles read back.
expect 0 "write plc" -- "$cm" inspect --json --write-plc wedge-out.poly wedge.smesh
cp out.txt a.json
expect 0 "read written plc" -- "$cm" inspect --json wedge-out.poly
cp out.txt b.json
for key in "['counts']['points']" "['counts']['segments']" "['counts']['facets']" \
           "['angles']['facet_facet']['min_deg']" "['angles']['segment_segment']['min_deg']" \
           "['angles']['segment_facet']['min_deg']"; do
  [ "$(json_get a.json "$key")" = "$(json_get b.json "$key")" ] || { echo "FAIL: round trip $key"; fail=1; }
done
exit $fail
