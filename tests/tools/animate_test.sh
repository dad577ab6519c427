#!/usr/bin/env bash
# End-to-end checks of tools/animate_run.py: a short generated flight (six UAVs in a ring, a zone
# on the route, 30 s) rendered as an mp4 and a gif with a small width and few frames; ffprobe
# (ffmpeg) reads back the frame count, which must be N = floor((TO - FROM) * FPS / SPEED) + 1, and
# the frame size; the same options give the same files; bad input gives one line, exit code 2 and
# no file.
# Usage: animate_test.sh ETDMPC_BINARY SOURCE_DIR
set -u
etdmpc=$1
src=$2
python=/usr/bin/python3
tool="$src/tools/animate_run.py"
source "$(dirname "$0")/../test_support.sh"
if ! "$python" -c 'import matplotlib, numpy, PIL' 2>/dev/null; then
  echo "$python has no matplotlib/numpy/Pillow: cannot test tools/animate_run.py"; exit 1
fi
if ! command -v ffmpeg > /dev/null || ! command -v ffprobe > /dev/null; then
  echo "no ffmpeg/ffprobe on PATH: cannot test tools/animate_run.py (scripts/bootstrap installs it)"
  exit 1
fi
# probe FILE: "frames width height" of its video stream.
probe() {
  ffprobe -v error -count_frames -select_streams v:0 \
    -show_entries stream=nb_read_frames,width,height -of csv=p=0 "$1" |
    awk -F, '{print $3, $1, $2}'
}

"$etdmpc" generate --agents 6 --formation ring --topology knn:3 --zones 1 \
  --zone-placement on-route --seed 1 --out "$work/ring.json" > /dev/null
"$etdmpc" run "$work/ring.json" --set timing.duration_s=30 \
  --solver '{"backend":"pso","particles":8,"iterations":5}' --out "$work/run.json" > /dev/null
check "short flight recorded" test -s "$work/run.json"

# mp4: 2 .. 26 s at 4 frames per second of video, 8 s of flight per second: floor(24 * 4 / 8) + 1.
"$python" "$tool" "$work/run.json" --out "$work/run.mp4" --width 320 --fps 4 --speed 8 \
  --from 2 --to 26 > "$work/stdout" 2> "$work/stderr"; rc=$?
check "mp4: exit code 0 (got $rc)" test "$rc" = 0
check "mp4: prints the file" test "$(cat "$work/stdout")" = "$work/run.mp4"
check "mp4: 13 frames of 320x240 (got $(probe "$work/run.mp4"))" \
  test "$(probe "$work/run.mp4")" = "13 320 240"
"$python" "$tool" "$work/run.json" --out "$work/again.mp4" --width 320 --fps 4 --speed 8 \
  --from 2 --to 26 > /dev/null 2>&1
check "mp4: the same options give the same file" cmp -s "$work/run.mp4" "$work/again.mp4"
check "mp4: no temporary left" test -z "$(ls -A "$work" | grep partial)"
# gif: the whole flight (0 .. 29.5 s, the last instant) at 2 fps and speed 10: floor(5.9) + 1;
# and a width that is not a multiple of 4 (height round(0.75 * 330) = 248, even).
"$python" "$tool" "$work/run.json" --out "$work/run.gif" --width 330 --fps 2 --speed 10 \
  --trail all > /dev/null 2>&1; rc=$?
check "gif: exit code 0 (got $rc)" test "$rc" = 0
check "gif: 6 frames of 330x248 (got $(probe "$work/run.gif"))" \
  test "$(probe "$work/run.gif")" = "6 330 248"
"$python" "$tool" "$work/run.json" --out "$work/again.gif" --width 330 --fps 2 --speed 10 \
  --trail all > /dev/null 2>&1
