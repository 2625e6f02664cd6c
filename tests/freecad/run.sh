#!/usr/bin/env bash
# Runs one FreeCAD test of the CollarMesh workbench.
#   run.sh [--gui] PYTHON_MODULE_DIR SCRIPT [NAME=VALUE ...]
# PYTHON_MODULE_DIR holds the collarmesh module (<build>/python); it goes on PYTHONPATH, with this
# folder (fctest.py), and in COLLARMESH_PYTHONPATH, which the workbench reads because FreeCAD's
# GUI empties PYTHONPATH. SCRIPT runs in freecadcmd, or with --gui in freecad under Xvfb (which
# puts SCRIPT's folder on sys.path). NAME=VALUE pairs are exported to the script (freecadcmd
# parses the command line itself).
# FreeCAD gets a temporary user folder (FREECAD_USER_HOME, FREECAD_USER_DATA) whose Mod/CollarMesh
# is a symlink to freecad_mod/CollarMesh: the user's own FreeCAD set-up is neither read nor written.
# The test's files go to $TEST_WORKDIR, else to a new folder under ${TMPDIR:-/tmp} that is kept
# and printed. FreeCAD's exit code says nothing about the script, so the script writes its status
# to $COLLARMESH_TEST_RESULT; that is the exit code: 0 pass, 1 fail, 77 skip (FreeCAD missing).
set -u

gui=0
if [ "${1:-}" = "--gui" ]; then
  gui=1
  shift
fi
if [ $# -lt 2 ]; then
  echo "usage: $0 [--gui] PYTHON_MODULE_DIR SCRIPT [NAME=VALUE ...]" >&2
  exit 2
fi
if [ $gui = 1 ]; then
  for program in freecad xvfb-run; do
    command -v $program >/dev/null || { echo "SKIP: $program is not installed"; exit 77; }
  done
else
  command -v freecadcmd >/dev/null || { echo "SKIP: freecadcmd is not installed"; exit 77; }
fi

module_dir=$(realpath "$1")
script=$(realpath "$2")
shift 2
for pair in "$@"; do
  case "$pair" in
    [A-Za-z_]*=*) export "$pair" ;;
    *) echo "$0: not NAME=VALUE: $pair" >&2; exit 2 ;;
  esac
done

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
home=$(mktemp -d "${TMPDIR:-/tmp}/collarmesh-freecad-home.XXXXXX")
trap 'rm -rf "$home"' EXIT
mkdir "$home/Mod"
ln -s "$repo/freecad_mod/CollarMesh" "$home/Mod/CollarMesh"
if [ -z "${TEST_WORKDIR:-}" ]; then
  TEST_WORKDIR=$(mktemp -d "${TMPDIR:-/tmp}/collarmesh-freecad-test.XXXXXX")
fi
mkdir -p "$TEST_WORKDIR"
echo "work dir: $TEST_WORKDIR"

export TEST_WORKDIR FREECAD_USER_HOME="$home" FREECAD_USER_DATA="$home"
export COLLARMESH_TEST_RESULT="$home/result"
export PYTHONPATH="$module_dir:$here${PYTHONPATH:+:$PYTHONPATH}"
export COLLARMESH_PYTHONPATH="$module_dir"

if [ $gui = 1 ]; then
  QTWEBENGINE_DISABLE_SANDBOX=1 timeout "${COLLARMESH_TEST_TIMEOUT:-300}" \
    xvfb-run -a -s "-screen 0 1280x1024x24" freecad "$script"
else
  timeout "${COLLARMESH_TEST_TIMEOUT:-3600}" freecadcmd "$script"
fi
freecad_status=$?

if [ ! -s "$COLLARMESH_TEST_RESULT" ]; then
  echo "FAIL: $(basename "$script") reported nothing" \
    "(FreeCAD exit code $freecad_status; 124 is the timeout)"
  exit 1
fi
exit "$(cat "$COLLARMESH_TEST_RESULT")"
