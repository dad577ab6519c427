#!/usr/bin/env bash
# End-to-end checks of the figure tools (tools/plot_run.py, plot_sweep.py, plot_compare.py,
# plot_profiles.py) on real inputs made here: a short closed-loop record, a small compare result,
# and a fabricated sweep summary. Each expected figure must exist, be non-empty and be a PNG; the errors plot_run.py
# draws must equal the record's own summary (mpc/run_summary.cpp); bad input must give one line
# and exit code 2 and write nothing.
# Usage: plot_test.sh ETDMPC_BINARY SOURCE_DIR
set -u
etdmpc=$1
src=$2
python=/usr/bin/python3
tools="$src/tools"
source "$(dirname "$0")/../test_support.sh"
is_png() {  # non-empty and starts with the PNG signature 89 50 4E 47 0D 0A 1A 0A
  test -s "$1" && test "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a
}
# expect_pngs LABEL STDOUT_FILE DIR NAME...: each DIR/NAME is a PNG and the tool printed exactly
# those paths.
expect_pngs() {
  local label=$1 listing=$2 dir=$3; shift 3
  local name expected=""
  for name in "$@"; do
    check "$label: $name is a PNG" is_png "$dir/$name"
    expected+="$dir/$name"$'\n'
  done
  check "$label: prints the files it wrote" test "$(cat "$listing")"$'\n' = "$expected"
}
if ! "$python" -c 'import matplotlib, numpy' 2>/dev/null; then
  echo "$python has no matplotlib/numpy: cannot test the figure tools"; exit 1
fi

# --- plot_run.py on a short Example 3 flight (zone, E1/E2/E4/E5/E6) -------------------------------
"$etdmpc" run "$src/data/scenarios/paper-example-3.json" --set timing.duration_s=20 \
  --solver '{"backend":"pso","particles":8,"iterations":5}' --out "$work/run.json" > /dev/null
check "short run recorded" test -s "$work/run.json"
"$python" "$tools/plot_run.py" "$work/run.json" --out "$work/run-figs" > "$work/stdout"; rc=$?
check "plot_run exit code" test "$rc" = 0
expect_pngs "plot_run" "$work/stdout" "$work/run-figs" run_tracks.png run_centroid_error.png \
  run_pairwise.png run_events_cost.png run_controls_states.png
check "plot_run errors equal the record's summary" "$python" -c "
import json, sys; sys.path.insert(0, '$tools'); import plot_run
record = json.load(open('$work/run.json'))
ours = plot_run.Run('$work/run.json', record, '').summary_errors()
for key in ('centroid_error_m', 'pairwise_error_m'):
    # A 20 s flight never reaches its steady window (40 s): no steady maximum, on both sides.
    assert ours[key]['max_steady'] is None and record['summary'][key]['max_steady'] is None
    a, b = ours[key]['final'], record['summary'][key]['final']
    assert abs(a - b) <= 1e-9 * max(1.0, abs(b)), (key, a, b)"
# The same with a polyline reference (flown past its last waypoint, which the reference extends),
# long enough for the summary's steady maximum (after 40 s).
"$etdmpc" run "$src/data/scenarios/paper-example-1.json" --set timing.duration_s=45 \
  --set 'reference={"type":"polyline","waypoints":[{"t":2,"p":[-700,0]},{"t":10,"p":[300,400]},'\
'{"t":30,"p":[3300,0]}]}' \
  --solver '{"backend":"pso","particles":8,"iterations":5}' --out "$work/polyline.json" > /dev/null
check "polyline errors equal the record's summary" "$python" -c "
import json, sys; sys.path.insert(0, '$tools'); import plot_run
record = json.load(open('$work/polyline.json'))
ours = plot_run.Run('$work/polyline.json', record, '').summary_errors()
for key in ('centroid_error_m', 'pairwise_error_m'):
    for part in ('max_steady', 'final'):
        a, b = ours[key][part], record['summary'][key][part]
        assert b > 0 and abs(a - b) <= 1e-9 * max(1.0, abs(b)), (key, part, a, b)"
