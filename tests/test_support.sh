# Sourced by the shell tests (tests/apps/cli_test.sh, tests/tools/*.sh): a scratch folder $work
# removed at exit, and check NAME CONDITION..., which counts passes and failures and names each
# failure. A test ends with: echo "$passes passed, $failures failed"; test "$failures" = 0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAILED: $name"; failures=$((failures + 1)); fi
}
