#!/usr/bin/env bash
# The mail robot's pipeline (scripts/mail-demo.sh) for several seed triples, and one table of
# the bar's figures, a row per triple (docs/mail-robot.md, "Measured").
#   bash scripts/mail-seeds.sh BUILD_DIR OUT_DIR TRAIN/TEST/GESTURE ...
#   e.g. CES_WORLD=examples/worlds/hall3.json bash scripts/mail-seeds.sh build out/hall3 1001/1002/1003
# Each triple's outputs go to OUT_DIR/TRAIN/ (its log to OUT_DIR/TRAIN.log); the table goes to
# standard output and OUT_DIR/table.md.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 3 ]] || { echo "usage: mail-seeds.sh BUILD_DIR OUT_DIR TRAIN/TEST/GESTURE ..." >&2; exit 1; }
build=$1
out=$2
shift 2
mkdir -p "$out"
dirs=()
for triple in "$@"; do
  IFS=/ read -r train test gesture <<<"$triple"
  [[ -n "$train" && -n "$test" && -n "$gesture" ]] ||
    { echo "mail-seeds: '$triple' is not TRAIN/TEST/GESTURE" >&2; exit 1; }
  echo "== $triple (${CES_WORLD:-built-in corridor})" >&2
  bash scripts/mail-demo.sh "$build" "$out/$train" "$train" "$test" "$gesture" >"$out/$train.log" 2>&1 ||
    { echo "mail-seeds: the pipeline failed for $triple, see $out/$train.log" >&2; exit 1; }
  dirs+=("$out/$train")
done
/usr/bin/python3 - "$out/table.md" "${dirs[@]}" <<'PY'
import json, sys
def load(d, n):
    return json.load(open(f"{d}/{n}.json"))
def m(v, unit=" m"):
    return "—" if v is None else f"{v:.2f}{unit}"
rows = ["| seeds | test: delivered / requested | wrong place | collisions | largest delivery error | "
        "position RMSE | 2 h: delivered / requested, wrong, collisions | 2 h: largest position error | "
        "gesture error (images) | training wall | bar |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
for d in sys.argv[2:]:
    t, g, l, b = load(d, "test"), load(d, "gestures"), load(d, "long"), load(d, "bar")
    seeds = f"{load(d, 'train')['seed']}/{t['seed']}/{g['seed']}"
    rows.append(f"| {seeds} | {t['deliveries_completed']} / {t['deliveries_requested']} | "
                f"{t['wrong_location']} | {t['collisions']} | {m(t['delivery_error_max_m'])} | "
                f"{m(t['position_rmse_m'])} | {l['deliveries_completed']} / {l['deliveries_requested']}, "
                f"{l['wrong_location']}, {l['collisions']} | {m(l['position_error_max_m'])} | "
                f"{100 * g['gesture_error_rate']:.1f}% ({g['gesture_test_examples']}) | "
                f"{b['training_wall_seconds']:.0f} s | {'met' if b['all'] else 'NOT met'} |")
text = "\n".join(rows) + "\n"
open(sys.argv[1], "w").write(text)
print(text, end="")
PY