# Paper figure numbers, a prefix and a subset; and two records overlaid.
"$python" "$tools/plot_run.py" "$work/run.json" --out "$work/numbered" --prefix example3 \
  --paper-figures tracks=21,events=23 --only tracks,events,centroid > "$work/stdout"
expect_pngs "plot_run --paper-figures" "$work/stdout" "$work/numbered" fig21_example3_tracks.png \
  fig23_example3_events_cost.png example3_centroid_error.png
"$etdmpc" run "$src/data/scenarios/paper-example-3.json" --set timing.duration_s=20 \
  --set 'zones[0].d_safe=1800' --solver '{"backend":"pso","particles":8,"iterations":5}' \
  --out "$work/run-1800.json" > /dev/null
"$python" "$tools/plot_run.py" "$work/run.json" "$work/run-1800.json" --overlay \
  --label "d_safe=1200" --label "d_safe=1800" --only tracks,pairwise --out "$work/overlay" \
  > "$work/stdout"
expect_pngs "plot_run --overlay" "$work/stdout" "$work/overlay" overlay_tracks.png \
  overlay_pairwise.png

# --- plot_run.py: bad input ----------------------------------------------------------------------
echo '{"schema": "etdmpc.compare/1", "backends": []}' > "$work/not-a-record.json"
expect_bad_input "plot_run non-record" "$work/bad-figs" \
  "$python" "$tools/plot_run.py" "$work/not-a-record.json" --out "$work/bad-figs"
check "plot_run non-record message" grep -q 'not an etdmpc.run/2 (or /1) record' "$work/bad.err"
printf '{"schema": "etdmpc.run/2",' > "$work/torn.json"
expect_bad_input "plot_run malformed JSON" "$work/bad-figs" \
  "$python" "$tools/plot_run.py" "$work/torn.json" --out "$work/bad-figs"
"$python" -c "
import json; r = json.load(open('$work/run.json')); del r['agents'][1]['steps'][3]['state']
json.dump(r, open('$work/broken-record.json', 'w'))"
expect_bad_input "plot_run step without state" "$work/bad-figs" \
  "$python" "$tools/plot_run.py" "$work/broken-record.json" --out "$work/bad-figs"
check "plot_run names the agent" grep -q 'agents\[1\].steps' "$work/bad.err"
expect_bad_input "plot_run missing file" "$work/bad-figs" \
  "$python" "$tools/plot_run.py" "$work/no-such.json" --out "$work/bad-figs"
expect_bad_input "plot_run bad --paper-figures" "$work/bad-figs" \
  "$python" "$tools/plot_run.py" "$work/run.json" --paper-figures track=11 --out "$work/bad-figs"

# --- plot_sweep.py on a fabricated summary: 2 (w, c1, c2) combinations of a 2 x 2 grid, with a
# cell below the best known cost (gap 0), one without a usable gap and one without a closed loop.
"$python" - "$work/sweep.summary.json" <<'EOF'
import json, sys
# cell, M, NIT, w, median gap, median seconds, closed loop (centroid m, pairwise m) or None
table = [(0, 10, 10, 0.7298, 5e-3, 5e-5, (35, 40)), (1, 10, 10, 0.5, None, 4e-5, None),
         (2, 10, 50, 0.7298, 8e-4, 2e-4, (18, 25)), (3, 10, 50, 0.5, 1e-3, 1.9e-4, (22, 26)),
         (4, 40, 10, 0.7298, 2e-3, 1.8e-4, (25, 33)), (6, 40, 50, 0.7298, 0.0, 9e-4, (12, 14)),
         (7, 40, 50, 0.5, 1e-5, 8e-4, (13, 15))]
cells = [{"cell": c, "evaluations_per_solve": m * nit,
          "settings": {"particles": m, "iterations": nit, "inertia": w, "cognitive": 1.49618,
                       "social": 1.49618},
          "library": {"median_gap": gap, "p90_gap": None if gap is None else 4 * gap,
                      "median_seconds": sec},
          "closed_loop": None if loop is None else {
              "median_solves": 250, "median_centroid_error_m": loop[0],
              "median_pairwise_error_m": loop[1], "median_solver_seconds": 0.1,
              "within_thresholds": 0.5}}
         for c, m, nit, w, gap, sec, loop in table]
