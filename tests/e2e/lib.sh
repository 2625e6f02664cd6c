# End-to-end tests: helpers shared by the scripts (sourced, not run). They set `fail=1` on a
# failed expectation; the script exits with $fail.
fail=0

# expect CODE DESCRIPTION -- command...: runs the command into out.txt/err.txt, checks its exit code.
expect() {
  local want=$1 what=$2; shift 3
  "$@" >out.txt 2>err.txt; local got=$?
  if [ "$got" != "$want" ]; then
    echo "FAIL: $what: exit $got, expected $want"; head -c 2000 err.txt; fail=1
  else
    echo "ok: $what (exit $got)"
  fi
}

# json_get FILE "['key']...": prints that value of the JSON file.
json_get() { /usr/bin/python3 -c "import json,sys; d=json.load(open('$1')); print(eval('d'+sys.argv[1]))" "$2"; }

# check FILE PYTHON-EXPRESSION-ON-d DESCRIPTION: the expression on the JSON file must be true.
check() {
  [ "$(/usr/bin/python3 -c "import json,sys; d=json.load(open('$1')); print(bool(eval(sys.argv[1])))" "$2")" = True ] ||
    { echo "FAIL: $3"; fail=1; }
}
