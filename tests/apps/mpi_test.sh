#!/usr/bin/env bash
# Studies over MPI ranks (docs/cluster.md): `mpirun -n 2` and `-n 3` give the cells and summary of
# one process (everything but wall times and provenance); every cell says where it ran; a rank
# killed mid-study loses no finished cell, and the rerun resumes to the same result; bad input
# under mpirun is one error line, from rank 0.
# Usage: mpi_test.sh ETDMPC_BINARY SOURCE_DIR MPIEXEC
set -u
etdmpc=$(realpath "$1")
src=$2
mpiexec=$3
source "$(dirname "$0")/../test_support.sh"
py() { /usr/bin/python3 -c "$@"; }
# --oversubscribe: more ranks than cores (the CI machine has two); as root (CI), OpenMPI must be
# told that it is meant.
launch=("$mpiexec" --oversubscribe)
[ "$(id -u)" = 0 ] && launch+=(--allow-run-as-root)
ranks() { local n=$1; shift; "${launch[@]}" -n "$n" "$etdmpc" "$@"; }
# In the sanitizer build: OpenMPI unloads its components at MPI_Finalize and leaves their
# allocations behind, which LeakSanitizer reports (without frames) in every rank: leak checking
# is off in this test; AddressSanitizer and UBSan stay on, and every other test checks our leaks.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"

# The deterministic part of a cells file, by cell: what must not depend on where or how many ran.
same_cells() {  # same_cells A.jsonl B.jsonl
  py "
import json, sys
def cells(path):
    out = {}
    for text in open(path):
        line = json.loads(text)
        for key in ('wall_seconds', 'provenance'):
            line.pop(key)
        if 'result' in line:
            line['result'].pop('solver_seconds')
        for part, keys in (('library', ('median_seconds', 'p95_seconds')),
                           ('closed_loop', ('median_solver_seconds',))):
            for key in keys:
                (line.get(part) or {}).pop(key, None)
        assert line['cell'] not in out, 'cell %d twice in %s' % (line['cell'], path)
        out[line['cell']] = line
    return out
a, b = cells('$1'), cells('$2')
assert sorted(a) == sorted(b), (sorted(a), sorted(b))
for k in a:
    assert a[k] == b[k], 'cell %d differs' % k
"
}
# The same summary, but for its timing fields (any key that ends in _seconds) and the cells'
# provenance (the sweep's summary lists its cells).
same_summary() {  # same_summary A.summary.json B.summary.json
  py "
import json
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items()
                if not k.endswith('seconds') and k != 'provenance'}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
assert strip(json.load(open('$1'))) == strip(json.load(open('$2')))
"
}

cat > "$work/suite.json" <<'JSON'
{"schema": "etdmpc.suite/1", "name": "mpi",
 "scenarios": [{"generate": {"agents": [3, 4], "formation": ["line", "ring"], "topology": "line"}}],
 "set": {"timing.duration_s": 3, "metrics": {"steady_after_s": 1},
         "solver": {"backend": "pso", "particles": 6, "iterations": 3}},
 "configurations": [{"label": "paper", "set": {"centroid_term": "paper"}}],
 "controllers": ["distributed", "event"], "seeds": [1, 2]}
JSON
"$etdmpc" suite "$work/suite.json" --out "$work/one.jsonl" --no-report > /dev/null 2>&1
check "one process: 16 cells" test "$(wc -l < "$work/one.jsonl")" = 16
for n in 2 3; do
  ranks "$n" suite "$work/suite.json" --out "$work/n$n.jsonl" --no-report --mpi \
    > "$work/n$n.out" 2> "$work/n$n.err"
  rc=$?
  check "suite -n $n: exit code 0 (got $rc)" test "$rc" = 0
  check "suite -n $n: the cells of one process" same_cells "$work/one.jsonl" "$work/n$n.jsonl"
  check "suite -n $n: the summary of one process" \
    same_summary "$work/one.summary.json" "$work/n$n.summary.json"
  check "suite -n $n: one table, from rank 0" test "$(grep -c '^cells: ' "$work/n$n.out")" = 1
  check "suite -n $n: the ranks' shares" grep -q "^ranks: rank 0: .*; rank $((n - 1)): .*; tail " \
    "$work/n$n.err"
  check "suite -n $n: every cell's provenance" py "
import json
ranks = set()
for text in open('$work/n$n.jsonl'):
    p = json.loads(text)['provenance']
    assert p['ranks'] == $n and 0 <= p['rank'] < $n and p['threads'] == 1, p
    assert p['host'] and p['cpu'] and p['build']['git_commit'] and p['finished_at'].endswith('Z')
    ranks.add(p['rank'])
assert len(ranks) >= 2, ranks  # the hand-out is dynamic, but 16 cells reach more than one rank
"
done
check "one process: provenance too" py "
import json
for text in open('$work/one.jsonl'):
    p = json.loads(text)['provenance']
    assert p['rank'] == 0 and p['ranks'] == 1, p
"

# Two threads on each of two ranks: still the cells of one process.
ranks 2 suite "$work/suite.json" --out "$work/hybrid.jsonl" --no-report --mpi --threads 2 \
  > /dev/null 2>&1
check "suite -n 2 --threads 2: the cells of one process" \
  same_cells "$work/one.jsonl" "$work/hybrid.jsonl"

