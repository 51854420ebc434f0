#!/usr/bin/env bash
# Table 1 with its sensor nets trained on labelled scans (docs/mail-robot.md, "Trained on
# labelled scans"): a guided training run of the unchanged program whose operator weaves 1.5 m
# either side of the goal's line and turns the robot once around every 5 m, then
# mail_supervised retrains netSonar, netX and netY on that run's labelled scans, then the test
# run with those weights. Prints the test report next to the paper's bar.
#   bash scripts/mail-supervised.sh [BUILD_DIR [OUT_DIR [TRAIN_SEED [TEST_SEED]]]]
#   defaults: build out/mail-supervised 21 22
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/mail-supervised}
train_seed=${3:-21}
test_seed=${4:-22}
mail="$build/examples/mail"
supervised="$build/examples/mail_supervised"
for b in "$mail" "$supervised"; do
  [[ -x "$b" ]] || { echo "mail-supervised: $b is not built (cmake --build --preset default)" >&2; exit 1; }
done
mkdir -p "$out"
rm -f "$out/weights.json"
echo "== guided training (weave 1.5 m, a turn every 5 m): $mail --train --time 7200 --seed $train_seed"
CES_GUIDE_WEAVE=1.5 CES_GUIDE_TURN_EVERY=5 "$mail" --train --time 7200 --seed "$train_seed" \
  --weights "$out/weights.json" --trace "$out/train.trace" --report "$out/train.json"
echo "== the sensor nets on the run's labelled scans: $supervised"
"$supervised" --train --seed "$train_seed" --weights "$out/weights.json" -- "$out/train.trace" 5
echo "== test run: $mail --time 1200 --seed $test_seed"
"$mail" --time 1200 --seed "$test_seed" --weights "$out/weights.json" \
  --trace "$out/test.trace" --report "$out/test.json"
/usr/bin/python3 - "$out/test.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
for k in ["deliveries_requested", "deliveries_completed", "wrong_location", "collisions",
          "delivery_error_max_m", "position_rmse_m", "orientation_rmse_rad"]:
    print(f"   {k:24} {t.get(k)}")
PY