json.dump({"schema": "etdmpc.sweep-summary/1", "name": "fake", "digest": "0",
           "gap_tolerance": 1e-3, "thresholds": {"centroid_m": 20, "pairwise_m": 30},
           "missing_cells": [5], "cells": cells, "pareto_front": [1, 3, 2, 7, 6],
           "compromise": 2, "compromise_library_only": 2}, open(sys.argv[1], "w"), indent=1)
# The same cells measured by the normalised gap (ten times the relative one here).
for c in cells:
    g = c["library"]["median_gap"]
    c["library"]["median_normalised_gap"] = None if g is None else 10 * g
    c["library"]["p90_normalised_gap"] = None if g is None else 40 * g
json.dump({"schema": "etdmpc.sweep-summary/1", "name": "fakenorm", "digest": "0", "gap": "normalised",
           "gap_tolerance": 1e-2, "thresholds": {"centroid_m": 20, "pairwise_m": 30},
           "missing_cells": [5], "cells": cells, "pareto_front": [1, 3, 2, 7, 6],
           "compromise": 2, "compromise_library_only": 2},
          open(sys.argv[1].replace("sweep.summary", "sweepnorm.summary"), "w"), indent=1)
EOF
"$python" "$tools/plot_sweep.py" "$work/sweep.summary.json" --out "$work/sweep-figs" \
  > "$work/stdout"; rc=$?
check "plot_sweep exit code" test "$rc" = 0
expect_pngs "plot_sweep" "$work/stdout" "$work/sweep-figs" fake_pareto.png \
  fake_heatmaps_w0.5_c1-1.49618_c2-1.49618.png fake_heatmaps_w0.7298_c1-1.49618_c2-1.49618.png
"$python" "$tools/plot_sweep.py" "$work/sweepnorm.summary.json" --out "$work/sweepnorm-figs" \
  > "$work/stdout"; rc=$?
check "plot_sweep on a normalised-gap summary: exit code" test "$rc" = 0
expect_pngs "plot_sweep (normalised gap)" "$work/stdout" "$work/sweepnorm-figs" fakenorm_pareto.png \
  fakenorm_heatmaps_w0.5_c1-1.49618_c2-1.49618.png fakenorm_heatmaps_w0.7298_c1-1.49618_c2-1.49618.png
expect_bad_input "plot_sweep on a run record" "$work/bad-figs" \
  "$python" "$tools/plot_sweep.py" "$work/run.json" --out "$work/bad-figs"
"$python" -c "
import json; s = json.load(open('$work/sweep.summary.json')); s['compromise'] = 5
json.dump(s, open('$work/bad-sweep.json', 'w'))"
expect_bad_input "plot_sweep unknown compromise cell" "$work/bad-figs" \
  "$python" "$tools/plot_sweep.py" "$work/bad-sweep.json" --out "$work/bad-figs"
check "plot_sweep names the field" grep -q 'compromise: no cell 5' "$work/bad.err"
# A summary of named loops (three loops, the paper's cell among the cells): every loop drawn.
"$python" - "$work/sweepnorm.summary.json" "$work/loops.summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
s["name"], s["thresholds"], s["paper_cell"] = "fakeloops", None, 6
s["loops"] = [{"name": n, "label": "paper-example-1, event",
               "thresholds": {"centroid_m": 20, "pairwise_m": 30}, "compromise": c}
              for n, c in (("a", 2), ("b", None), ("c", 2))]
for c in s["cells"]:
    loop = c.pop("closed_loop") or {"median_centroid_error_m": 50, "median_pairwise_error_m": 50}
    c["closed_loop"] = None
    c["closed_loops"] = [
        dict(loop, name=n, worst_centroid_error_m=loop["median_centroid_error_m"] * f,
             worst_pairwise_error_m=loop["median_pairwise_error_m"] * f)
        for n, f in (("a", 1.0), ("b", 3.0), ("c", 1.1))]
