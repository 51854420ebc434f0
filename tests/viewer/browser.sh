#!/usr/bin/env bash
# The viewer on a real mail trace in headless chromium (docs/debugging.md): the mail robot
# trains 120 simulated seconds (its nets' weights, as the lifecycle test makes them), then runs
# 300 s with them on seed 11, a run in which it bumps into a wall once; ces-view makes the page
# and browser.js drives chromium through it. The screenshot stays in OUT.
#   bash browser.sh MAIL CES_VIEW NODE_MODULES OUT
set -euo pipefail
mail=$1 view=$2 modules=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out" && mkdir -p "$out"
"$mail" --train --time 120 --seed 3 --weights "$out/weights.json" >"$out/train.log" 2>&1 ||
  { echo "the training run failed: $(tail -3 "$out/train.log")"; exit 1; }
"$mail" --time 300 --seed 11 --weights "$out/weights.json" --report "$out/run.json" \
  --trace "$out/run.trace" >"$out/run.log" 2>&1 || { echo "the run failed: $(tail -3 "$out/run.log")"; exit 1; }
"$view" "$out/run.trace" -o "$out/page"
NODE_PATH=$modules node "$here/browser.js" "$out/page" "$out/screenshot.png"
