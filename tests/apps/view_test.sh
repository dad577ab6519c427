#!/usr/bin/env bash
# etdmpc view in a real browser: a short flight of six UAVs past a zone on their route, its replay
# page opened in headless Chromium and driven over the DevTools protocol (view_browser.py: no
# console error, drawn positions equal to the record's states, each UAV's colour under it, a
# screenshot of the zone passage saved as OUT_DIR/view_replay.png). Chromium missing is a
# failure, not a skip: scripts/bootstrap installs it.
# Usage: view_test.sh ETDMPC_BINARY SOURCE_DIR OUT_DIR
set -u
etdmpc=$(realpath "$1")
src=$2
out_dir=$3
source "$(dirname "$0")/../test_support.sh"

"$etdmpc" generate --agents 6 --formation ring --topology knn:3 --zones 1 \
  --zone-placement on-route --seed 1 --out "$work/ring.json" >/dev/null
check "generate" test -s "$work/ring.json"
# 90 s: past the middle of the zone passage (the zone sits about 45 s down the route).
"$etdmpc" run "$work/ring.json" --set timing.duration_s=90 --out "$work/ring-run.json" >/dev/null
check "run" test -s "$work/ring-run.json"
"$etdmpc" view "$work/ring-run.json" > "$work/view.out"; rc=$?
check "view exit code" test "$rc" = 0
check "view writes beside the record" test -s "$work/ring-run.json.html"
check "view says what it wrote" grep -q 'ring-run.json.html: replay of 6 UAV(s) over 180 instants' \
  "$work/view.out"
check "the page loads nothing from the network" \
  bash -c "! grep -Eq '(src|href)=\"(https?:)?//' '$work/ring-run.json.html'"

mkdir -p "$out_dir"
/usr/bin/python3 "$src/tests/apps/view_browser.py" "$work/ring-run.json.html" "$work/ring-run.json" \
  --screenshot "$out_dir/view_replay.png"; rc=$?
check "the page in Chromium (view_browser.py)" test "$rc" = 0
check "the screenshot is saved" test -s "$out_dir/view_replay.png"

echo "$passes passed, $failures failed"
test "$failures" = 0