json.dump(s, open(sys.argv[2], "w"), indent=1)
s["loops"][1]["compromise"] = 5
json.dump(s, open(sys.argv[2].replace("loops.summary", "bad-loops"), "w"))
EOF
"$python" "$tools/plot_sweep.py" "$work/loops.summary.json" --out "$work/loops-figs" \
  > "$work/stdout"; rc=$?
check "plot_sweep on named loops: exit code" test "$rc" = 0
expect_pngs "plot_sweep (named loops)" "$work/stdout" "$work/loops-figs" fakeloops_pareto.png \
  fakeloops_heatmaps_w0.5_c1-1.49618_c2-1.49618.png \
  fakeloops_heatmaps_w0.7298_c1-1.49618_c2-1.49618.png
expect_bad_input "plot_sweep unknown loop compromise cell" "$work/bad-figs" \
  "$python" "$tools/plot_sweep.py" "$work/bad-loops.json" --out "$work/bad-figs"
check "plot_sweep names the loop" grep -q 'loops\[1\].compromise: no cell 5' "$work/bad.err"

# --- plot_compare.py on a real, small comparison: 2 library problems, 1 seed, 2 backends ----------
mkdir -p "$work/fhocp"
cp "$src/data/fhocp/paper-example-1-distributed-a1-k000.json" \
   "$src/data/fhocp/paper-example-3-event-a1-k105.json" "$work/fhocp/"
cat > "$work/spec.json" <<EOF
{"schema": "etdmpc.compare/1", "name": "mini", "description": "plot test",
 "problems": "$work/fhocp", "seeds": 1, "budget": {"evaluations": 400},
 "backends": [
   {"label": "pso 10x40", "solver": {"backend": "pso", "particles": 10, "iterations": 40}},
   {"label": "nlopt LD_LBFGS", "solver": {"backend": "nlopt", "algorithm": "LD_LBFGS"}}]}
EOF
"$etdmpc" compare "$work/spec.json" --no-closed-loop --out "$work/cmp.json" > /dev/null 2>&1
check "compare result written" test -s "$work/cmp.json"
"$python" "$tools/plot_compare.py" "$work/cmp.json" --out "$work/cmp-figs" > "$work/stdout"; rc=$?
check "plot_compare exit code" test "$rc" = 0
expect_pngs "plot_compare" "$work/stdout" "$work/cmp-figs" mini_ecdf_evaluations.png \
  mini_ecdf_seconds.png
expect_bad_input "plot_compare on a sweep summary" "$work/bad-figs" \
  "$python" "$tools/plot_compare.py" "$work/sweep.summary.json" --out "$work/bad-figs"
# plot_profiles.py on the same result: performance and data profiles.
"$python" "$tools/plot_profiles.py" "$work/cmp.json" --out "$work/prof-figs" > "$work/stdout"; rc=$?
check "plot_profiles exit code" test "$rc" = 0
expect_pngs "plot_profiles" "$work/stdout" "$work/prof-figs" mini_performance_profiles.png \
  mini_data_profiles.png mini_data_profiles_gap.png
expect_bad_input "plot_profiles on a sweep summary" "$work/bad-figs" \
  "$python" "$tools/plot_profiles.py" "$work/sweep.summary.json" --out "$work/bad-figs"

# --- etdmpc reproduce --figures: a missing interpreter is refused before anything is flown --------
expect_bad_input "reproduce --figures without python" "$work/repro" \
  "$etdmpc" reproduce --data "$src/data" --out "$work/repro" --figures "$work/repro-figs" \
  --python "$work/no-python"
check "reproduce names --python" grep -q '^error: --python: ' "$work/bad.err"
check "reproduce no figure folder" test ! -e "$work/repro-figs"

# --- plot_scale.py on a real, tiny scaling study: 2 sizes, 2 controllers, 3 s flights -------------
cat > "$work/scale.json" <<'EOF'
{"schema": "etdmpc.scale/1", "name": "mini", "agents": [3, 4], "formation": "grid",
 "topology": "knn:2", "duration": 3, "solver": {"backend": "pso", "particles": 8, "iterations": 5},
 "controllers": [{"label": "event", "controller": "event"},
                 {"label": "distributed", "controller": "distributed"}]}
