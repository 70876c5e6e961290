# Shared by the CLI end-to-end scripts (sourced): a scratch folder removed on exit, pass/fail
# counters and `check NAME EXPECTED_EXIT COMMAND...` (stdout/stderr of the last command kept in
# $tmp/out and $tmp/err). Close a script with `finish`, which prints "N passed, N failed".
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0

check() {  # check NAME EXPECTED_EXIT COMMAND...
  local name=$1 expected=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local code=$?
  if [ "$code" -eq "$expected" ]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $name: exit $code, expected $expected: $*" >&2
    sed 's/^/  stderr: /' "$tmp/err" | head -5 >&2
  fi
}

finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
