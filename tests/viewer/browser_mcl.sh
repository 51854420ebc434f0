#!/usr/bin/env bash
# The viewer on a real ces-mcl trace in headless chromium (docs/debugging.md, "ces-mcl"): the
# kidnapped run on the first 150 scans of the intel log (3,000 particles, seed 5: the filter finds
# the robot, loses it at the carry and finds it again), its page driven by browser.js (the map's
# particles move with the slider, the carry's event moves the slider to it); the same trace cut
# before its end line is refused. The screenshot stays in OUT.
#   bash browser_mcl.sh CES_MCL CES_VIEW NODE_MODULES LOG OUT
set -euo pipefail
mcl=$1 view=$2 modules=$3 log=$4 out=$5
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out" && mkdir -p "$out"
"$mcl" --log "$log" --mode kidnapped --particles 3000 --seed 5 --out "$out/mcl" \
  --trace "$out/run.trace" >"$out/run.log" 2>&1 || { echo "ces-mcl failed: $(tail -3 "$out/run.log")"; exit 1; }
"$view" "$out/run.trace" -o "$out/page"
# Truncated (killed before its end line): refused, naming the file and the last line.
head -n -1 "$out/run.trace" >"$out/cut.trace"
if "$view" "$out/cut.trace" -o "$out/cut-page" 2>"$out/cut.err"; then
  echo "ces-view accepted a truncated trace"; exit 1
fi
grep -q "cut.trace:[0-9]*: truncated: the trace ends after [0-9]* cycles" "$out/cut.err" ||
  { echo "unclear message for a truncated trace: $(cat "$out/cut.err")"; exit 1; }
echo "refused: $(cat "$out/cut.err")"
[ ! -e "$out/cut-page" ] || { echo "a page was written for the truncated trace"; exit 1; }
NODE_PATH=$modules node "$here/browser.js" "$out/page" "$out/screenshot.png"
