#!/usr/bin/env bash
# etdmpc view on bad input: a missing file, a cells file, a suite summary, truncated or malformed
# JSON, a record of a schema it cannot show, a record whose steps are broken. Each ends in one
# line naming the file and what is wrong, exit code 2, and no page written; then the --out rules
# (beside the record by default, a folder, no overwriting of another kind of file without --force).
# Usage: view_input_test.sh ETDMPC_BINARY SOURCE_DIR
set -u
etdmpc=$(realpath "$1")
src=$2
source "$(dirname "$0")/../test_support.sh"
py() { /usr/bin/python3 -c "$@"; }

"$etdmpc" generate --agents 3 --formation ring --topology ring --seed 2 --out "$work/s.json" >/dev/null
"$etdmpc" run "$work/s.json" --set timing.duration_s=2 --out "$work/r.json" >/dev/null
check "a record to spoil" test -s "$work/r.json"

expect_bad_input "missing file" "$work/none.json.html" "$etdmpc" view "$work/none.json"
check "missing file is named" grep -q 'none.json' "$work/bad.err"

printf '%s\n' '{"schema":"etdmpc.suite/1","spec":{"digest":"ab"},"cell":0}' \
  '{"schema":"etdmpc.suite/1","spec":{"digest":"ab"},"cell":1}' > "$work/cells.jsonl"
expect_bad_input "cells file" "$work/cells.jsonl.html" "$etdmpc" view "$work/cells.jsonl"
check "cells file: says so" grep -q 'cells.jsonl: is a cells file (JSON Lines), not a run record' \
  "$work/bad.err"

printf '{"schema": "etdmpc.suite-summary/1", "families": []}\n' > "$work/summary.json"
expect_bad_input "suite summary" "$work/summary.json.html" "$etdmpc" view "$work/summary.json"
check "suite summary: names the schema" \
  grep -q 'summary.json: schema: expected a run record (etdmpc.run/2 or /1), got schema "etdmpc.suite-summary/1"' \
  "$work/bad.err"

head -c 2000 "$work/r.json" > "$work/truncated.json"
expect_bad_input "truncated record" "$work/truncated.json.html" "$etdmpc" view "$work/truncated.json"
check "truncated record: malformed JSON in the file" grep -q 'truncated.json.*malformed JSON' "$work/bad.err"

printf '{"schema": "etdmpc.run/2", "agents": [,]}' > "$work/malformed.json"
expect_bad_input "malformed JSON" "$work/malformed.json.html" "$etdmpc" view "$work/malformed.json"
check "malformed JSON: says so" grep -q 'malformed.json.*malformed JSON' "$work/bad.err"

sed 's/"etdmpc.run\/2"/"etdmpc.run\/3"/' "$work/r.json" > "$work/future.json"
expect_bad_input "newer schema" "$work/future.json.html" "$etdmpc" view "$work/future.json"
check "newer schema: names it" grep -q 'future.json: schema: .*got schema "etdmpc.run/3"' "$work/bad.err"

py "import json; d = json.load(open('$work/r.json')); d['agents'][1]['steps'][2]['state'] = [1, 2]
json.dump(d, open('$work/short-state.json', 'w'))"
expect_bad_input "broken state" "$work/short-state.json.html" "$etdmpc" view "$work/short-state.json"
check "broken state: names the field" \
  grep -q 'short-state.json: agents\[1\].steps\[2\].state: expected \[px, py, theta, v\]' "$work/bad.err"

py "import json; d = json.load(open('$work/r.json')); del d['agents'][2]
json.dump(d, open('$work/two-agents.json', 'w'))"
expect_bad_input "an agent missing" "$work/two-agents.json.html" "$etdmpc" view "$work/two-agents.json"
check "an agent missing: says how many" \
  grep -q 'two-agents.json: agents: holds 2 UAV(s) but its scenario has 3' "$work/bad.err"

py "import json; d = json.load(open('$work/r.json')); d['scenario']['timing']['update_period_s'] = -1
json.dump(d, open('$work/bad-scenario.json', 'w'))"
expect_bad_input "bad scenario" "$work/bad-scenario.json.html" "$etdmpc" view "$work/bad-scenario.json"
check "bad scenario: names the field" \
  grep -q 'bad-scenario.json: scenario.timing.update_period_s' "$work/bad.err"

