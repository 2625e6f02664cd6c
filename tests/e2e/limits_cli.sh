#!/usr/bin/env bash
# End-to-end: the limits of `collarmesh mesh` (issue 7): each stops cleanly, with its own exit
# code and a report, and leaves no output file, whole or in part.
# - --max-vertices (--max-points): exit 7, the vertex guard's report;
# - --mu at or below 2: accepted with a warning; at mu = 0.7, just above the least radius-edge
#   ratio a tetrahedron can have (0.61, the regular one's), nearly every tetrahedron is poor, the
#   quality phase runs away and the guard ends it with exit 7;
# - --time-limit: exit 8, where the run was (stderr, and with --json on stdout);
# - Ctrl-C (SIGINT) while meshing: exit 130, "interrupted during <stage>"; SIGTERM twice: 143 at
#   once;
# - SIGINT while the mesh is being written: the file is written under NAME.collarmesh-partial,
#   here a FIFO the test reads from, so the signal surely comes mid-write: exit 130, and neither
#   the file nor its temporary is left.
# Nothing here is timed: a signal is sent after a run has started, and the runs given to it take
# far longer than the wait (box-with-hole.poly at --max-volume 0.0001: about 20 s here).
set -u
here=$(cd "$(dirname "$0")" && pwd)
cm=$(realpath "$1"); data=$(realpath "$2"); work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
. "$here/lib.sh"
box="$data/box-with-hole.poly"
long=(--max-volume 0.0001)

# nothing_left NAME: neither NAME nor NAME.collarmesh-partial exists.
nothing_left() {
  if [ -e "$1" ] || [ -e "$1.collarmesh-partial" ]; then
    echo "FAIL: $1 or its temporary was left: $(ls "$1"* 2>/dev/null | tr '\n' ' ')"; fail=1
  else
    echo "ok: no $1, no $1.collarmesh-partial"
  fi
}
# says FILE TEXT WHAT: FILE holds TEXT.
says() {
  if grep -qF -- "$2" "$1"; then echo "ok: $3"; else echo "FAIL: $3: $(head -c 600 "$1")"; fail=1; fi
}

# The vertex guard, under the name issue 7 gives it and the older one.
expect 7 "--max-vertices 50" -- "$cm" mesh "$box" -o guard.mesh --max-vertices 50
says err.txt "stopped at the vertex guard, 50 points" "the vertex guard's report"
nothing_left guard.mesh
expect 7 "--max-points 50" -- "$cm" mesh "$box" -o guard.mesh --max-points 50

# mu at or below 2: the termination argument needs mu > 2, so a warning, and the guard ends a run
# that runs away (issue 4).
expect 0 "--mu 2 is accepted" -- "$cm" mesh "$box" -o mu2.mesh --mu 2
says err.txt "warning: mu = 2 is at most 2: the refinement's termination is not guaranteed" "--mu 2's warning"
expect 7 "--mu 0.7 runs away into the guard" -- "$cm" mesh "$box" -o mu07.mesh --mu 0.7 --max-points 20000
says err.txt "warning: mu = 0.7 is at most 2" "--mu 0.7's warning"
says err.txt "the vertex guard stopped the refinement at 20000 vertices (--max-points), about to insert" "--mu 0.7: the guard's report"
says err.txt "in the quality phase" "--mu 0.7: the guard stopped it in the quality phase"
nothing_left mu07.mesh

# The time limit.
expect 8 "--time-limit 0.5" -- "$cm" mesh "$box" -o timed.vtu "${long[@]}" --time-limit 0.5
says err.txt "the time limit of 0.5 s ended the run during" "the time limit's report"
nothing_left timed.vtu
expect 8 "--time-limit 0.5 --json" -- "$cm" mesh "$box" -o timed.vtu "${long[@]}" --time-limit 0.5 --json
check out.txt 'd["stopped"]["reason"] == "time limit" and d["stopped"]["time_limit"] == 0.5 and d["stopped"]["seconds"] >= 0.5 and d["stopped"]["points"] > 0' \
  "--json: stopped.reason, time_limit, seconds, points"
nothing_left timed.vtu
expect 0 "--time-limit 600 on a short run" -- "$cm" mesh "$box" -o short.mesh --time-limit 600
[ -s short.mesh ] || { echo "FAIL: short.mesh not written"; fail=1; }
expect 0 "--time-limit 1e300 (no limit, no overflow of the clock)" -- "$cm" mesh "$box" -o huge.mesh --time-limit 1e300
expect 2 "--time-limit -1" -- "$cm" mesh "$box" -o x.mesh --time-limit -1

# Ctrl-C while meshing: the run stops at its next check.
"$cm" mesh "$box" -o int.vtu "${long[@]}" >out.txt 2>err.txt & pid=$!
sleep 1
kill -INT $pid; wait $pid; rc=$?
[ $rc = 130 ] && echo "ok: SIGINT while meshing (exit 130)" ||
  { echo "FAIL: SIGINT while meshing: exit $rc"; head -c 600 err.txt; fail=1; }
says err.txt "interrupted during" "SIGINT: where the run was"
nothing_left int.vtu

# SIGTERM twice: the second ends the process at once.
"$cm" mesh "$box" -o term.vtu "${long[@]}" >out.txt 2>err.txt & pid=$!
sleep 1
kill -TERM $pid; sleep 0.1; kill -TERM $pid 2>/dev/null; wait $pid; rc=$?
[ $rc = 143 ] && echo "ok: SIGTERM twice (exit 143)" ||
  { echo "FAIL: SIGTERM twice: exit $rc"; head -c 600 err.txt; fail=1; }
nothing_left term.vtu

# Ctrl-C while the mesh is written. The writer opens write.vtu.collarmesh-partial, a FIFO the
# test reads the first bytes of; then the writer waits on the full FIFO. (The test opens it read
# and write, so that its open never waits; its read gives up after 120 s.)
mkfifo write.vtu.collarmesh-partial
exec 3<>write.vtu.collarmesh-partial
"$cm" mesh "$box" -o write.vtu >out.txt 2>err.txt & pid=$!
timeout 120 head -c 1000 <&3 >first-bytes.txt
kill -INT $pid; wait $pid; rc=$?
exec 3<&-
grep -q "<VTKFile" first-bytes.txt && echo "ok: the signal came while write.vtu was written" ||
  { echo "FAIL: the FIFO did not get the start of the .vtu"; fail=1; }
[ $rc = 130 ] && echo "ok: SIGINT while writing (exit 130)" ||
  { echo "FAIL: SIGINT while writing: exit $rc"; head -c 600 err.txt; fail=1; }
nothing_left write.vtu

exit $fail