EOF
"$etdmpc" scale "$work/scale.json" --out "$work/scale-result.json" > /dev/null 2>&1
check "scale result written" test -s "$work/scale-result.json"
"$python" "$tools/plot_scale.py" "$work/scale-result.json" --out "$work/scale-figs/mini.png" \
  > "$work/stdout"; rc=$?
check "plot_scale exit code" test "$rc" = 0
expect_pngs "plot_scale" "$work/stdout" "$work/scale-figs" mini.png
expect_bad_input "plot_scale on a run record" "$work/bad-figs/x.png" \
  "$python" "$tools/plot_scale.py" "$work/run.json" --out "$work/bad-figs/x.png"
check "plot_scale names the schema" grep -q 'not an etdmpc.scale-result/2 (or /1) file' "$work/bad.err"
expect_bad_input "plot_scale missing file" "$work/bad-figs/x.png" \
  "$python" "$tools/plot_scale.py" "$work/no-such.json" --out "$work/bad-figs/x.png"
"$python" -c "
import json; r = json.load(open('$work/scale-result.json')); del r['rows'][1]['wall_seconds']
json.dump(r, open('$work/bad-scale.json', 'w'))"
expect_bad_input "plot_scale row without wall time" "$work/bad-figs/x.png" \
  "$python" "$tools/plot_scale.py" "$work/bad-scale.json" --out "$work/bad-figs/x.png"
check "plot_scale names the row" grep -q 'rows\[1\].wall_seconds: missing field' "$work/bad.err"
expect_bad_input "plot_scale bad extension" "$work/bad-figs/x.txt" \
  "$python" "$tools/plot_scale.py" "$work/scale-result.json" --out "$work/bad-figs/x.txt"
# etdmpc scale --figure: a missing interpreter is refused before anything is flown.
expect_bad_input "scale --figure without python" "$work/scale-nopy.json" \
  "$etdmpc" scale "$work/scale.json" --out "$work/scale-nopy.json" --figure "$work/nopy.png" \
  --python "$work/no-python"
check "scale names --python" grep -q '^error: --python: ' "$work/bad.err"
check "scale no figure" test ! -e "$work/nopy.png"

# --- plot_suite.py on a real, tiny formation suite: two 3-UAV formations, both controllers -------
cat > "$work/suite.json" <<'EOF'
{"schema": "etdmpc.suite/1", "name": "mini",
 "scenarios": [{"generate": {"agents": 3, "formation": ["line", "ring"], "topology": "line"}}],
 "set": {"timing.duration_s": 3, "metrics": {"steady_after_s": 1},
         "solver": {"backend": "pso", "particles": 6, "iterations": 3}},
 "configurations": [{"label": "paper", "set": {"centroid_term": "paper"}},
                    {"label": "slot", "set": {"centroid_term": "slot"}}],
 "controllers": ["distributed", "event"]}
EOF
"$etdmpc" suite "$work/suite.json" --out "$work/suite.jsonl" > /dev/null 2>&1
check "suite summary written" test -s "$work/suite.summary.json"
"$python" "$tools/plot_suite.py" "$work/suite.summary.json" --out "$work/suite-figs" \
  > "$work/stdout"; rc=$?
check "plot_suite exit code" test "$rc" = 0
expect_pngs "plot_suite" "$work/stdout" "$work/suite-figs" mini_settled.png mini_savings.png \
  mini_scatter.png
expect_bad_input "plot_suite on a run record" "$work/bad-suite-figs" \
  "$python" "$tools/plot_suite.py" "$work/run.json" --out "$work/bad-suite-figs"
check "plot_suite names the schema" grep -q 'not an etdmpc.suite-summary/1 file' "$work/bad.err"