check "gif: the same options give the same file" cmp -s "$work/run.gif" "$work/again.gif"
# The formula itself, on the times it gives (also where (TO - FROM) * FPS / SPEED is a whole
# number only up to rounding).
check "frame_times follows the formula" "$python" -c "
import sys; sys.path.insert(0, '$src/tools'); import animate_run as a
assert len(a.frame_times(0.0, 29.5, 20, 10)) == 60
assert len(a.frame_times(2.0, 26.0, 4, 8)) == 13
assert len(a.frame_times(0.0, 0.3, 10, 0.1)) == 31
t = a.frame_times(1.0, 2.0, 10, 1)
assert abs(t[-1] - 2.0) < 1e-9 and abs(t[1] - 1.1) < 1e-12"

# The slots: centred on the reference, their differences the record's desired offsets; and the
# errors before the first passage those of plot_run.py (which follow the record's summary).
check "slots and errors" "$python" -c "
import sys; sys.path.insert(0, '$src/tools'); import animate_run as a, numpy as np
run = a.read_record('$work/run.json')
targets = a.slot_targets(run, run.t[:3])
assert np.allclose(targets.mean(axis=1), run.reference_position(run.t[:3]), atol=1e-6)
order = {i: k for k, i in enumerate(run.ids)}
for i, j, p_ij in run.edges + run.other_pairs:
    assert np.allclose(run.slots[order[i]] - run.slots[order[j]], p_ij, atol=1e-6), (i, j)
assert run.passages and run.passages[0][0] > 5, run.passages
before = run.t < run.passages[0][0]
centroid, pairwise = a.formation_errors(run)
assert np.allclose(centroid[before], run.centroid_error[before], atol=1e-9)
assert np.allclose(pairwise[before], run.pairwise_error[before], atol=1e-9)"

# --view-data: what etdmpc view --data wrote of this record. The errors are then the summary's,
# against the planned formation (to the data's 1 mm): before the passage those of plot_run.py,
# through it their largest the summary's for that passage; and inside the passage the planned
# slots are not the plain ones (the plan moves them aside by hundreds of metres).
"$etdmpc" view "$work/run.json" --data "$work/run.view.json" > /dev/null
check "view --data writes the data" test -s "$work/run.view.json"
check "view data: planned slots and the record's errors" "$python" -c "
import sys; sys.path.insert(0, '$src/tools'); import animate_run as a, numpy as np
run = a.read_record('$work/run.json')
plain = a.slot_targets(run, run.t)
a.read_view_data(run, '$work/run.view.json')
centroid, pairwise = a.formation_errors(run)
before = run.t < run.passages[0][0]
assert np.allclose(centroid[before], run.centroid_error[before], atol=1.1e-3)
assert np.allclose(pairwise[before], run.pairwise_error[before], atol=1.1e-3)
import json
passage = json.load(open('$work/run.json'))['summary']['passages'][0]
through = (run.t >= passage['errors_from_s'] - 1e-9) & (run.t <= passage['exit_s'] + 1e-9)
assert abs(centroid[through].max() - passage['max_centroid_error_m']) < 1.1e-3
assert abs(pairwise[through].max() - passage['max_pairwise_error_m']) < 1.1e-3
planned = a.slot_targets(run, run.t)
inside = a.in_passage(run, run.t) | ((run.t >= run.passages[0][0]) & (run.t <= run.passages[0][1]))
moved = np.linalg.norm(planned - plain, axis=2).max(axis=1)
assert moved[inside].max() > 100.0, moved[inside].max()
assert moved[run.t < run.passages[0][0]].max() < 0.02, moved[run.t < run.passages[0][0]].max()
mid = 0.5 * (run.t[3] + run.t[4])
assert np.allclose(a.slot_targets(run, [mid])[0], 0.5 * (planned[3] + planned[4]), atol=1e-9)"
"$python" "$tool" "$work/run.json" --out "$work/planned.mp4" --width 320 --fps 4 --speed 8 \
  --from 2 --to 26 --view-data "$work/run.view.json" > /dev/null 2>&1; rc=$?
