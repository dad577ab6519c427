#!/usr/bin/env bash
# End-to-end checks of the benchmark formats: a small comparison whose "problems" are glob
# patterns writes IOHprofiler data that agree with its JSON result; compare --figures draws the
# profiles; etdmpc export turns a run record, a cells file and the comparison into CSV that
# Python's csv module reads back with the values of the JSON. Bad input: one line, exit code 2,
# nothing written.
# Usage: formats_test.sh ETDMPC_BINARY SOURCE_DIR
set -u
etdmpc=$1
src=$2
python=/usr/bin/python3
source "$(dirname "$0")/../test_support.sh"
py() { "$python" -c "$1"; }

# --- compare with glob patterns: 2 backends, 3 problems (two patterns, one overlapping), 2 seeds
mkdir -p "$work/study/lib"
cp "$src/data/fhocp/paper-example-1-distributed-a1-k000.json" \
   "$src/data/fhocp/paper-example-1-distributed-a1-k001.json" \
   "$src/data/fhocp/paper-example-3-event-a1-k105.json" "$work/study/lib/"
cat > "$work/study/spec.json" <<EOF
{"schema": "etdmpc.compare/1", "name": "fmt", "description": "formats test",
 "problems": ["lib/paper-example-1-*.json", "lib/*-k105.json", "lib/paper-example-1-distributed-a1-k000.json"],
 "seeds": 2, "budget": {"evaluations": 400},
 "backends": [
   {"label": "pso 10x40", "solver": {"backend": "pso", "particles": 10, "iterations": 40}},
   {"label": "nlopt LD_LBFGS", "solver": {"backend": "nlopt", "algorithm": "LD_LBFGS"}}]}
EOF
"$etdmpc" compare "$work/study/spec.json" --no-closed-loop --out "$work/cmp.json" \
  --figures "$work/figs" > "$work/cmp.out" 2>/dev/null; rc=$?