# --- plot_triggers.py on a tiny trigger study: one threshold policy at two thresholds, a capped
# one, and a time-triggered reference; one seed, so each point is its one cell.
cat > "$work/triggers.json" <<'EOF'
{"schema": "etdmpc.suite/1", "name": "mini-triggers",
 "scenarios": [{"generate": {"agents": 3, "formation": "line", "topology": "line"}}],
 "set": {"timing.duration_s": 6, "metrics": {"steady_after_s": 2},
         "solver": {"backend": "pso", "particles": 6, "iterations": 3}},
 "configurations": [
   {"label": "E3/E4/E6", "set": {"trigger": {"policy": "event", "conditions": ["E3", "E4", "E6"],
                                             "eps_p": 30, "eps_o": 20}},
    "vary": {"trigger.eps_p": [15, 60], "trigger.eps_o": [10, 40]}},
   {"label": "E6 capped", "set": {"trigger": {"policy": "event", "conditions": ["E6"],
                                              "max_solves": 1}}},
   {"label": "time-triggered", "controllers": ["distributed"]}]}
EOF
"$etdmpc" suite "$work/triggers.json" --out "$work/triggers.jsonl" > /dev/null 2>&1
check "trigger study cells written" test "$(wc -l < "$work/triggers.jsonl")" = 4
"$python" "$tools/plot_triggers.py" "$work/triggers.jsonl" --out "$work/trig-figs" \
  > "$work/stdout"; rc=$?
check "plot_triggers exit code" test "$rc" = 0
for name in curve calibration ecdf conditions; do
  check "plot_triggers: $name is a PNG" is_png "$work/trig-figs/triggers_$name.png"
done
check "plot_triggers prints the six files" test "$(wc -l < "$work/stdout")" = 6
# Each point is its cell: the same solve fraction, the asked thresholds read from "varied", and
# the time-triggered point solves at every instant.
cat > "$work/check_curves.py" <<'EOF'
import json, sys
cells = [json.loads(l) for l in open(sys.argv[1])]
curves = json.load(open(sys.argv[2]))
points = {p["configuration"]: p for p in curves["points"]}
assert curves["schema"] == "etdmpc.trigger-curves/1"
assert len(points) == 4, points.keys()
for c in cells:
    p = points[c["configuration"]]
    assert p["median_solve_fraction"] == c["result"]["solve_fraction"], (p, c)
    assert p["runs"] == 1
assert points["E3/E4/E6 [eps_o=40, eps_p=60]"]["eps_o"] == 40.0
assert points["time-triggered"]["median_solve_fraction"] == 1.0
front = [f["configuration"] for f in curves["pareto_front"]]
assert front and min(points, key=lambda k: points[k]["median_solve_fraction"]) in front, front
EOF
check "plot_triggers points are the cells" "$python" "$work/check_curves.py" \
  "$work/triggers.jsonl" "$work/trig-figs/triggers_curves.json"
check "plot_triggers table: a header and a row per point" \
  test "$(grep -c '^| ' "$work/trig-figs/triggers_table.md")" = 5
expect_bad_input "plot_triggers on a run record" "$work/bad-trig-figs" \
  "$python" "$tools/plot_triggers.py" "$work/run.json" --out "$work/bad-trig-figs"

# --- plot_robustness.py on a tiny robustness study: Examples 1 and 3 (a zone), 12 s flights, 2
# seeds; the ideal network and a loss sweep under both controllers, a delay and on-change
# transmission under the event one: 8 rows per family.
src_abs=$(cd "$src" && pwd)
cat > "$work/robustness.json" <<EOF
{"schema": "etdmpc.suite/1", "name": "mini-robustness",
 "scenarios": [{"file": "$src_abs/data/scenarios/paper-example-1.json", "family": "Example 1"},
               {"file": "$src_abs/data/scenarios/paper-example-3.json", "family": "Example 3"}],
 "set": {"timing.duration_s": 12, "metrics.steady_after_s": 4,
         "solver": {"backend": "pso", "particles": 6, "iterations": 3}},
 "configurations": [
   {"label": "ideal network", "controllers": ["event", "distributed"]},
   {"label": "loss", "vary": {"network.loss": [0.1, 0.5]}, "controllers": ["event", "distributed"]},
   {"label": "delay", "vary": {"network.delay_periods": [1]}},
   {"label": "on-change", "set": {"network.transmit": "on-change"}, "vary": {"network.loss": [0]}}],
 "controllers": ["event"], "seeds": 2}
