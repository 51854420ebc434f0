#!/usr/bin/env bash
# The mail-robot pipeline (docs/mail-robot.md): every training stage of examples/mail.ces, its
# 1200 s test run, its gesture test session and its 2-hour delivery run, then the reports against
# the paper's bar, point by point, and the figures. CES_WORLD (a world file) is honoured by every
# stage; without it the simulator's built-in corridor is used.
#   bash scripts/mail-demo.sh [BUILD_DIR [OUT_DIR [TRAIN_SEED [TEST_SEED [GESTURE_SEED]]]]]
#   defaults: build out/mail 101 202 303
# Stages (all training data from one 7200 s guided run in the world being tested):
#   1. mail --train, guided: the operator drives the deliveries on the true pose, weaving across
#      the corridor and turning once around every 5 m; the program trains its gesture nets and
#      the run's trace records every scan with its true pose;
#   2. mail_sensors --train: the sensor nets trained on that trace's labelled scans;
#   3. the test run (1200 s), the gesture session (300 s at home, fresh images) and the 2-hour
#      delivery run, each with the trained weights and its own seed.
# Writes OUT/weights.json, OUT/train.json, OUT/test.json, OUT/gestures.json, OUT/long.json,
# OUT/bar.json (the bar's points and the training time) and the figures.
# CES_MAIL_PROGRAM=table1 runs the paper's program as printed instead (examples/table1.ces):
# stage 1 only, on the operator's default route, its nets trained by its own training lines.
# CES_MAIL_LONG=0 leaves out the 2-hour run.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/mail}
train_seed=${3:-101}
test_seed=${4:-202}
gesture_seed=${5:-303}
program=${CES_MAIL_PROGRAM:-mail}
[[ "$program" == mail || "$program" == table1 ]] ||
  { echo "mail-demo: CES_MAIL_PROGRAM is '$program', not mail or table1" >&2; exit 1; }
mail="$build/examples/$program"
sensors="$build/examples/mail_sensors"
for b in "$mail" "$sensors"; do
  [[ -x "$b" ]] || { echo "mail-demo: $b is not built (cmake --build --preset default)" >&2; exit 1; }
done
mkdir -p "$out"
rm -f "$out/weights.json"
echo "== world: ${CES_WORLD:-the built-in corridor}"
start=$(date +%s.%N)
echo "== stage 1, guided data run: $mail --train --time 7200 --seed $train_seed"
if [[ "$program" == mail ]]; then
  export CES_GUIDE_WEAVE=${CES_GUIDE_WEAVE:-1.5} CES_GUIDE_TURN_EVERY=${CES_GUIDE_TURN_EVERY:-5}
fi
"$mail" --train --time 7200 --seed "$train_seed" --weights "$out/weights.json" \
  --trace "$out/train.trace" --report "$out/train.json"
unset CES_GUIDE_WEAVE CES_GUIDE_TURN_EVERY
if [[ "$program" == mail ]]; then
  echo "== stage 2, the sensor and gesture nets on the run's labelled trace: $sensors"
  "$sensors" --train --seed "$train_seed" --weights "$out/weights.json" -- "$out/train.trace"
fi
end=$(date +%s.%N)
echo "== test run: $mail --time 1200 --seed $test_seed"
"$mail" --time 1200 --seed "$test_seed" --weights "$out/weights.json" \
  --trace "$out/test.trace" --report "$out/test.json"
echo "== gesture test session: CES_GUIDE=hold $mail --time 300 --seed $gesture_seed (kept at home)"
CES_GUIDE=hold "$mail" --time 300 --seed "$gesture_seed" --weights "$out/weights.json" \
  --report "$out/gestures.json"
if [[ "${CES_MAIL_LONG:-1}" != 0 ]]; then
  echo "== 2-hour delivery run: $mail --time 7200 --seed $test_seed"
  "$mail" --time 7200 --seed "$test_seed" --weights "$out/weights.json" --report "$out/long.json"
fi
/usr/bin/python3 scripts/mail-bar.py "$out" "$start" "$end"
/usr/bin/python3 scripts/mail-figures.py "$out/train.trace" "$out/test.trace" "$out"
