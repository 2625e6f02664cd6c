#!/usr/bin/env bash
# End-to-end: the inputs the fuzz targets found (tests/data/fuzz, described in its README): each
# must be answered, valid or refused with its exit code (0, 3, 4, 5) and a message, and never
# crash or end in an internal error (exit 1). The bugs they found showed under ASan and UBSan, so
# the sanitized run of the suite (scripts/test) is where this test bites.
set -u
cm=$(realpath "$1"); data=$(realpath "$2"); work=$3
mkdir -p "$work"; cd "$work" || exit 1
fail=0; n=0
for f in "$data"/fuzz/*; do
  case "$f" in *.md) continue ;; esac
  n=$((n + 1))
  timeout 120 "$cm" inspect "$f" >out.txt 2>err.txt; rc=$?
  case $rc in
    0|3|4|5) echo "ok: $(basename "$f"): exit $rc: $(grep -m1 "error\|valid PLC" err.txt out.txt | cut -c1-160)" ;;
    *) echo "FAIL: $(basename "$f"): exit $rc: $(head -c 600 err.txt)"; fail=1 ;;
  esac
done
[ $n -gt 0 ] || { echo "FAIL: no inputs in $data/fuzz"; fail=1; }
exit $fail