check "mp4 with --view-data: exit code 0 (got $rc)" test "$rc" = 0
check "mp4 with --view-data: 13 frames of 320x240" test "$(probe "$work/planned.mp4")" = "13 320 240"

# --- bad input: one line, exit code 2, no file ----------------------------------------------------
bad="$work/bad.mp4"
expect_bad_input "missing record" "$bad" "$python" "$tool" "$work/no-such.json" --out "$bad"
check "missing record names the file" grep -q 'no-such.json' "$work/bad.err"
printf '{"schema": "etdmpc.suite/1", "cell": 0}\n{"schema": "etdmpc.suite/1", "cell": 1}\n' \
  > "$work/cells.jsonl"
expect_bad_input "cells file" "$bad" "$python" "$tool" "$work/cells.jsonl" --out "$bad"
check "cells file: says what it is" grep -q 'JSON Lines file of etdmpc.suite/1, not a run record' \
  "$work/bad.err"
echo '{"schema": "etdmpc.suite-summary/1", "rows": []}' > "$work/summary.json"
expect_bad_input "suite summary" "$bad" "$python" "$tool" "$work/summary.json" --out "$bad"
check "suite summary: names the schema" grep -q 'not an etdmpc.run/2 (or /1) record' \
  "$work/bad.err"
head -c 3000 "$work/run.json" > "$work/torn.json"
expect_bad_input "truncated JSON" "$bad" "$python" "$tool" "$work/torn.json" --out "$bad"
check "truncated JSON: malformed" grep -q 'torn.json: malformed JSON' "$work/bad.err"
expect_bad_input "wrong extension" "$work/run.avi" \
  "$python" "$tool" "$work/run.json" --out "$work/run.avi"
check "wrong extension: names --out" grep -q '^error: --out .*\.mp4 or \.gif' "$work/bad.err"
for value in 0 -3 NaN inf abc; do
  expect_bad_input "--fps $value" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" \
    --fps "$value"
  check "--fps $value: names the option" grep -q '^error: --fps ' "$work/bad.err"
done
expect_bad_input "--speed NaN" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" --speed nan
expect_bad_input "--width odd" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" --width 321
expect_bad_input "--width 0" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" --width 0
expect_bad_input "--trail 0" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" --trail 0
expect_bad_input "--from after --to" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" \
  --from 20 --to 10
expect_bad_input "--to past the flight" "$bad" "$python" "$tool" "$work/run.json" --out "$bad" \
  --to 100
check "--to past the flight: says the flight" grep -q 'outside the flight (0 to 29.5 s)' \
  "$work/bad.err"
expect_bad_input "--out without a folder" "$work/none/x.gif" \
  "$python" "$tool" "$work/run.json" --out "$work/none/x.gif"
"$python" -c "import json; d = json.load(open('$work/run.view.json')); d['times'] = d['times'][1:]
json.dump(d, open('$work/other.view.json', 'w'))"
expect_bad_input "--view-data of another record" "$bad" "$python" "$tool" "$work/run.json" \
  --out "$bad" --view-data "$work/other.view.json"
check "--view-data of another record: says so" grep -q '^error: --view-data .*is not of' \
  "$work/bad.err"
expect_bad_input "--view-data not view data" "$bad" "$python" "$tool" "$work/run.json" \
  --out "$bad" --view-data "$work/run.json"
# No ffmpeg on PATH: an mp4 is refused (a gif still needs none).
mkdir -p "$work/bin"
ln -s "$python" "$work/bin/python3"
expect_bad_input "mp4 without ffmpeg" "$bad" env PATH="$work/bin" "$python" "$tool" \
  "$work/run.json" --out "$bad"
check "mp4 without ffmpeg: names the fix" grep -q 'needs ffmpeg.*install it' "$work/bad.err"
check "bad input: no temporary left" test -z "$(ls -A "$work" | grep partial)"

echo "$passes checks passed, $failures failed"
test "$failures" = 0
