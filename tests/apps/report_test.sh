#!/usr/bin/env bash
# The study reports end to end: a tiny suite shaped like the trigger study (two generated 4-UAV
# formations under one trigger whose thresholds are varied over two values: 4 cells of 30 s)
# flown with --records; its report opened in headless Chromium (report_browser.py: no console
# error, the summary's rows, sorting by a click, a run's replay link opening its replay page; a
# screenshot saved as OUT_DIR/report_suite.png); a comparison's and a sweep's reports likewise;
# --no-report writes the same JSON and no page; a file at the report's place that is no report
# is refused before anything is flown. Chromium missing is a failure (scripts/bootstrap).
# Usage: report_test.sh ETDMPC_BINARY SOURCE_DIR OUT_DIR
set -u
etdmpc=$(realpath "$1")
src=$2
out_dir=$3
source "$(dirname "$0")/../test_support.sh"
browser="/usr/bin/python3 $src/tests/apps/report_browser.py"
mkdir -p "$out_dir"

cat > "$work/suite.json" <<'JSON'
{"schema": "etdmpc.suite/1", "name": "tiny-report", "description": "The report test's suite",
 "scenarios": [{"generate": {"agents": 4, "formation": ["wedge", "ring"], "topology": "ring",
                             "scatter": 100}}],
 "set": {"timing.duration_s": 30, "metrics": {"steady_after_s": 15},
         "solver": {"backend": "pso", "particles": 10, "iterations": 8}},
 "configurations": [{"label": "E3/E4/E6",
                     "set": {"trigger": {"policy": "event", "conditions": ["E3", "E4", "E6"]}},
                     "vary": {"trigger.eps_o": [10, 40], "trigger.eps_p": [15, 60]}}],
 "controllers": ["event"], "seeds": 1}
JSON
"$etdmpc" suite "$work/suite.json" --records "$work/records" --out "$work/tiny.jsonl" \
  > "$work/suite.out" 2>&1; rc=$?
check "suite exit code ($(tail -3 "$work/suite.out"))" test "$rc" = 0
check "suite writes the report beside the summary" test -s "$work/tiny.summary.html"
check "suite says so" grep -q "report: $work/tiny.summary.html (and 4 replay page(s))" \
  "$work/suite.out"
check "one record and its replay page per cell" \
  test "$(ls "$work"/records/*.json | wc -l)" = 4 -a "$(ls "$work"/records/*.json.html | wc -l)" = 4
check "the report loads nothing from the network" \
  bash -c "! grep -Eq '(src|href)=\"(https?:)?//' '$work/tiny.summary.html'"
$browser "$work/tiny.summary.html" "$work/tiny.summary.json" --replay \
  --screenshot "$out_dir/report_suite.png"; rc=$?
check "the suite's report in Chromium (report_browser.py)" test "$rc" = 0

# --no-report: the same summary, byte for byte, from the same cells, and no page.
cp "$work/tiny.jsonl" "$work/again.jsonl"
"$etdmpc" suite "$work/suite.json" --no-report --out "$work/again.jsonl" > /dev/null 2>&1
check "--no-report: the summary is the one written with the report" \
  cmp -s "$work/tiny.summary.json" "$work/again.summary.json"
check "--no-report: no page" test ! -e "$work/again.summary.html"

# A file at the report's place that is no report: refused before a cell is flown.
echo "my notes" > "$work/mine.summary.html"
expect_bad_input "suite onto a file that is no report" "$work/mine.jsonl" \
  "$etdmpc" suite "$work/suite.json" --out "$work/mine.jsonl"
check "the refusal names the fix" grep -q -- "--no-report" "$work/bad.err"
check "the file is kept" grep -q "my notes" "$work/mine.summary.html"

# A comparison and a sweep on one library problem.
mkdir -p "$work/fhocp"
cp "$src/data/fhocp/paper-example-1-distributed-a1-k000.json" "$work/fhocp/"
cat > "$work/compare.json" <<EOF2
{"schema": "etdmpc.compare/1", "name": "mini", "description": "report test",
 "problems": "$work/fhocp", "seeds": 1, "budget": {"evaluations": 200},
 "backends": [
   {"label": "pso 10x20", "solver": {"backend": "pso", "particles": 10, "iterations": 20}},
   {"label": "nlopt LD_LBFGS", "solver": {"backend": "nlopt", "algorithm": "LD_LBFGS"}}]}
EOF2
"$etdmpc" compare "$work/compare.json" --no-closed-loop --out "$work/cmp.json" > /dev/null 2>&1
check "compare writes its report" test -s "$work/cmp.html"
$browser "$work/cmp.html" "$work/cmp.json"; rc=$?
check "the comparison's report in Chromium" test "$rc" = 0
cat > "$work/sweep.json" <<EOF2
{"schema": "etdmpc.sweep/1", "name": "mini", "problems": "$work/fhocp", "seeds": 1,
 "grid": {"particles": [6, 12], "iterations": [3, 6], "inertia": [0.7298],
          "cognitive": [1.49618], "social": [1.49618]}}
EOF2
"$etdmpc" sweep "$work/sweep.json" --out "$work/sweep.jsonl" > "$work/sweep.out" 2>&1; rc=$?
check "sweep exit code ($(tail -2 "$work/sweep.out"))" test "$rc" = 0
check "sweep writes its report" test -s "$work/sweep.summary.html"
$browser "$work/sweep.summary.html" "$work/sweep.summary.json"; rc=$?
check "the sweep's report in Chromium" test "$rc" = 0
cp "$work/sweep.jsonl" "$work/sweep-again.jsonl"
"$etdmpc" sweep "$work/sweep.json" --no-report --out "$work/sweep-again.jsonl" > /dev/null 2>&1
check "sweep --no-report: the same summary" \
  cmp -s "$work/sweep.summary.json" "$work/sweep-again.summary.json"
check "sweep --no-report: no page" test ! -e "$work/sweep-again.summary.html"

echo "$passes passed, $failures failed"
test "$failures" = 0