check "compare exit code" test "$rc" = 0
check "compare prints the timing table" grep -q '^Shifted geometric means' "$work/cmp.out"
check "compare prints the claims table" grep -q '^| backend | claims success' "$work/cmp.out"
check "three problems, each once, ids by name" py "
import json; r = json.load(open('$work/cmp.json'))
names = [p['name'] for p in r['problems']]
assert names == sorted(names) and len(names) == 3, names
assert [p['function_id'] for p in r['problems']] == [1, 2, 3]"
check "IOH data agree with the result" py "
import json, os, re
r = json.load(open('$work/cmp.json'))
root = '$work/cmp-ioh'
folders = sorted(os.listdir(root))
assert folders == ['nlopt_LD_LBFGS', 'pso_10x40'], folders
for b in r['backends']:
    folder = os.path.join(root, b['label'].replace(' ', '_'))
    for p, meta in zip(b['problems'], r['problems']):
        stem = 'f%d_%s' % (meta['function_id'], meta['name'])
        info = open(os.path.join(folder, 'IOHprofiler_%s.info' % stem)).read().splitlines()
        assert info[0].startswith(\"suite = 'etdmpc-fhocp', funcId = %d,\" % meta['function_id']), info[0]
        assert 'DIM = %d' % meta['dimension'] in info[0] and \"algId = '%s'\" % b['label'] in info[0]
        assert info[1] == '%'
        dat_rel = 'data_%s/IOHprofiler_f%d_DIM%d.dat' % (stem, meta['function_id'], meta['dimension'])
        parts = info[2].split(', ')
        assert parts[0] == dat_rel and len(parts) == 1 + len(p['runs']), info[2]
        blocks = open(os.path.join(folder, dat_rel)).read().split('\"function evaluation\" \"current f(x)\" \"best-so-far f(x)\"\n')[1:]
        assert len(blocks) == len(p['runs'])
        for run, block, summary in zip(p['runs'], blocks, parts[1:]):
            rows = [line.split() for line in block.strip().splitlines()]
            # ends at the run's last evaluation, best so far never increases
            assert int(rows[-1][0]) == run['evaluations'], (rows[-1], run['evaluations'])
            best = [float(x[2]) for x in rows]
            assert all(a >= b for a, b in zip(best, best[1:]))
            assert summary == '1:%d|%+.5e' % (run['evaluations'], best[-1]) or summary.endswith('|Inf')
            if run['gap'] is not None:
                assert abs(best[-1] - run['gap']) <= 1e-9 * max(1.0, abs(run['gap'])), (best[-1], run['gap'])"
check "long CSV has the IOH columns" py "
import csv
rows = list(csv.DictReader(open('$work/cmp-ioh.csv', newline='')))
assert list(rows[0]) == ['evaluation', 'best_so_far', 'function_id', 'function_name',
                         'algorithm_id', 'dimension', 'run_id', 'seed'], list(rows[0])
assert {r['algorithm_id'] for r in rows} == {'pso 10x40', 'nlopt LD_LBFGS'}
assert {r['run_id'] for r in rows} == {'1', '2'}"
for name in fmt_ecdf_evaluations fmt_ecdf_seconds fmt_performance_profiles fmt_data_profiles \
            fmt_data_profiles_gap; do
  check "figure $name.png" test -s "$work/figs/$name.png"
done
check "timing tiers are consistent" py "
import json; r = json.load(open('$work/cmp.json'))
for b in r['backends']:
    t = b['summary']['shifted_geometric_mean']
    assert [x['tier'] for x in t] == [1e-3, 1e-6, 1e-9]
    # a tighter tier is solved no more often
    assert t[0]['solved'] >= t[1]['solved'] >= t[2]['solved']
    c = b['summary']['claims']
    assert sum(c[k]['runs'] for k in ('success', 'budget', 'failure')) == b['summary']['runs']"

# --- problem patterns that match nothing are refused, naming the resolved pattern --------------
sed 's#"lib/\*-k105.json"#"lib/nothing-*.json"#' "$work/study/spec.json" > "$work/study/bad.json"
expect_bad_input "compare with an empty pattern" "$work/bad-cmp.json" \
  "$etdmpc" compare "$work/study/bad.json" --no-closed-loop --out "$work/bad-cmp.json"
check "the error names the field and the resolved pattern" \
  grep -q "bad.json.problems\[1\]: the pattern $work/study/lib/nothing-\*.json matches no" \
  "$work/bad.err"

# --- compare --figures with a missing interpreter: refused before anything is solved -------------
expect_bad_input "compare --figures without python" "$work/nopy.json" \
  "$etdmpc" compare "$work/study/spec.json" --no-closed-loop --out "$work/nopy.json" \
  --figures "$work/nopy-figs" --python "$work/no-python"
check "compare --figures names --python" grep -q '^error: --python: ' "$work/bad.err"
check "compare --figures without python writes no IOH data" test ! -e "$work/nopy-ioh"

# --- export: the comparison ----------------------------------------------------------------------
"$etdmpc" export "$work/cmp.json" --csv "$work/cmp.csv" > /dev/null; rc=$?
check "export compare exit code" test "$rc" = 0
check "compare CSV: one row per run, values as in the JSON" py "
import csv, json
r = json.load(open('$work/cmp.json'))
rows = list(csv.DictReader(open('$work/cmp.csv', newline='')))
assert len(rows) == 2 * 3 * 2, len(rows)
runs = {(b['label'], p['problem'], str(x['seed'])): x for b in r['backends'] for p in b['problems'] for x in p['runs']}
for row in rows:
    x = runs[(row['backend'], row['problem'], row['seed'])]
    assert row['status'] == x['status'] and int(row['evaluations']) == x['evaluations']
    assert (row['gap'] == '') == (x['gap'] is None)
    if x['gap'] is not None: assert float(row['gap']) == x['gap']
    hit = x['to_target'][0]
    assert row['evaluations_to_0.01'] == ('' if hit is None else str(hit['evaluations']))"

# --- export: a run record --------------------------------------------------------------------------
"$etdmpc" run "$src/data/scenarios/paper-example-1.json" --set timing.duration_s=3 \
  --solver '{"backend":"pso","particles":6,"iterations":4}' --out "$work/run.json" > /dev/null
"$etdmpc" export "$work/run.json" --csv "$work/run.csv" > /dev/null; rc=$?
check "export run exit code" test "$rc" = 0
check "run CSV: one row per (instant, agent), fields flattened" py "
import csv, json
r = json.load(open('$work/run.json'))
rows = list(csv.DictReader(open('$work/run.csv', newline='')))
agents = r['agents']
assert len(rows) == sum(len(a['steps']) for a in agents), len(rows)
for c in ('step', 'agent', 't', 'state.0', 'state.3', 'control.1', 'solved', 'solver.status'):
    assert c in rows[0], c
k = 1; a = agents[1]; row = rows[k * len(agents) + 1]
assert row['agent'] == str(a['id']) and float(row['t']) == a['steps'][k]['t']
assert float(row['state.2']) == a['steps'][k]['state'][2]
assert row['solver.status'] == a['steps'][k]['solver']['status']"

# --- export: a cells file (two sweep lines, written out of order) ---------------------------------
printf '%s\n' \
  '{"schema":"etdmpc.sweep/1","spec":{"digest":"abc","name":"s"},"cell":1,"settings":{"backend":"pso","particles":20},"library":{"median_gap":0.5}}' \
  '{"schema":"etdmpc.sweep/1","spec":{"digest":"abc","name":"s"},"cell":0,"settings":{"backend":"pso","particles":10},"library":{"median_gap":0.25}}' \
  > "$work/cells.jsonl"
"$etdmpc" export "$work/cells.jsonl" --csv "$work/cells.csv" > /dev/null; rc=$?
check "export cells exit code" test "$rc" = 0
check "cells CSV: one row per cell in cell order, dotted names" py "
import csv
rows = list(csv.DictReader(open('$work/cells.csv', newline='')))
assert [r['cell'] for r in rows] == ['0', '1']
assert rows[0]['settings.particles'] == '10' and rows[1]['library.median_gap'] == '0.5'"
echo '{"schema": "etdmpc.scale-result/1"}' > "$work/scale.json"
expect_bad_input "export of another schema" "$work/scale.csv" \
  "$etdmpc" export "$work/scale.json" --csv "$work/scale.csv"

echo "$passes passed, $failures failed"
test "$failures" = 0
