#!/usr/bin/env bash
# etdmpc export --mcap read by the reference reader: a short generated flight of four UAVs past a
# zone exported to MCAP, then read by @mcap/core (tools/mcap-check/check.mjs: stream and indexed
# readers, CRCs, every message JSON and valid against its embedded schema) against the numbers
# /usr/bin/python3 works out of the record (instants, times, UAVs, zones, solves per instant).
# Then the refusals: anything but a run record, both outputs or none, a file in the way.
# node and npm missing, or an npm registry out of reach, is a failure, not a skip:
# scripts/bootstrap installs node and npm, and this test installs @mcap/core from the committed
# lockfile (npm ci in tools/mcap-check).
# Usage: mcap_test.sh ETDMPC_BINARY SOURCE_DIR
set -u
etdmpc=$(realpath "$1")
src=$(realpath "$2")
source "$(dirname "$0")/../test_support.sh"
py() { /usr/bin/python3 -c "$@"; }
ex() { "$etdmpc" export "$@"; }

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "FAILED: node and npm are needed (Debian packages nodejs and npm: run scripts/bootstrap)"
  exit 1
fi
if ! (cd "$src/tools/mcap-check" && npm ci --no-audit --no-fund --loglevel=error) \
    > "$work/npm.log" 2>&1; then
  cat "$work/npm.log"
  echo "FAILED: npm ci in tools/mcap-check could not install @mcap/core from the lockfile" \
    "(is the npm registry reachable?)"
  exit 1
fi

"$etdmpc" generate --agents 4 --formation wedge --topology knn:2 --zones 1 \
  --zone-placement on-route --seed 3 --out "$work/flight.json" >/dev/null
"$etdmpc" run "$work/flight.json" --set timing.duration_s=30 --out "$work/r.json" >/dev/null
check "a record to export" test -s "$work/r.json"

ex "$work/r.json" --mcap "$work/r.mcap" > "$work/export.out"; rc=$?
check "export exit code" test "$rc" = 0
check "export says what it wrote" \
  grep -q 'r.mcap: 242 message(s) on 6 topics, 4 UAV(s) over 60 instants (.* MB) from' \
  "$work/export.out"
check "the file begins with the MCAP magic" \
  test "$(head -c 8 "$work/r.mcap" | od -An -tx1 | tr -d ' \n')" = 894d434150300d0a

# What the record says, worked out here, not by etdmpc.
py "import json
r = json.load(open('$work/r.json'))
steps = [a['steps'] for a in r['agents']]
json.dump({'record': 'r.json',
           'times_ns': [str(round(s['t'] * 1e9)) for s in steps[0]],
           'uavs': len(steps), 'zones': len(r['scenario']['zones']),
           'solves_total': [sum(1 for a in steps if a[k]['solved']) for k in range(len(steps[0]))]},
          open('$work/expected.json', 'w'))"
node "$src/tools/mcap-check/check.mjs" "$work/r.mcap" "$work/expected.json"; rc=$?
check "@mcap/core reads it as the record says (check.mjs)" test "$rc" = 0

# The checker can fail: a message count it does not expect, and a byte flipped inside a chunk.
py "import json; e = json.load(open('$work/expected.json')); e['times_ns'].pop()
json.dump(e, open('$work/wrong.json', 'w'))"
node "$src/tools/mcap-check/check.mjs" "$work/r.mcap" "$work/wrong.json" > "$work/wrong.out"; rc=$?
check "check.mjs refuses other counts" test "$rc" = 1
check "check.mjs says why" \
  grep -q 'FAILED: /uavs: 60 messages, not one per instant' "$work/wrong.out"
py "b = bytearray(open('$work/r.mcap', 'rb').read()); i = b.find(b'\"frame_id\":\"world\"')
assert i > 0; b[i + 13] ^= 1; open('$work/flipped.mcap', 'wb').write(b)"
node "$src/tools/mcap-check/check.mjs" "$work/flipped.mcap" "$work/expected.json" >/dev/null 2>&1
rc=$?
check "check.mjs refuses a byte flipped in a chunk (CRC)" test "$rc" != 0