py "import json; d = json.load(open('$work/r.json')); d['summary']['messages'] = 'many'
json.dump(d, open('$work/bad-summary.json', 'w'))"
expect_bad_input "bad summary" "$work/bad-summary.json.html" "$etdmpc" view "$work/bad-summary.json"
check "bad summary: names the field" grep -q 'bad-summary.json: summary.messages' "$work/bad.err"

# The output rules. Default: beside the record; written again over its own page.
"$etdmpc" view "$work/r.json" >/dev/null; rc=$?
check "default output" test "$rc" = 0 -a -s "$work/r.json.html"
"$etdmpc" view "$work/r.json" >/dev/null; rc=$?
check "a page of the same record is replaced" test "$rc" = 0
mkdir "$work/pages"
"$etdmpc" view "$work/r.json" --out "$work/pages" >/dev/null; rc=$?
check "--out a folder: the default name inside it" test "$rc" = 0 -a -s "$work/pages/r.json.html"
echo "notes" > "$work/notes.html"
expect_bad_input "another kind of file" "$work/none" "$etdmpc" view "$work/r.json" --out "$work/notes.html"
check "another kind of file: left as it was" test "$(cat "$work/notes.html")" = notes
check "another kind of file: says --force" grep -q -- '--out: .*notes.html is not a replay of r.json; .*--force' "$work/bad.err"
cp "$work/r.json" "$work/r-copy.json"
expect_bad_input "the record as --out" "$work/none" "$etdmpc" view "$work/r.json" --out "$work/r-copy.json"
check "the record as --out: left as it was" cmp -s "$work/r.json" "$work/r-copy.json"
cp "$work/r.json" "$work/other.json"
"$etdmpc" view "$work/other.json" --out "$work/other-page.html" >/dev/null
expect_bad_input "a page of another record" "$work/none" "$etdmpc" view "$work/r.json" --out "$work/other-page.html"
"$etdmpc" view "$work/r.json" --out "$work/notes.html" --force >/dev/null; rc=$?
check "--force replaces it" test "$rc" = 0
check "--force writes a page" grep -q '<meta name="generator" content="etdmpc view">' "$work/notes.html"
# --data: the page's data as JSON, and then no page unless --out is given too.
mkdir "$work/data"
cp "$work/r.json" "$work/data/r.json"
"$etdmpc" view "$work/data/r.json" --data "$work/data/r.view.json" >/dev/null; rc=$?
check "--data: exit code 0" test "$rc" = 0
check "--data: the data, of this record" py "import json; d = json.load(open('$work/data/r.view.json'))
assert d['schema'] == 'etdmpc.view/1' and d['source'] == 'r.json'
assert len(d['times']) == len(json.load(open('$work/data/r.json'))['agents'][0]['steps'])"
check "--data alone: no page" test ! -e "$work/data/r.json.html"
"$etdmpc" view "$work/data/r.json" --data "$work/data/r.view.json" --out "$work/data" >/dev/null
check "--data and --out: both" test -s "$work/data/r.json.html" -a -s "$work/data/r.view.json"
echo "notes" > "$work/data/notes.json"
expect_bad_input "--data over another kind of file" "$work/none" \
  "$etdmpc" view "$work/data/r.json" --data "$work/data/notes.json"
check "--data over another kind of file: left as it was" test "$(cat "$work/data/notes.json")" = notes
check "--data over another kind of file: says --force" \
  grep -q -- '--data: .*notes.json is not the replay data of r.json; .*--force' "$work/bad.err"
check "no temporaries left" test -z "$(find "$work" -name '*.tmp.*')"

out=$("$etdmpc" view --help); rc=$?
check "--help" test "$rc" = 0
check "--help names the default output" grep -q '<RECORD>.html' <<<"$out"
check "--help points at the docs" grep -q 'docs/viewer.md' <<<"$out"

echo "$passes passed, $failures failed"
test "$failures" = 0