EOF
"$etdmpc" suite "$work/robustness.json" --out "$work/robustness.jsonl" > /dev/null 2>&1
check "robustness cells written" test "$(wc -l < "$work/robustness.jsonl")" = 32
"$python" "$tools/plot_robustness.py" "$work/robustness.jsonl" --out "$work/rob-figs" \
  > "$work/stdout"; rc=$?
check "plot_robustness exit code" test "$rc" = 0
for name in loss delay messages wind; do
  check "plot_robustness: $name is a PNG" is_png "$work/rob-figs/robustness_$name.png"
done
check "plot_robustness prints the six files" test "$(wc -l < "$work/stdout")" = 6
check "plot_robustness faults table: none in this study" \
  grep -q "No cell in the input has a fault" "$work/rob-figs/robustness_faults.md"
check "plot_robustness table: a header and 16 rows" \
  test "$(grep -c '^| ' "$work/rob-figs/robustness_table.md")" = 17
check "plot_robustness table: a sentence per family" \
  test "$(grep -c '^\*\*Example [13]\*\* ' "$work/rob-figs/robustness_table.md")" = 2
# A row's numbers are its cells': the median centroid ratio, the delivered share and kB sent.
cat > "$work/check_robustness.py" <<'EOF'
import json, statistics, sys
cells = [json.loads(l) for l in open(sys.argv[1])]
rows = {}
for line in open(sys.argv[2]):
    if line.startswith("| ") and not line.startswith("| family "):
        cols = [c.strip() for c in line.strip().strip("|").split("|")]
        rows[tuple(cols[:3])] = cols
mine = [c["result"] for c in cells if (c["family"], c["controller"], c["configuration"])
        == ("Example 1", "event", "loss [loss=0.5]")]
assert len(mine) == 2, len(mine)
row = rows[("Example 1", "event", "loss [loss=0.5]")]
ratio = statistics.median(r["centroid_error_m"]["max_steady"] / r["thresholds_m"]["centroid"]
                          for r in mine)
assert row[4] == f"{ratio:.2f}", (row[4], ratio)
share = statistics.median(r["network"]["delivered"] / r["network"]["sent"] for r in mine)
assert row[13] == f"{share:.3f}", (row[13], share)
assert row[14] == f"{statistics.median(r['network']['bytes'] for r in mine) / 1000:.1f}", row
assert rows[("Example 1", "event", "ideal network")][9] == "-"  # no zones in Example 1
assert rows[("Example 3", "event", "ideal network")][9] != "-"  # a zone in Example 3
EOF
check "plot_robustness rows are the cells" "$python" "$work/check_robustness.py" \
  "$work/robustness.jsonl" "$work/rob-figs/robustness_table.md"
expect_bad_input "plot_robustness on a run record" "$work/bad-rob-figs" \
  "$python" "$tools/plot_robustness.py" "$work/run.json" --out "$work/bad-rob-figs"
head -c 100 "$work/robustness.jsonl" > "$work/torn.jsonl"
expect_bad_input "plot_robustness on a torn line" "$work/bad-rob-figs" \
  "$python" "$tools/plot_robustness.py" "$work/torn.jsonl" --out "$work/bad-rob-figs"
"$python" -c "
import json; lines = [json.loads(l) for l in open('$work/robustness.jsonl')]
del lines[3]['result']['network']
open('$work/no-network.jsonl', 'w').write(''.join(json.dumps(l) + '\n' for l in lines))"
expect_bad_input "plot_robustness cell without network" "$work/bad-rob-figs" \
  "$python" "$tools/plot_robustness.py" "$work/no-network.jsonl" --out "$work/bad-rob-figs"
check "plot_robustness names the field" grep -q ':4.result.network: missing field' "$work/bad.err"

echo "$passes checks passed, $failures failed"
test "$failures" = 0