# Written again over its own export: the same bytes (the same record gives the same file).
cp "$work/r.mcap" "$work/first.mcap"
ex "$work/r.json" --mcap "$work/r.mcap" >/dev/null; rc=$?
check "an export of the same record is replaced" test "$rc" = 0
check "... by the same bytes" cmp -s "$work/r.mcap" "$work/first.mcap"

# Bad input: one line naming the file and what is wrong, exit 2, nothing written.
printf '%s\n' '{"schema":"etdmpc.suite/1","spec":{"digest":"ab"},"cell":0}' \
  '{"schema":"etdmpc.suite/1","spec":{"digest":"ab"},"cell":1}' > "$work/cells.jsonl"
expect_bad_input "cells file" "$work/cells.mcap" ex "$work/cells.jsonl" --mcap "$work/cells.mcap"
check "cells file: says so" grep -q 'cells.jsonl: is a cells file (JSON Lines), not a run record' \
  "$work/bad.err"
head -c 3000 "$work/r.json" > "$work/truncated.json"
expect_bad_input "truncated record" "$work/t.mcap" ex "$work/truncated.json" --mcap "$work/t.mcap"
check "truncated record: malformed JSON in the file" \
  grep -q 'truncated.json.*malformed JSON' "$work/bad.err"
sed 's/"etdmpc.run\/2"/"etdmpc.run\/0"/' "$work/r.json" > "$work/old.json"
expect_bad_input "a schema it cannot show" "$work/old.mcap" \
  ex "$work/old.json" --mcap "$work/old.mcap"
check "a schema it cannot show: names it" \
  grep -q 'old.json: schema: expected a run record (etdmpc.run/2 or /1), got .*"etdmpc.run/0"' \
  "$work/bad.err"
printf '{"schema": "etdmpc.compare/1", "backends": []}\n' > "$work/compare.json"
expect_bad_input "a comparison" "$work/c.mcap" ex "$work/compare.json" --mcap "$work/c.mcap"
py "import json; d = json.load(open('$work/r.json')); d['agents'][1]['steps'][2]['t'] = -1
json.dump(d, open('$work/bad-t.json', 'w'))"
expect_bad_input "a broken instant" "$work/b.mcap" ex "$work/bad-t.json" --mcap "$work/b.mcap"
check "a broken instant: names the field" \
  grep -q "bad-t.json: agents\[1\].steps\[2\].t" "$work/bad.err"
expect_bad_input "--csv and --mcap" "$work/both.mcap" \
  ex "$work/r.json" --csv "$work/both.csv" --mcap "$work/both.mcap"
check "--csv and --mcap: says one a call" grep -q -- '--mcap: cannot go with --csv' "$work/bad.err"
check "--csv and --mcap: no CSV either" test ! -e "$work/both.csv"
expect_bad_input "no output" "$work/none" ex "$work/r.json"
check "no output: names both" \
  grep -q -- '--csv: missing: give --csv FILE.csv or --mcap FILE.mcap' "$work/bad.err"
expect_bad_input "--mcap a device" "$work/none" ex "$work/r.json" --mcap /dev/null
cp "$work/r.json" "$work/r-copy.json"
expect_bad_input "the record as --mcap" "$work/none" ex "$work/r.json" --mcap "$work/r-copy.json"
check "the record as --mcap: left as it was" cmp -s "$work/r.json" "$work/r-copy.json"
check "the record as --mcap: says --force" \
  grep -q -- '--mcap: .*r-copy.json is not an MCAP export of r.json; .*--force' "$work/bad.err"
cp "$work/r.json" "$work/other.json"
ex "$work/other.json" --mcap "$work/other.mcap" >/dev/null
expect_bad_input "an export of another record" "$work/none" \
  ex "$work/r.json" --mcap "$work/other.mcap"
ex "$work/r.json" --mcap "$work/other.mcap" --force >/dev/null; rc=$?
check "--force replaces it" test "$rc" = 0
check "--force: now the export of r.json" cmp -s "$work/other.mcap" "$work/r.mcap"
check "no temporaries left" test -z "$(find "$work" -name '*.tmp.*')"

echo "$passes passed, $failures failed"
test "$failures" = 0
