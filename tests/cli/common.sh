# Shared helpers of the CLI tests (sourced). Sets RGNF, SHARED, WORK, PY; run, fail, expect_error, json_check, finish.
set -u
RGNF=$(realpath "$1")
SHARED=$2
PY=/usr/bin/python3
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# run ARGS...: sets rc, out (stdout), err (stderr)
run() {
  "$RGNF" "$@" >"$WORK/out" 2>"$WORK/err"
  rc=$?
  out=$(cat "$WORK/out")
  err=$(cat "$WORK/err")
}

# expect_error CODE SUBSTRING ARGS...: exit code, exactly one stderr line containing SUBSTRING, empty stdout.
expect_error() {
  local code=$1 sub=$2
  shift 2
  run "$@"
  [ "$rc" -eq "$code" ] || fail "rgnf $*: exit $rc, expected $code (stderr: $err)"
  [ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "rgnf $*: stderr is not one line: $err"
  [[ "$err" == *"$sub"* ]] || fail "rgnf $*: stderr lacks '$sub': $err"
  [ -z "$out" ] || fail "rgnf $*: stdout not empty on failure: $out"
}

# json_check FILE PYTHON-EXPRESSIONS...: stdout holds exactly one JSON object `j` satisfying each assertion.
json_check() {
  local file=$1
  shift
  "$PY" - "$file" "$@" <<'PYEOF'
import json, math, sys
text = open(sys.argv[1]).read()
j, end = json.JSONDecoder().raw_decode(text)
assert text[end:].strip() == "", "more than one JSON object on stdout"
for expr in sys.argv[2:]:
    assert eval(expr), "failed: %s (json: %s)" % (expr, json.dumps(j)[:400])
PYEOF
}

finish() {
  if [ "$fails" -gt 0 ]; then
    echo "$fails failure(s)"
    exit 1
  fi
  echo "ok"
}
