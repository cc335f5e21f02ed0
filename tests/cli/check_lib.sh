# The CLI tests' harness, sourced after BIN is set: a temporary folder $T
# removed at exit, check "description" command... counting what passes, and
# finish printing the counts (its status fails the test on any failure).
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
passed=0
failed=0
check() {  # check "description" command...
  local what=$1
  shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $what" >&2; fi
}
finish() {
  echo "$passed passed, $failed failed"
  test "$failed" -eq 0
}
