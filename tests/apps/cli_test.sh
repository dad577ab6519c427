#!/usr/bin/env bash
# End-to-end checks of the etdmpc program as a user meets it: exit codes, one-line errors that name
# the field, no partial output on bad input, and the solve/run outputs.
# Usage: cli_test.sh ETDMPC_BINARY SOURCE_DIR
set -u
etdmpc=$(realpath "$1")  # absolute: some checks run from another folder
src=$2
source "$(dirname "$0")/../test_support.sh"
py() { /usr/bin/python3 -c "$@"; }
ex1="$src/data/scenarios/paper-example-1.json"

for f in "$src"/data/scenarios/*.json; do
  out=$("$etdmpc" validate "$f" 2>&1); rc=$?
  check "validate $(basename "$f")" test "$rc" = 0 -a "$out" = ok
done

# A misspelt field: exit 2, one line, naming the field and suggesting the fix.
sed 's/"alpha"/"alpah"/' "$ex1" > "$work/typo.json"
err=$("$etdmpc" validate "$work/typo.json" 2>&1); rc=$?
check "typo exit code" test "$rc" = 2
check "typo one line" test "$(printf '%s\n' "$err" | wc -l)" = 1
check "typo names the field" grep -q 'weights.alpah: unknown field; did you mean "alpha"' <<<"$err"

# Malformed JSON and an impossible value.
printf '{"name": "x",' > "$work/broken.json"
"$etdmpc" validate "$work/broken.json" 2>"$work/err"; rc=$?
check "malformed exit code" test "$rc" = 2
check "malformed message" grep -q 'malformed JSON' "$work/err"
"$etdmpc" validate "$ex1" --set 'agents[1].state.v=300' 2>"$work/err"; rc=$?
check "airspeed exit code" test "$rc" = 2
check "airspeed names the field" grep -q 'agents\[1\].state.v' "$work/err"
# A 30 000-character --set path: refused like any bad override (it once overflowed the stack).
long_path=$(printf 'a%.0s' $(seq 30000))
"$etdmpc" validate "$ex1" --set "$long_path=1" 2>"$work/err"; rc=$?
check "long --set path exit code" test "$rc" = 2
check "long --set path one line" test "$(wc -l < "$work/err")" = 1
check "long --set path says why" grep -q 'the path has 30000 characters; expected at most 1000' \
  "$work/err"

# A misspelt controller, in the scenario or in one of its variants: named, with the suggestion.
"$etdmpc" validate "$ex1" --set controller=distributd 2>"$work/err"; rc=$?
check "controller typo exit code" test "$rc" = 2
check "controller typo suggestion" \
  grep -q 'controller: unknown controller "distributd"; did you mean "distributed"?' "$work/err"
"$etdmpc" validate "$ex1" --set 'variants[2].controller=centralised' 2>"$work/err"; rc=$?
check "variant controller typo exit code" test "$rc" = 2
check "variant controller typo names the variant" \
  grep -q 'variants\[2\] (centralized): controller: .*did you mean "centralized"' "$work/err"

# A UAV that starts where no turn keeps it out of a zone: refused by validate (and run), with why.
"$etdmpc" validate "$src/data/scenarios/paper-example-3.json" --set 'agents[0].state.px=6000' \
  --set 'agents[0].state.py=-1850' --set 'agents[0].state.theta=0' 2>"$work/err"; rc=$?
check "unescapable start exit code" test "$rc" = 2
check "unescapable start names the agent" \
  grep -q 'agents\[0\].state: UAV 1 starts where even its hardest turn enters a no-fly zone' "$work/err"
"$etdmpc" run "$src/data/scenarios/paper-example-3.json" --set 'agents[0].state.px=6000' \
  --set 'agents[0].state.py=-1850' --set 'agents[0].state.theta=0' --out "$work/unsafe.json" \
  2>"$work/err"; rc=$?
check "unescapable start refused by run too" test "$rc" = 2 -a ! -e "$work/unsafe.json"

# Without the escape turn, a zone whose d_safe is too small to turn away in time is refused
# (naming the zone's d_safe and the fixes), or flown with a warning where the scenario asks.
ex3="$src/data/scenarios/paper-example-3.json"
"$etdmpc" validate "$ex3" --set 'safety={"avoidance":"off"}' --set 'zones[0].d_safe=1010' \
  2>"$work/err"; rc=$?
check "unsafe d_safe without the escape turn exit code" test "$rc" = 2
check "unsafe d_safe names the field and the fixes" \
  grep -q 'zones\[0\].d_safe: d_safe = 1010 m is less than the .* raise d_safe, set safety.avoidance' \
  "$work/err"
out=$("$etdmpc" validate "$ex3" --set 'safety={"avoidance":"off","unsafe_zones":"warn"}' \
  --set 'zones[0].d_safe=1010' 2>"$work/err"); rc=$?
check "unsafe d_safe with warn validates" test "$rc" = 0 -a "$out" = ok
check "unsafe d_safe with warn warns" grep -q '^warning: .*zones\[0\].d_safe: d_safe = 1010 m' "$work/err"
out=$("$etdmpc" validate "$ex3" --set 'zones[0].d_safe=1010' 2>&1); rc=$?
check "the escape turn makes any d_safe safe" test "$rc" = 0 -a "$out" = ok

# solve: the JSON result, and the default PSO improves on the zero plan.
"$etdmpc" solve "$ex1" --agent 1 > "$work/solve.json"; rc=$?
check "solve exit code" test "$rc" = 0
check "solve cost below zero-plan cost" py "
import json; r = json.load(open('$work/solve.json'))
assert {'cost','zero_plan_cost','evaluations','status','seconds','controls'} <= r.keys()
assert r['cost'] < r['zero_plan_cost'] and len(r['controls']) == 8 and r['evaluations'] == 4000"
"$etdmpc" solve "$ex1" --agent 9 2>"$work/err"; rc=$?
check "solve unknown agent" test "$rc" = 2

# run: bad trigger gets exit 2 and writes nothing; a short run writes a record.
"$etdmpc" run "$ex1" --trigger '{"policy":"event","conditions":["E3","E44"],"eps_p":30}' \
  --out "$work/bad.json" 2>"$work/err"; rc=$?
check "bad trigger exit code" test "$rc" = 2
check "bad trigger suggestion" grep -q 'did you mean "E4"' "$work/err"
check "bad trigger no file" test ! -e "$work/bad.json"
"$etdmpc" run "$ex1" --set timing.duration_s=5 --solver '{"backend":"pso","particles":8,"iterations":5}' \
  --out "$work/run.json" > "$work/stdout"; rc=$?
check "run exit code" test "$rc" = 0
check "run record" py "
import json; r = json.load(open('$work/run.json'))
assert r['schema'] == 'etdmpc.run/2' and len(r['agents']) == 3 and len(r['agents'][0]['steps']) == 10
assert r['summary']['solves'][0] >= 1 and r['controller'] == 'event'"
check "run leaves no temporary files" test "$(ls "$work" | grep -c tmp)" = 0

# The imperfect world from the command line: --set creates the blocks the file does not have; a
# bad setting is one line naming the field, exit 2, and no record.
"$etdmpc" run "$ex1" --set network.loss=1.5 --out "$work/lossy.json" 2>"$work/err"; rc=$?
check "bad loss exit code" test "$rc" = 2
check "bad loss one line naming the field" test "$(wc -l < "$work/err")" = 1 -a \
  "$(grep -c 'network.loss: 1.5 is outside \[0, 1\]' "$work/err")" = 1
check "bad loss no file" test ! -e "$work/lossy.json"
"$etdmpc" run "$ex1" --set 'faults=[{"agent": 7, "at_s": 5, "kind": "silent"}]' \
  --out "$work/fault.json" 2>"$work/err"; rc=$?
check "bad fault exit code" test "$rc" = 2
check "bad fault names the field" grep -q 'faults\[0\].agent: 7 is not the id of any UAV' "$work/err"
"$etdmpc" run "$ex1" --set timing.duration_s=5 --set network.loss=0.5 --set wind.speed_mps=10 \
  --set 'faults=[{"agent": 2, "at_s": 2, "kind": "silent"}]' \
  --solver '{"backend":"pso","particles":8,"iterations":5}' --out "$work/lossy.json" > /dev/null
rc=$?
check "lossy run exit code" test "$rc" = 0
check "lossy run record" py "
import json; r = json.load(open('$work/lossy.json'))
n = r['summary']['network']
assert r['scenario']['network']['loss'] == 0.5 and r['scenario']['wind']['speed_mps'] == 10
assert n['lost'] > 0 and n['delivered'] + n['lost'] == n['sent'] and n['sent'] == r['summary']['messages']
steps = r['agents'][1]['steps']
assert [s.get('fault', '') for s in steps] == [''] * 4 + ['silent'] * 6, steps
assert r['summary']['faults'] == [{'agent': 2, 'kind': 'silent', 'from_s': 2.0, 'happened': True}]"

# solve with the gradient backends: no higher cost than the default PSO (the issue's test).
pso_cost=$(py "import json; print(json.load(open('$work/solve.json'))['cost'])")
for spec in '{"backend":"nlopt","algorithm":"LD_LBFGS"}' '{"backend":"ipopt"}'; do
  "$etdmpc" solve "$ex1" --agent 1 --solver "$spec" > "$work/solve-gradient.json"; rc=$?
  check "solve $spec exit code" test "$rc" = 0
  check "solve $spec cost <= pso" py "
import json; r = json.load(open('$work/solve-gradient.json'))
assert r['status'] == 'converged' and r['gradient'] == 'discrete-adjoint', r
assert r['cost'] <= $pso_cost and r['max_violation'] <= 1e-6, (r['cost'], $pso_cost)"
done
"$etdmpc" solve "$ex1" --agent 1 --solver '{"backend":"nlopt","algorithm":"LD_LBFS"}' 2>"$work/err"; rc=$?
check "unknown nlopt algorithm exit code" test "$rc" = 2
check "unknown nlopt algorithm suggestion" grep -q 'did you mean "LD_LBFGS"' "$work/err"

# run --capture writes replayable FHOCPs; compare refuses a spec without a budget.
"$etdmpc" run "$ex1" --controller distributed --set timing.duration_s=1 \
  --solver '{"backend":"pso","particles":8,"iterations":5}' --capture "$work/fhocp" \
  --out "$work/run-capture.json" > /dev/null; rc=$?
check "capture exit code" test "$rc" = 0
check "capture files" test "$(ls "$work/fhocp" | wc -l)" = 6
printf '{"name":"x","problems":"%s","seeds":1,"backends":[{"label":"p","solver":{"backend":"pso"}}]}' \
  "$work/fhocp" > "$work/spec.json"
"$etdmpc" compare "$work/spec.json" --out "$work/compare.json" 2>"$work/err"; rc=$?
check "compare without budget exit code" test "$rc" = 2
check "compare without budget names the field" grep -q 'spec.json.budget' "$work/err"
check "compare without budget writes nothing" test ! -e "$work/compare.json"
sed -i 's/"seeds":1,/"seeds":1,"budget":{"evaluations":400},/' "$work/spec.json"
"$etdmpc" compare "$work/spec.json" --out "$work/compare.json" > "$work/stdout" 2>/dev/null; rc=$?
check "compare exit code" test "$rc" = 0
check "compare table" grep -q '^| p | ' "$work/stdout"
check "compare result" py "
import json; r = json.load(open('$work/compare.json'))
assert r['schema'] == 'etdmpc.compare/1' and len(r['problems']) == 6 and r['machine']['cpu']"

# fhocp eval: the default point is best_known, and its cost is the file's own, bit for bit; the
# gradient at the start agrees with central differences of the cost at x +- h e_i (several points
# in one --x), i the variable furthest inside its bounds.
fh1="$src/data/fhocp/paper-example-1-distributed-a1-k000.json"
fh3="$src/data/fhocp/paper-example-3-clearance-distributed-a1-k104.json"
"$etdmpc" fhocp eval "$fh1" > "$work/eval.json"; rc=$?
check "fhocp eval exit code" test "$rc" = 0
check "fhocp eval default point is best_known" py "
import json; r = json.load(open('$work/eval.json')); f = json.load(open('$fh1'))
assert r['point'] == 'best_known' and r['x'] == f['best_known']['x']
assert r['cost'] == f['best_known']['cost'] == r['best_known_cost'] and r['gap'] == 0
assert len(r['gradient']) == 16 and len(r['inequalities']['airspeed']) == 16
assert r['inequalities']['clearance'] == [] and r['max_violation'] == 0
t = r['cost_terms']; assert abs(sum(t.values()) - r['cost']) <= 1e-9 * r['cost']"
fd_index=$(py "
import json; f = json.load(open('$fh1')); x = f['start']; l = f['problem']['limits']
room = [(l['a_max'] if i % 2 == 0 else l['omega_max']) - abs(v) for i, v in enumerate(x)]
print(room.index(max(room)))")
py "
import json; f = json.load(open('$fh1')); x = f['start']; i = $fd_index
h = 1e-5 * (f['problem']['limits']['a_max'] if i % 2 == 0 else f['problem']['limits']['omega_max'])
json.dump({'h': h, 'points': [[v + h * (k == i) for k, v in enumerate(x)],
                              [v - h * (k == i) for k, v in enumerate(x)]]}, open('$work/fd.json', 'w'))
json.dump(json.load(open('$work/fd.json'))['points'], open('$work/pm.json', 'w'))"
"$etdmpc" fhocp eval "$fh1" --x start > "$work/eval-start.json"
"$etdmpc" fhocp eval "$fh1" --x @"$work/pm.json" > "$work/eval-pm.json"; rc=$?
check "fhocp eval several points exit code" test "$rc" = 0
check "fhocp eval gradient matches central differences" py "
import json; r = json.load(open('$work/eval-start.json')); p, m = json.load(open('$work/eval-pm.json'))
assert p['point'] == '$work/pm.json[0]' and m['point'] == '$work/pm.json[1]'
h = json.load(open('$work/fd.json'))['h']; g = r['gradient'][$fd_index]
fd = (p['cost'] - m['cost']) / (2 * h)
assert abs(fd - g) <= 1e-5 * abs(g), (fd, g)"
"$etdmpc" fhocp eval "$fh3" --x start > "$work/eval3.json"; rc=$?
check "fhocp eval clearance file" py "
import json; r = json.load(open('$work/eval3.json'))
assert r['point'] == 'start' and len(r['inequalities']['clearance']) == 40"
# Bad points: one line naming --x and what is wrong, exit 2, nothing on stdout.
expect_bad_x() {  # expect_bad_x LABEL PATTERN X
  "$etdmpc" fhocp eval "$fh1" --x "$3" > "$work/bad.out" 2> "$work/err"; local rc=$?
  check "fhocp eval $1 exit code" test "$rc" = 2
  check "fhocp eval $1 one line" test "$(wc -l < "$work/err")" = 1
  check "fhocp eval $1 message" grep -q "$2" "$work/err"
  check "fhocp eval $1 no output" test ! -s "$work/bad.out"
}
expect_bad_x "short --x" '^error: --x: expected 16 numbers .*, got 3$' '[0, 0, 0]'
expect_bad_x "--x outside the bounds" \
  '^error: --x\[3\]: 0.2 is outside the control bounds \[-0.15, 0.15\] of omega_1' \
  '[0,0,0,0.2,0,0,0,0,0,0,0,0,0,0,0,0]'
expect_bad_x "unknown --x name" '^error: --x: unknown point "best_knwon"; did you mean "best_known"' best_knwon

# fhocp solve: gap = (f - f_best) / |f_best| to the file's best known cost.
for spec in '{"backend":"nlopt","algorithm":"LD_SLSQP"}' '{"backend":"pso","particles":8,"iterations":5}'; do
  "$etdmpc" fhocp solve "$fh1" --solver "$spec" --seed 3 > "$work/fsolve.json"; rc=$?
  check "fhocp solve $spec exit code" test "$rc" = 0
  check "fhocp solve $spec gap" py "
import json; r = json.load(open('$work/fsolve.json')); f = json.load(open('$fh1'))
b = f['best_known']['cost']
assert r['best_known_cost'] == b and r['seed'] == 3 and r['start'] == 'warm'
assert abs(r['gap'] - (r['cost'] - b) / abs(b)) <= 1e-12 and r['gap'] > -1e-6
assert r['max_violation'] <= 1e-6 and len(r['x']) == 16 and r['evaluations'] > 0"
done
"$etdmpc" fhocp solve "$fh1" --solver '{"backend":"pso"}' --start cold 2>"$work/err"; rc=$?
check "fhocp solve bad --start exit code" test "$rc" = 2
check "fhocp solve bad --start names it" grep -q '^error: --start: expected warm' "$work/err"

# validate reads an FHOCP file as one (not as a scenario), with the same one-line errors.
out=$("$etdmpc" validate "$fh1" 2>&1); rc=$?
check "validate fhocp file" test "$rc" = 0 -a \
  "$out" = "ok: FHOCP paper-example-1-distributed-a1-k000, 16 variables, zone model paper-penalty"
sed 's/"alpha"/"alpah"/' "$fh1" > "$work/fhocp-typo.json"
"$etdmpc" validate "$work/fhocp-typo.json" 2>"$work/err"; rc=$?
check "validate fhocp typo exit code" test "$rc" = 2
check "validate fhocp typo names the field" \
  grep -q '^error: .*fhocp-typo.json.problem.weights.alpha: missing required field$' "$work/err"

# generate: a valid scenario, the same for the same seed; bad options exit 2 with no file.
"$etdmpc" generate --agents 12 --formation grid --topology knn:3 --zones 1 --seed 4 --out "$work/g1.json" >/dev/null
"$etdmpc" generate --agents 12 --formation grid --topology knn:3 --zones 1 --seed 4 --out "$work/g2.json" >/dev/null
check "generate validates" test "$("$etdmpc" validate "$work/g1.json" 2>&1)" = ok
check "generate is deterministic" cmp -s "$work/g1.json" "$work/g2.json"
"$etdmpc" generate --agents 1 --formation line --topology line --out "$work/g3.json" 2>"$work/err"; rc=$?
check "generate bad agents exit code" test "$rc" = 2
check "generate bad agents names the flag" grep -q -- '--agents' "$work/err"
check "generate bad agents writes nothing" test ! -e "$work/g3.json"

# scale: --help explains itself; a malformed spec exits 2 naming the field and writes nothing; a
# tiny study writes its result, with the centralized row skipped above its max_agents.
"$etdmpc" scale --help > "$work/stdout" 2>&1; rc=$?
check "scale --help exit code" test "$rc" = 0
check "scale --help explains per-agent time" grep -q 'per_agent_instant_us' "$work/stdout"
check "scale --help lists --max-agents" grep -q -- '--max-agents' "$work/stdout"
cat > "$work/scale.json" <<'EOF'
{"schema": "etdmpc.scale/1", "name": "tiny", "agents": [3, 4], "formation": "line",
 "topology": "knn:4", "duration": 3, "solver": {"backend": "pso", "particles": 8, "iterations": 5},
 "controllers": [{"label": "event", "controller": "event"},
                 {"label": "central", "controller": "centralized", "max_agents": 3}]}
EOF
sed 's/"agents": \[3, 4\]/"agents": [3, 1]/' "$work/scale.json" > "$work/scale-bad.json"
"$etdmpc" scale "$work/scale-bad.json" --out "$work/scale-bad-out.json" >/dev/null 2>"$work/err"; rc=$?
check "scale bad spec exit code" test "$rc" = 2
check "scale bad spec one line" test "$(wc -l < "$work/err")" = 1
check "scale bad spec names the field" grep -q '^error: .*scale-bad.json.agents\[1\]: ' "$work/err"
check "scale bad spec writes nothing" test ! -e "$work/scale-bad-out.json"
sed 's/"centralized"/"centralised"/' "$work/scale.json" > "$work/scale-bad.json"
"$etdmpc" scale "$work/scale-bad.json" --out "$work/scale-bad-out.json" >/dev/null 2>"$work/err"; rc=$?
check "scale unknown controller exit code" test "$rc" = 2
check "scale unknown controller suggestion" \
  grep -q 'controllers\[1\].controller: .*did you mean "centralized"' "$work/err"
check "scale unknown controller writes nothing" test ! -e "$work/scale-bad-out.json"

# suite: a tiny family flown, its table printed and its summary written; a bad spec writes nothing.
cat > "$work/suite.json" <<'EOF'
{"schema": "etdmpc.suite/1", "name": "mini",
 "scenarios": [{"generate": {"agents": 3, "formation": ["line", "ring"], "topology": "line"}}],
 "set": {"timing.duration_s": 3, "metrics": {"steady_after_s": 1},
         "solver": {"backend": "pso", "particles": 6, "iterations": 3}},
 "configurations": [{"label": "paper", "set": {"centroid_term": "paper"}}],
 "controllers": ["distributed", "event"]}
EOF
"$etdmpc" suite "$work/suite.json" --out "$work/suite.jsonl" > "$work/suite.out" 2>/dev/null; rc=$?
check "suite exit code" test "$rc" = 0
check "suite cells" test "$(wc -l < "$work/suite.jsonl")" = 4
check "suite table" grep -q '^| paper / event | 2 |' "$work/suite.out"
check "suite summary" py "
import json; s = json.load(open('$work/suite.summary.json'))
assert s['schema'] == 'etdmpc.suite-summary/1' and s['cells'] == 4 and not s['missing_cells']"
sed 's/"distributed", "event"/"distributed", "evnt"/' "$work/suite.json" > "$work/suite-bad.json"
"$etdmpc" suite "$work/suite-bad.json" --out "$work/suite-bad.jsonl" >/dev/null 2>"$work/err"; rc=$?
check "suite bad spec exit code" test "$rc" = 2
check "suite bad spec names the field" \
  grep -q 'suite-bad.json.controllers\[1\]: unknown controller "evnt"; did you mean "event"?' "$work/err"
check "suite bad spec writes nothing" test ! -e "$work/suite-bad.jsonl"
"$etdmpc" scale "$work/scale.json" --out "$work/scale-out.json" --threads 2 \
  --python /usr/bin/python3 > "$work/stdout" 2>"$work/scale-err"; rc=$?
check "scale exit code" test "$rc" = 0
check "scale table" grep -q '^| 4 | event | knn:3 | ' "$work/stdout"
check "scale result" py "
import json; r = json.load(open('$work/scale-out.json'))
assert r['schema'] == 'etdmpc.scale-result/2' and r['threads'] == 2 and r['machine']['cpu']
rows = {(x['agents'], x['label']): x for x in r['rows']}
assert set(rows) == {(3, 'event'), (4, 'event'), (3, 'central')}, rows.keys()
assert rows[(3, 'event')]['topology'] == 'knn:2' and rows[(4, 'event')]['max_hops'] >= 1
assert rows[(3, 'central')]['problem_solves'] == rows[(3, 'central')]['instants'] == 6
assert r['skipped'] == [{'agents': 4, 'label': 'central', 'controller': 'centralized',
                         'reason': 'N = 4 > max_agents = 3'}], r['skipped']"
check "scale leaves no temporary files" test "$(ls "$work" | grep -c tmp)" = 0
# --figure with an interpreter that has no matplotlib: refused before anything is flown.
"$etdmpc" scale "$work/scale.json" --out "$work/scale-nofig.json" --figure "$work/s.png" \
  --python /nonexistent/python3 >/dev/null 2>"$work/err"; rc=$?
check "scale bad --python exit code" test "$rc" = 2
check "scale bad --python names the flag" grep -q '^error: --python: ' "$work/err"
check "scale bad --python writes nothing" test ! -e "$work/scale-nofig.json" -a ! -e "$work/s.png"

# The parser's own errors read like the program's: one line, the field first, a suggestion for a
# misspelt option (among the options of the command being read) or command, exit code 2.
one_error() {  # one_error NAME PATTERN ARGS...: exit 2, exactly one line on stderr, matching PATTERN
  local name=$1 pattern=$2; shift 2
  "$etdmpc" "$@" >"$work/stdout" 2>"$work/err"; local rc=$?
  check "$name exit code" test "$rc" = 2
  check "$name one line" test "$(wc -l < "$work/err")" = 1
  check "$name message" grep -q -- "$pattern" "$work/err"
  check "$name prints nothing on stdout" test ! -s "$work/stdout"
}
one_error "unknown option" '^error: --threds: not an option of etdmpc sweep; did you mean --threads?$' \
  sweep "$ex1" --threds 2
one_error "unknown option of run" '^error: --captur: not an option of etdmpc run; did you mean --capture?$' \
  run "$ex1" --captur x
one_error "unknown option before the command" \
  '^error: --threds: not an option of etdmpc validate (see etdmpc validate --help)$' --threds validate "$ex1"
one_error "unknown command" '^error: swep: unknown command; did you mean sweep? (commands: ' swep "$ex1"
one_error "no command" '^error: a command is required: validate, solve, ' 
one_error "missing positional" '^error: SCENARIO is required (see etdmpc run --help)$' run
one_error "missing required option" '^error: --agent is required (see etdmpc solve --help)$' solve "$ex1"
one_error "bad conversion" '^error: --threads: "abc" is not a whole number (see etdmpc run --help)$' \
  run "$ex1" --threads abc
one_error "missing value" '^error: --threads: expected a whole number after it (see etdmpc run --help)$' \
  run "$ex1" --threads
one_error "missing file" '^error: SPEC: file does not exist: /nonexistent/spec.json' \
  compare /nonexistent/spec.json
one_error "stray argument" '^error: extra: unexpected argument of etdmpc validate (see etdmpc validate --help)$' \
  validate "$ex1" extra
"$etdmpc" --help >/dev/null 2>&1; rc=$?
check "--help exit code" test "$rc" = 0
"$etdmpc" run --help >"$work/stdout" 2>&1; rc=$?
check "run --help exit code" test "$rc" = 0 -a -s "$work/stdout"
out=$("$etdmpc" --version 2>&1); rc=$?
check "--version" test "$rc" = 0 -a -n "$out"

# Options that cannot change anything: one warning line each, and the command carries on.
fast=(--set timing.duration_s=1 --solver '{"backend":"pso","particles":8,"iterations":5}')
"$etdmpc" run "$ex1" "${fast[@]}" --capture-every 5 --out "$work/w1.json" >/dev/null 2>"$work/err"; rc=$?
check "--capture-every alone runs" test "$rc" = 0 -a -e "$work/w1.json"
check "--capture-every alone warns" \
  grep -qx 'warning: --capture-every has no effect without --capture' "$work/err"
"$etdmpc" run "$ex1" "${fast[@]}" --controller centralized --threads 2 \
  --trigger '{"policy":"event","conditions":["E3"],"eps_p":30}' --out "$work/w2.json" \
  >/dev/null 2>"$work/err"; rc=$?
check "--trigger with centralized runs" test "$rc" = 0 -a -e "$work/w2.json"
check "--trigger with centralized warns" grep -qx \
  'warning: --trigger has no effect with the centralized controller (only the event controller has a trigger)' \
  "$work/err"
check "--threads with centralized warns" \
  grep -q '^warning: --threads has no effect with the centralized controller' "$work/err"
"$etdmpc" generate --agents 3 --formation line --topology line --zone-placement beside \
  --out "$work/g0.json" >/dev/null 2>"$work/err"; rc=$?
check "--zone-placement without zones warns" test "$rc" = 0 -a \
  "$(cat "$work/err")" = 'warning: --zone-placement has no effect without zones (--zones 0)'
check "--python without --figure warns" \
  grep -qx 'warning: --python has no effect without --figure' "$work/scale-err"
# Bad input ends in one line, the error: a warning queued before it is not printed.
"$etdmpc" scale "$work/scale-bad.json" --python /usr/bin/python3 >/dev/null 2>"$work/err"
check "scale: a warning before the error is dropped" \
  test "$(wc -l < "$work/err")" = 1 -a "$(grep -c '^error: ' "$work/err")" = 1
"$etdmpc" reproduce --python /usr/bin/python3 --data /nonexistent >/dev/null 2>"$work/err"
check "reproduce: a warning before the error is dropped" \
  test "$(wc -l < "$work/err")" = 1 -a "$(grep -c '^error: ' "$work/err")" = 1

# Default names: the plain name when nothing is overridden, a hash of the arguments otherwise (the
# same arguments, the same name); a record of another run is never replaced without --force.
(
  cd "$work" || exit 1
  "$etdmpc" run "$ex1" "${fast[@]}" > "$work/stdout" 2>/dev/null || exit 1
  "$etdmpc" run "$ex1" "${fast[@]}" --seed 3 > "$work/stdout3" 2>/dev/null || exit 1
  "$etdmpc" run "$ex1" "${fast[@]}" > "$work/stdout-again" 2>"$work/err-again" || exit 1
)
check "default names ran" test $? = 0
first=$(sed -n 's/^record: //p' "$work/stdout")
third=$(sed -n 's/^record: //p' "$work/stdout3")
check "default name has a hash" grep -qE '^results/paper-example-1-event-[0-9a-f]{8}\.json$' <<<"$first"
check "another seed, another name" test -n "$third" -a "$first" != "$third" -a -e "$work/$third"
check "the same run, the same name" test "$(sed -n 's/^record: //p' "$work/stdout-again")" = "$first"
cp "$work/$first" "$work/keep.json"
"$etdmpc" run "$ex1" "${fast[@]}" --seed 3 --out "$work/$first" >/dev/null 2>"$work/err"; rc=$?
check "another run's record refused" test "$rc" = 2
check "another run's record refused says why" grep -qx \
  "error: --out: $work/$first holds the output of another run (its scenario differs at /seed); give another --out, or --force to replace it" \
  "$work/err"
check "another run's record kept" cmp -s "$work/$first" "$work/keep.json"
"$etdmpc" run "$ex1" "${fast[@]}" --seed 3 --out "$work/$first" --force >/dev/null 2>&1; rc=$?
check "--force replaces it" test "$rc" = 0 -a "$(cmp -s "$work/$first" "$work/keep.json"; echo $?)" = 1
printf 'not a record\n' > "$work/notes.json"
"$etdmpc" run "$ex1" "${fast[@]}" --out "$work/notes.json" >/dev/null 2>"$work/err"; rc=$?
check "a file that is no record is refused" test "$rc" = 2 -a "$(cat "$work/notes.json")" = 'not a record'
"$etdmpc" generate --agents 3 --formation line --topology line --seed 2 --out "$work/g0.json" \
  >/dev/null 2>"$work/err"; rc=$?
check "generate refuses another scenario" test "$rc" = 2
check "generate refusal names --out" grep -q '^error: --out: .*g0.json holds the output of another run' "$work/err"

mkdir -p "$work/repro"
cp "$work/keep.json" "$work/repro/table3-old.json"
"$etdmpc" reproduce --data "$src/data" --out "$work/repro" >/dev/null 2>"$work/err"; rc=$?
check "reproduce refuses a folder of other runs" test "$rc" = 2 -a ! -e "$work/repro/summary.json"
check "reproduce refusal names the record" \
  grep -q "^error: --out: $work/repro/table3-old.json holds the output of another run (its scenario is none of those of Tables 3-5" \
  "$work/err"
# From a folder that is no checkout and without --data, reproduce reads the shipped tables and
# scenarios (the refusal comes after reading them, before flying).
mkdir -p "$work/elsewhere"
(cd "$work/elsewhere" && "$etdmpc" reproduce --out "$work/repro" >/dev/null 2>"$work/err"); rc=$?
check "reproduce from elsewhere finds the shipped data" test "$rc" = 2
check "reproduce from elsewhere names the shipped scenarios" \
  grep -q "none of those of Tables 3-5 in .*data/scenarios/" "$work/err"
sed 's/"evaluations":400/"evaluations":800/' "$work/spec.json" > "$work/spec-800.json"
cp "$work/compare.json" "$work/compare-keep.json"
"$etdmpc" compare "$work/spec-800.json" --out "$work/compare.json" >/dev/null 2>"$work/err"; rc=$?
check "compare refuses another comparison's result" test "$rc" = 2
check "compare refusal says what differs" grep -q '(its spec differs at /budget/evaluations)' "$work/err"
check "compare result kept" cmp -s "$work/compare.json" "$work/compare-keep.json"

# Paths in a spec are resolved against the spec's folder, and errors show them resolved.
mkdir -p "$work/specs"
printf '{"name":"x","problems":"../nowhere","seeds":1,"budget":{"evaluations":400},"backends":[{"label":"p","solver":{"backend":"pso"}}]}' \
  > "$work/specs/spec.json"
one_error "spec path resolved" \
  "^error: $work/specs/spec.json.problems: $work/nowhere: no such file or folder .*paths in a spec are relative to its folder)\$" \
  compare "$work/specs/spec.json"
printf '{"schema": "etdmpc.suite/1", "name": "f", "scenarios": [{"file": "missing.json"}], "controllers": ["event"]}' \
  > "$work/specs/suite-file.json"
one_error "suite file path resolved" \
  "^error: $work/specs/suite-file.json.scenarios\[0\].file: $work/specs/missing.json: cannot open file" \
  suite "$work/specs/suite-file.json"
# --mpi outside mpirun or srun: with MPI built, that it needs a launcher; without, which packages
# to install. Either way one line, and no cells file.
mpi_refusal='^error: --mpi: \(this process was not started by mpirun or srun'
mpi_refusal+='\|this etdmpc was built without MPI; install Debian.s libopenmpi-dev\)'
one_error "--mpi outside a launcher" "$mpi_refusal" \
  suite "$work/suite.json" --out "$work/mpi-never.jsonl" --mpi
check "--mpi outside a launcher writes nothing" test ! -e "$work/mpi-never.jsonl"

# A resumed study says how much it found done; a terminal's progress line is ended before the
# summary.
"$etdmpc" suite "$work/suite.json" --out "$work/suite.jsonl" --threads 2 > /dev/null 2>"$work/err"; rc=$?
check "suite resumed exit code" test "$rc" = 0
check "suite resume notice" grep -qx "resuming: 4 of 4 cells already in $work/suite.jsonl" "$work/err"
check "suite --threads with nothing left warns" \
  grep -qx 'warning: --threads has no effect (no cell left to do)' "$work/err"
sed 's/"mini"/"mini2"/' "$work/suite.json" > "$work/suite2.json"
script -qec "'$etdmpc' suite '$work/suite2.json' --out '$work/suite2.jsonl' --stop-after 1" \
  /dev/null > "$work/tty.out"
check "progress line ended before the table" \
  py "
t = open('$work/tty.out', newline='').read()
line = t[t.rindex('cells 1/4'):]
assert line.split('\n', 1)[0].rstrip('\r ').endswith(' s'), repr(line[:80])
assert '\n| ' in line, repr(line[:200])"

# Terminal numbers: six significant digits at most, never a 17-digit rendering.
"$etdmpc" run "$src/data/scenarios/paper-example-3.json" --set timing.duration_s=2 \
  --solver '{"backend":"pso","particles":8,"iterations":5}' --out "$work/ex3.json" > "$work/stdout"
check "run summary numbers" py "
import re; t = open('$work/stdout').read()
assert 'least zone clearance per UAV (m): [' in t, t
long = [m for m in re.findall(r'\d+\.\d+', t) if len(m.replace('.', '').lstrip('0')) > 6]
assert not long, long"

# solve shows what the sentinels mean rather than the sentinels.
check "solve shows unlimited and unset" py "
import json; r = json.load(open('$work/solve.json'))['solver']
assert r['inertia_end'] == 'unset' and r['budget']['seconds'] == 'unlimited', r"

# Shipped files by bare name, from a folder that is no checkout; seed lists.
mkdir -p "$work/elsewhere"
out=$(cd "$work/elsewhere" && "$etdmpc" validate paper-example-3 2>&1); rc=$?
check "a shipped scenario by bare name" test "$rc" = 0 -a "$out" = ok
out=$(cd "$work/elsewhere" && "$etdmpc" fhocp eval paper-example-1-distributed-a1-k160 2>&1); rc=$?
check "a library FHOCP by bare name" test "$rc" = 0
check "a library FHOCP by bare name is that file" py "
import json; assert json.loads('''$out''')['cost'] == json.load(open('$src/data/fhocp/paper-example-1-distributed-a1-k160.json'))['best_known']['cost']"
one_error "an unknown bare name" '^error: no-such-scenario: cannot open file' validate no-such-scenario
one_error "an unknown study spec" '^error: SPEC: file does not exist: no-such-spec' compare no-such-spec
(cd "$work/elsewhere" && "$etdmpc" compare backends --help >/dev/null 2>&1)
check "a shipped study spec by bare name" test "$?" = 0
one_error "seeds run upwards" '^error: --seeds: "3-1": a range runs upwards' reproduce --seeds 3-1 --out "$work/rp"
one_error "seeds are numbers" '^error: --seeds: "x": expected seeds such as 7, 1-10 or 1,4,9' \
  reproduce --seeds 1,x --out "$work/rp"
check "a refused seed list flies nothing" test ! -e "$work/rp"
"$etdmpc" run "$ex1" --set timing.duration_s=2 --set metrics.steady_after_s=1 \
  --solver '{"backend":"pso","particles":4,"iterations":2}' --seeds 3,5 --out "$work/seeds.json" \
  >"$work/stdout" 2>"$work/err"
check "run --seeds writes one record per seed" test -s "$work/seeds-s3.json" -a -s "$work/seeds-s5.json"
check "run --seeds records their seeds" py "
import json
for s in (3, 5): assert json.load(open('$work/seeds-s%d.json' % s))['scenario']['seed'] == s"
check "run --seeds prints the spread" grep -q '^over 2 seeds, median \[min-max\]:' "$work/stdout"
one_error "run --seed with --seeds" '^error: --seeds: give --seed or --seeds, not both' \
  run "$ex1" --seeds 1-2 --seed 4 --out "$work/never.json"

# Seeds are read strictly; threads within reason; duplicate keys and deep nesting refused.
for bad in -1 "" 1.5 18446744073709551616 9223372036854775808; do
  one_error "--seed '$bad'" "^error: --seed: \"$bad\": expected a seed, a whole number in 0..9223372036854775807\$" \
    run "$ex1" --seed "$bad" --out "$work/never.json"
done
check "a refused seed writes nothing" test ! -e "$work/never.json"
one_error "generate --seed strict" '^error: --seed: "-1": expected a seed' \
  generate --agents 3 --formation line --topology line --seed -1 --out "$work/never.json"
one_error "threads within reason" '^error: --threads: expected a whole number in 1..1024, got 100000$' \
  suite "$work/suite.json" --threads 100000 --out "$work/never.jsonl"
py "
s = open('$ex1').read().replace('\"duration_s\":', '\"duration_s\": -5, \"duration_s\":', 1)
open('$work/dup.json', 'w').write(s)"
one_error "a key given twice" '^error: .*dup.json: the key "duration_s" appears twice in one object; give it once$' \
  validate "$work/dup.json"
py "print('{\"policy\":' + '[' * 100000 + ']' * 100000 + '}')" > "$work/deep.json"
one_error "deep nesting" '^error: .*deep.json: nested deeper than 200 levels' \
  run "$ex1" --trigger @"$work/deep.json" --out "$work/never.json"
one_error "deep nesting in export" '^error: .*deep.json: nested deeper than 200 levels' \
  export "$work/deep.json" --csv "$work/never.csv"

# Sizes a scenario implies are checked by validate exactly as by run, before anything is sized.
for set in timing.duration_s=1e308 timing.update_period_s=1e-9 timing.prediction_horizon_s=5e8; do
  one_error "validate --set $set" '^error: .*paper-example-1.json: timing\.' validate "$ex1" --set "$set"
  one_error "run --set $set" '^error: .*paper-example-1.json: timing\.' \
    run "$ex1" --set "$set" --out "$work/never.json"
done
one_error "generate refuses a 5000-UAV ring" '^error: --agents: the generated generated-ring-5000-ring cannot be flown: this topology.s diameter is 2500 hops' \
  generate --agents 5000 --formation ring --topology ring --out "$work/never.json"
one_error "validate refuses a flight too big for memory" '^error: .*paper-example-1.json: timing.duration_s: 8000000 instants x 3 UAVs: the run record needs about' \
  validate "$ex1" --set timing.duration_s=4e6
validate_message=$(cat "$work/err")
one_error "run refuses it alike" '^error: .*paper-example-1.json: timing.duration_s: 8000000 instants' \
  run "$ex1" --set timing.duration_s=4e6 --out "$work/never.json"
check "validate and run refuse it in the same words" test "$validate_message" = "$(cat "$work/err")"
# Generator extremes are refused by name.
one_error "generate --spacing 1e308" '^error: --spacing: expected a distance in (0, 1000000\] m$' \
  generate --agents 3 --formation line --topology line --spacing 1e308 --out "$work/never.json"
one_error "generate --scatter 1e308" '^error: --scatter: expected a distance in \[0, 1000000\] m$' \
  generate --agents 3 --formation line --topology line --scatter 1e308 --out "$work/never.json"
one_error "generate --zones 1e9" '^error: --zones: expected a whole number in \[0, 1000\]$' \
  generate --agents 3 --formation line --topology line --zones 1000000000 --out "$work/never.json"
# An initial step past every bound used to hang COBYLA inside NLopt; now the solve ends in budget.
timeout 60 "$etdmpc" fhocp solve paper-example-3-event-a1-k105 --solver \
  '{"backend":"nlopt","algorithm":"LN_COBYLA","initial_step":1e308,"budget":{"seconds":1}}' \
  >"$work/cobyla.json" 2>"$work/err"
check "COBYLA with initial_step 1e308 returns (exit $?)" test -s "$work/cobyla.json"
# Output locations are checked before the work, not after it.
echo x > "$work/a-file"
one_error "reproduce --out a file" '^error: --out: .*a-file is a file; expected a folder$' \
  reproduce --out "$work/a-file"
one_error "run --out under a file" '^error: --out: .*a-file is a file, so .* cannot be a folder' \
  run "$ex1" --out "$work/a-file/x.json"
one_error "export --csv a device" '^error: --csv: /dev/null is not a regular file' \
  export "$work/seeds-s3.json" --csv /dev/null
cp "$work/seeds-s3.json" "$work/seeds-s3.copy.json"
one_error "export --csv onto the record" '^error: --csv: .*seeds-s3.copy.json is the file being exported; give another --csv$' \
  export "$work/seeds-s3.copy.json" --csv "$work/seeds-s3.copy.json"
check "export --csv onto the record: the record is kept" cmp -s "$work/seeds-s3.json" "$work/seeds-s3.copy.json"
one_error "a folder as a scenario" '^error: .*: is a folder; expected a JSON file$' validate "$work"
# Control characters from input are spelt out, never sent to the terminal.
one_error "control characters escaped" '^error: .*bad\\x1b\[31mname\\n.json: cannot open file' \
  validate "$work/bad"$'\033[31mname\n.json'
# Cells files: only cells of the study, only lines of the shape this version writes; merge
# writes nothing when it fails.
py "
import json
spec = {'name': 't', 'digest': '0123456789abcdef', 'cells': 2, 'gap': 'normalised',
        'gap_tolerance': 1e-4, 'thresholds': {'centroid_m': 30, 'pairwise_m': 30}}
def line(cell, **change):
    l = {'schema': 'etdmpc.sweep/1', 'spec': spec, 'cell': cell,
         'settings': {'backend': 'pso', 'particles': 10, 'iterations': 10, 'inertia': 0.7,
                      'cognitive': 1.5, 'social': 1.5},
         'evaluations_per_solve': 100,
         'library': {'median_gap': 1e-3, 'median_normalised_gap': 0.1, 'median_seconds': 0.1},
         'closed_loop': None, 'wall_seconds': 1.0}
    l.update(change)
    return json.dumps(l) + '\\n'
open('$work/shard0.jsonl', 'w').write(line(0))
open('$work/shard1.jsonl', 'w').write(line(1))
open('$work/past.jsonl', 'w').write(line(99))
open('$work/shape.jsonl', 'w').write(line(1, library={'median_seconds': 'fast'}))
open('$work/nocell.jsonl', 'w').write(json.dumps({'schema': 'etdmpc.sweep/1', 'spec': spec}) + '\\n')"
"$etdmpc" merge "$work/shard0.jsonl" "$work/shard1.jsonl" --out "$work/merged.jsonl" >/dev/null 2>&1
check "merge joins good shards" test -s "$work/merged.jsonl" -a -s "$work/merged.summary.json"
one_error "merge refuses a cell past the study" '^error: .*past.jsonl:1: cell 99 is not a cell of its study (spec.cells = 2)$' \
  merge "$work/shard0.jsonl" "$work/past.jsonl" --out "$work/never.jsonl"
one_error "merge refuses a line of another shape" '^error: .*shape.jsonl:1: field library.median_gap is missing' \
  merge "$work/shard0.jsonl" "$work/shape.jsonl" --out "$work/never.jsonl"
one_error "merge refuses a line without a cell" '^error: .*nocell.jsonl:1: not an etdmpc.sweep/1 cell line$' \
  merge "$work/nocell.jsonl" --out "$work/never.jsonl"
one_error "merge refuses a folder as a shard" '^error: .*: is a folder; expected a cells file' \
  merge "$work" --out "$work/never.jsonl"
check "a failed merge writes neither file" test ! -e "$work/never.jsonl" -a ! -e "$work/never.summary.json"
# Nothing before the error: a command checks everything (its spec's library files, the cells file
# it resumes, every option) before it prints a banner or a warning.
mkdir -p "$work/badlib"
cp "$src/data/fhocp/paper-example-1-distributed-a1-k000.json" "$work/badlib/"
echo '{"schema": "etdmpc.fhocp/1"}' > "$work/badlib/zz-broken.json"
printf '{"schema": "etdmpc.sweep/1", "name": "badlib", "problems": "%s",
 "grid": {"particles": [5], "iterations": [5]}, "seeds": 1}' "$work/badlib" > "$work/badlib-sweep.json"
printf '{"schema": "etdmpc.compare/1", "name": "badlib", "problems": "%s", "seeds": 1,
 "budget": {"evaluations": 50}, "backends": [{"label": "pso", "solver": {"backend": "pso"}}]}' \
  "$work/badlib" > "$work/badlib-compare.json"
one_error "sweep with a bad library file: no banner" '^error: .*zz-broken.json' \
  sweep "$work/badlib-sweep.json" --out "$work/badlib.jsonl"
one_error "compare with a bad library file: no banner" '^error: .*zz-broken.json' \
  compare "$work/badlib-compare.json" --out "$work/badlib.json"
check "neither wrote anything" test ! -e "$work/badlib.jsonl" -a ! -e "$work/badlib.json"
# A sweep's named closed loops: two of one name, and an unknown controller, refused before
# anything flies or is written.
printf '{"schema": "etdmpc.sweep/1", "name": "loops", "grid": {"particles": [5]}, "seeds": 1,
 "closed_loop": [{"name": "a", "scenario": "%s"}, {"name": "a", "scenario": "%s",
 "variant": "ahead-capped"}]}' "$ex1" "$ex1" > "$work/loops-sweep.json"
one_error "sweep loops of one name" '^error: .*loops-sweep.json.closed_loop\[1\].name: "a" names an earlier loop' \
  sweep "$work/loops-sweep.json" --out "$work/loops.jsonl"
printf '{"schema": "etdmpc.sweep/1", "name": "loops", "grid": {"particles": [5]}, "seeds": 1,
 "closed_loop": [{"name": "a", "scenario": "%s", "controller": "centralised"}]}' "$ex1" \
  > "$work/loops-ctl.json"
one_error "sweep loop controller" '^error: .*loops-ctl.json.closed_loop\[0\].controller: unknown controller "centralised"' \
  sweep "$work/loops-ctl.json" --out "$work/loops.jsonl"
check "a refused sweep writes nothing" test ! -e "$work/loops.jsonl" -a ! -e "$work/loops.summary.json"
one_error "scale --max-agents below the spec: no banner" '^error: --max-agents: 2 is below' \
  scale "$work/scale.json" --max-agents 2 --out "$work/scale-never.json"
echo '{"schema": "etdmpc.suite/1", "spec": 7}' > "$work/malformed-cells.jsonl"
one_error "suite resumed onto a malformed cells file: no banner" '^error: .*malformed-cells.jsonl' \
  suite "$work/suite.json" --out "$work/malformed-cells.jsonl"
one_error "generate: a warning, then an error, is the error alone" '^error: --zone-placement: ' \
  generate --agents 6 --formation ring --topology knn:2 --zone-placement side \
  --out "$work/g-never.json"
# --seeds: an empty list is an error, as an empty --seed is.
one_error "run --seeds ''" '^error: --seeds: "": expected seeds' run "$ex1" --seeds '' \
  --out "$work/seeds-never.json"
check "run --seeds '' flies nothing" test ! -e "$work/seeds-never.json"
# One --out rule for every command: a folder (existing, or ending in /) means the default file
# name inside it.
mkdir -p "$work/outdir"
"$etdmpc" run "$ex1" --set timing.duration_s=2 --seeds 1-2 --out "$work/outdir" >/dev/null 2>&1
check "run --seeds --out FOLDER writes inside it" \
  test -s "$work/outdir/paper-example-1-event-"*"-s1.json" -a ! -e "$work/outdir-s1.json"
"$etdmpc" run "$ex1" --set timing.duration_s=2 --out "$work/outdir2/" >/dev/null 2>&1
check "run --out FOLDER/ writes inside it" test -s "$work/outdir2/paper-example-1-event-"*".json"
"$etdmpc" generate --agents 3 --formation line --topology line --out "$work/outdir" >/dev/null 2>&1
check "generate --out FOLDER writes inside it" test -s "$work/outdir/generated-line-3-line.json"
"$etdmpc" suite "$work/suite.json" --out "$work/outdir" >/dev/null 2>&1
check "suite --out FOLDER writes inside it" \
  test -s "$work/outdir/suite-mini.jsonl" -a -s "$work/outdir/suite-mini.summary.json"
"$etdmpc" merge "$work/shard0.jsonl" "$work/shard1.jsonl" --out "$work/outdir" >/dev/null 2>&1
check "merge --out FOLDER writes inside it" test -s "$work/outdir/merged.jsonl"
# A flight whose solves mostly fail says so, on stderr and in its record.
"$etdmpc" run "$ex1" --set weights.alpha=1e305 --set timing.duration_s=2 --out "$work/failing.json" \
  >/dev/null 2>"$work/err"
check "mostly failed solves: a warning" grep -q '^warning: .*failing.json: [0-9]* of [0-9]* solves failed' "$work/err"
check "mostly failed solves: in the record" py "
import json
w = json.load(open('$work/failing.json'))['summary']['warnings']
assert len(w) == 1 and 'solves failed' in w[0], w"

# The passage plan: a bad setting is refused naming the field; Example 3 with the plan on moves the
# formation aside (its errors after 40 s are measured against the planned formation), and the
# record carries the passage's readings and the least separation.
for bad in 'passage_plan.limit_margin=1' 'passage_plan.margin_m=-5' 'passage_plan.enabled="yes"' \
           'passage_plan.lanes=2'; do
  expect_bad_input "passage plan $bad" "$work/pp-bad.json" \
    "$etdmpc" run "$ex3" --set "$bad" --out "$work/pp-bad.json"
  check "passage plan $bad names the field" grep -q 'passage_plan\.' "$work/bad.err"
done
# The zone barrier and the separation barrier: bad settings refused naming the field.
for bad in 'zone_barrier.gamma=0' 'zone_barrier.gamma=1.5' 'zone_barrier.weight=-1' \
           'zone_barrier.margin_m=-1' 'zone_barrier.enabled=1' 'zone_barrier.rate=2' \
           'separation.min_m=0' 'separation.buffer_m=-1' 'separation.gamma=2' \
           'separation.weight=0' 'separation.enabled="on"' 'separation.radius=5'; do
  field=${bad%%.*}
  expect_bad_input "$field $bad" "$work/barrier-bad.json" \
    "$etdmpc" run "$ex3" --set "$bad" --out "$work/barrier-bad.json"
  check "$field $bad names the field" grep -q "$field\\." "$work/bad.err"
done
"$etdmpc" run "$ex3" --variant passage-plan --out "$work/pp.json" > "$work/pp.out" 2>&1
check "Example 3 with the passage plan flies" test $? = 0
check "its printout has the least separation" grep -q '^  least separation ' "$work/pp.out"
/usr/bin/python3 -c "
import json
s = json.load(open('$work/pp.json'))['summary']
p = s['passages']
assert len(p) == 1 and p[0]['zone'] == 0 and p[0]['exit_s'] > p[0]['entry_s'] > 0, p
assert p[0]['least_zone_clearance_m'] > 0 and p[0]['escape_periods'] == 0, p
assert s['least_separation']['m'] > 0 and len(s['least_separation']['agents']) == 2, s
" 2> "$work/pp.err"
check "Example 3's record has its passage and separation" test ! -s "$work/pp.err"

echo "$passes passed, $failures failed"
test "$failures" = 0
