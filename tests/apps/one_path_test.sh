#!/usr/bin/env bash
# The one validation path: for every scenario `etdmpc validate` refuses (a corpus of bad scenarios,
# each a different rule: readers, rules across fields, the trigger, the solver, the start), every
# other command that takes a scenario refuses the same input with the same line, before it prints
# or writes anything: run and solve word for word, Python's Scenario.load with the same text, and
# the studies (suite, compare, sweep) with the same "<field>: <reason>" after their spec's prefix.
# Usage: one_path_test.sh ETDMPC_BINARY SOURCE_DIR [PYTHON_MODULE_DIR]
set -u
etdmpc=$(realpath "$1")
src=$2
pymodule=${3:-}
source "$(dirname "$0")/../test_support.sh"
ex1="$src/data/scenarios/paper-example-1.json"

# The corpus: paper-example-1 with one thing wrong, written as files (the studies take files).
/usr/bin/python3 - "$ex1" "$work" <<'EOF'
import copy, json, sys
base = json.load(open(sys.argv[1]))
out = sys.argv[2]
lost = [{"agent": a["id"], "at_s": 0, "kind": "lost"} for a in base["agents"]]
cases = {
    # a speed no UAV can keep up with (the reference trajectory once refused it internally)
    "reference-too-fast": {"reference": {"type": "arcs", "start": [0, 0], "velocity": [1e200, 0],
                                         "turns": []}},
    # rules across fields: the controller against the faults, the faults against the flight
    "centralized-faults": {"controller": "centralized",
                           "faults": [{"agent": 1, "at_s": 1, "kind": "silent"}]},
    "everyone-lost": {"faults": lost},
    # the trigger, which only the loop reads
    "unknown-condition": {"trigger": {"policy": "event", "conditions": ["st"]}},
    "always-with-cap": {"trigger": {"policy": "always", "max_solves": 2}},
    "dyn-without-lambda": {"trigger": {"policy": "event", "conditions": ["E3-dyn"], "eps_p": 30}},
    "st-with-lookahead": {"trigger": {"policy": "event", "conditions": ["ST"],
                                      "lookahead_periods": 2}},
    "negative-lookahead": {"trigger": {"policy": "event", "conditions": ["E3-ahead"],
                                       "eps_p": 30, "lookahead_periods": -1}},
    # the solver
    "unknown-backend": {"solver": {"backend": "psoo"}},
    # a reader's rule
    "negative-seed": {"seed": -3},
}
for name, change in cases.items():
    s = copy.deepcopy(base)
    s.update(change)
    s.pop("variants", None)  # a variant is a scenario of its own; this corpus is about the base
    json.dump(s, open(f"{out}/bad-{name}.json", "w"), indent=1)
print(" ".join(cases))
EOF

# A study spec of each kind around one scenario file. The suite flies the controllers it names,
# so it names the file's own.
suite_spec() {
  local controller
  controller=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["controller"])' "$1")
  printf '{"schema": "etdmpc.suite/1", "name": "one-path", "scenarios": [{"file": "%s"}],
   "configurations": [{"label": "as-is", "set": {}}], "controllers": ["%s"], "seeds": [1]}' \
    "$1" "$controller"
}
compare_spec() {
  printf '{"schema": "etdmpc.compare/1", "name": "one-path", "problems": "%s",
   "seeds": 1, "budget": {"evaluations": 100},
   "backends": [{"label": "pso", "solver": {"backend": "pso", "particles": 5, "iterations": 20}}],
   "closed_loop": {"runs": [{"scenario": "%s"}]}}' "$src/data/fhocp" "$1"
}
sweep_spec() {
  printf '{"schema": "etdmpc.sweep/1", "name": "one-path",
   "grid": {"particles": [5], "iterations": [5]}, "seeds": 1,
   "closed_loop": {"scenario": "%s"}}' "$1"
}

one_line() { test "$(wc -l < "$1")" = 1 && grep -q '^error: ' "$1"; }

for f in "$work"/bad-*.json; do
  name=$(basename "$f" .json)
  "$etdmpc" validate "$f" > /dev/null 2> "$work/validate.err"; rc=$?
  check "$name: validate refuses (exit 2)" test "$rc" = 2
  check "$name: validate says one line" one_line "$work/validate.err"
  line=$(cat "$work/validate.err")
  reason=${line#"error: $f: "}  # "<field>: <reason>"
  check "$name: validate names the file" test "$reason" != "$line"

  expect_bad_input "$name: run" "$work/run.json" "$etdmpc" run "$f" --out "$work/run.json"
  check "$name: run says what validate says" test "$(cat "$work/bad.err")" = "$line"
  expect_bad_input "$name: solve" "$work/none" "$etdmpc" solve "$f" --agent 1
  check "$name: solve says what validate says" test "$(cat "$work/bad.err")" = "$line"
  check "$name: solve prints nothing" test ! -s "$work/bad.out"

  for study in suite compare sweep; do
    "${study}_spec" "$f" > "$work/$study.json"
    out="$work/$study-out"
    rm -rf "$out"
    expect_bad_input "$name: $study" "$out" "$etdmpc" "$study" "$work/$study.json" --out "$out"
    check "$name: $study says what validate says" grep -qF ": $reason" "$work/bad.err"
  done

  if [ -n "$pymodule" ]; then
    PYTHONPATH="$pymodule" /usr/bin/python3 - "$f" "${line#error: }" > "$work/py.out" 2>&1 <<'EOF'
import sys
import etdmpc
try:
    etdmpc.Scenario.load(sys.argv[1])
except etdmpc.InputError as e:
    sys.exit(0 if str(e) == sys.argv[2] else f"said {e!s}")
sys.exit("accepted")
EOF
    check "$name: Python's Scenario.load says what validate says ($(cat "$work/py.out"))" \
      test ! -s "$work/py.out"
  fi
done

echo "$passes passed, $failures failed"
test "$failures" = 0
