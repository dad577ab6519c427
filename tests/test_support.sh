# Sourced by the shell tests (tests/apps/cli_test.sh, tests/tools/*.sh): a scratch folder $work
# removed at exit, and check NAME CONDITION..., which counts passes and failures and names each
# failure; expect_bad_input LABEL OUT COMMAND... checks the house rule for bad input. A test
# ends with: echo "$passes passed, $failures failed"; test "$failures" = 0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAILED: $name"; failures=$((failures + 1)); fi
}
expect_bad_input() {  # expect_bad_input LABEL OUT COMMAND...: exit 2, one "error:" line, no OUT
  local label=$1 out=$2; shift 2
  "$@" > "$work/bad.out" 2> "$work/bad.err"; local rc=$?
  check "$label: exit code 2 (got $rc)" test "$rc" = 2
  check "$label: one line" test "$(wc -l < "$work/bad.err")" = 1
  check "$label: says error" grep -q '^error: ' "$work/bad.err"
  check "$label: writes nothing" test ! -e "$out"
}