# The sweep: the same machinery, its own cells.
cat > "$work/sweep.json" <<JSON
{"name": "mpi", "grid": {"particles": [4, 6], "iterations": [2, 3]}, "seeds": 2,
 "closed_loop": {"scenario": "$src/data/scenarios/paper-example-1.json",
                 "set": {"timing.duration_s": 2, "metrics": {"steady_after_s": 1}}}}
JSON
"$etdmpc" sweep "$work/sweep.json" --out "$work/sweep-one.jsonl" --no-report > /dev/null 2>&1
ranks 3 sweep "$work/sweep.json" --out "$work/sweep-n3.jsonl" --no-report --mpi > /dev/null 2>&1
rc=$?
check "sweep -n 3: exit code 0 (got $rc)" test "$rc" = 0
check "sweep -n 3: the cells of one process" \
  same_cells "$work/sweep-one.jsonl" "$work/sweep-n3.jsonl"
check "sweep -n 3: the summary of one process" \
  same_summary "$work/sweep-one.summary.json" "$work/sweep-n3.summary.json"

# A rank killed mid-study: what was finished stays, and the rerun flies only the rest.
# Cells of about half a second (the tiny ones above take milliseconds), 8 of them.
sed -e 's/"timing.duration_s": 3/"timing.duration_s": 60/' \
  -e 's/"agents": \[3, 4\]/"agents": [8, 10]/' -e 's/"seeds": \[1, 2\]/"seeds": [1]/' \
  -e 's/"particles": 6, "iterations": 3/"particles": 30, "iterations": 20/' \
  "$work/suite.json" > "$work/long.json"
"$etdmpc" suite "$work/long.json" --out "$work/long-one.jsonl" --no-report > /dev/null 2>&1
"${launch[@]}" -n 2 "$etdmpc" suite "$work/long.json" --out "$work/killed.jsonl" --no-report \
  --mpi > /dev/null 2> "$work/killed.err" &
launcher=$!  # mpirun itself: the ranks are its children
for _ in $(seq 600); do  # until two cells are in the file (at most a minute)
  [ -e "$work/killed.jsonl" ] && [ "$(wc -l < "$work/killed.jsonl")" -ge 2 ] && break
  sleep 0.1
done
rank1=""
for pid in $(pgrep -P "$launcher"); do
  tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1' && rank1=$pid
done
check "the killed run's rank 1 found" test -n "$rank1"
[ -n "$rank1" ] && kill -9 "$rank1"
wait "$launcher"
rc=$?
check "a killed rank fails the run (got $rc)" test "$rc" != 0
cp "$work/killed.jsonl" "$work/before.jsonl"
before=$(grep -c '' "$work/before.jsonl")
check "the killed run left some cells, not all ($before)" test "$before" -ge 2 -a "$before" -lt 8
ranks 2 suite "$work/long.json" --out "$work/killed.jsonl" --no-report --mpi \
  > /dev/null 2> "$work/resumed.err"
rc=$?
check "the rerun: exit code 0 (got $rc)" test "$rc" = 0
check "the rerun resumes" grep -q "^resuming: [0-9]* of 8 cells already in" "$work/resumed.err"
check "the rerun: the cells of one process" same_cells "$work/long-one.jsonl" "$work/killed.jsonl"
check "no finished cell was lost or flown again" py "
import json
before = {}
for text in open('$work/before.jsonl'):
    if text.endswith('\n'):
        line = json.loads(text)
        before[line['cell']] = line['provenance']['finished_at']
after = {json.loads(t)['cell']: json.loads(t)['provenance']['finished_at']
         for t in open('$work/killed.jsonl')}
assert all(after[c] == at for c, at in before.items()), (before, after)
"

# Bad use: one error line naming the fix, exit code 2, nothing written.
expect_bad_input "--mpi without mpirun" "$work/no-launcher.jsonl" \
  env -u OMPI_COMM_WORLD_SIZE -u PMIX_RANK -u PMI_RANK -u PMI_SIZE \
  "$etdmpc" suite "$work/suite.json" --out "$work/no-launcher.jsonl" --mpi
check "--mpi without mpirun: says how" grep -q '^error: --mpi: .*not started by mpirun or srun' \
  "$work/bad.err"
sed 's/"event"/"evnt"/' "$work/suite.json" > "$work/bad.json"
ranks 3 suite "$work/bad.json" --out "$work/bad.jsonl" --mpi > /dev/null 2> "$work/bad-ranks.err"
rc=$?
check "a bad spec under mpirun: exit code 2 (got $rc)" test "$rc" = 2
check "a bad spec under mpirun: one error line for three ranks" \
  test "$(grep -c '^error: ' "$work/bad-ranks.err")" = 1
check "a bad spec under mpirun: names the field" \
  grep -q '^error: .*controllers\[1\]: unknown controller "evnt"' "$work/bad-ranks.err"
check "a bad spec under mpirun: writes nothing" test ! -e "$work/bad.jsonl"
# A cells file only rank 0 reads, refused: the other ranks are dismissed, not left waiting.
echo '{"schema": "etdmpc.suite/1", "spec": 7}' > "$work/malformed.jsonl"
timeout 60 "${launch[@]}" -n 2 "$etdmpc" suite "$work/suite.json" --out "$work/malformed.jsonl" \
  --mpi > /dev/null 2> "$work/malformed.err"
rc=$?
check "a malformed cells file under mpirun: exit code 2, no hang (got $rc)" test "$rc" = 2
check "a malformed cells file under mpirun: named" grep -q '^error: .*malformed.jsonl' \
  "$work/malformed.err"

echo "$passes passed, $failures failed"
test "$failures" = 0
