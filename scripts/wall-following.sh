#!/usr/bin/env bash
# CES's trainable functions on a real robot's 24-sonar ring, beside scikit-learn (docs/learning.md,
# "Real sonar"): examples/wall_following.ces and scikit-learn's logistic regression, MLP (as many
# hidden units as the CES net) and 200-tree random forest, trained and tested on the same splits:
#   chronological — the first 75% of the rows to train, the last 25% to test (neighbouring rows
#                   are nearly equal, so this is the honest split);
#   random10      — stratified random 10-fold cross-validation (every row tested once).
#   bash scripts/wall-following.sh [CSV] OUT [--test-from start|end] [--test-fraction F]
#        [--folds K] [--epochs E] [--seed S] [--rows N] [--build DIR]
# CSV defaults to data/uci-wall-following/sensor_readings_24.csv.gz; --test-from start tests on
# the first F of the rows instead (a held-out check: nothing was chosen on it); --folds 0 leaves
# out the random split; --rows N uses only the first N rows (the suite's short run). Writes
# OUT/report.json (per split and model: accuracy, macro_f1, train_s, predict_us, ece) and
# OUT/confusion.png (CES's and the best peer's confusion matrices); the splits and every model's
# predictions stay in OUT/splits/. Seeds are fixed (--seed, default 1): the same command gives the
# same CES figures but for the times.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
csv="$root/data/uci-wall-following/sensor_readings_24.csv.gz"
out="" test_from=end fraction=0.25 folds=10 epochs="" seed=1 rows=0 build="$root/build"
positional=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --test-from) test_from=$2; shift 2 ;;
    --test-fraction) fraction=$2; shift 2 ;;
    --folds) folds=$2; shift 2 ;;
    --epochs) epochs=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --rows) rows=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    -*) echo "wall-following: unknown option '$1' (--help lists them)" >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
case ${#positional[@]} in
  1) out=${positional[0]} ;;
  2) csv=${positional[0]}; out=${positional[1]} ;;
  *) echo "usage: wall-following.sh [CSV] OUT [options] (--help lists them)" >&2; exit 2 ;;
esac
[[ "$test_from" == start || "$test_from" == end ]] ||
  { echo "wall-following: --test-from is '$test_from', not start or end" >&2; exit 2; }
program="$build/examples/wall_following"
[[ -x "$program" ]] ||
  { echo "wall-following: $program is not built (cmake --build build --target wall_following)" >&2; exit 1; }
py=/usr/bin/python3
helper="$root/scripts/wall-following.py"
# The same hidden-unit count as examples/wall_following.ces's HIDDEN, for the peer MLP.
hidden=$(sed -n 's/^const int HIDDEN = \([0-9]*\);.*/\1/p' "$root/examples/wall_following.ces")
[[ -n "$hidden" ]] || { echo "wall-following: no HIDDEN in examples/wall_following.ces" >&2; exit 1; }
# Both cores for every model (the machine the figures are measured on has two).
export CES_THREADS=2 OMP_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2

rm -rf "$out/splits"
mkdir -p "$out/splits"
echo "== splits of $csv: chronological (test from the $test_from, fraction $fraction), $folds folds"
"$py" "$helper" split "$csv" "$out/splits" --test-from "$test_from" --test-fraction "$fraction" \
  --folds "$folds" --seed "$seed" --rows "$rows"
echo "== CES: $program --train --seed $seed -- TRAIN TEST PREDICTIONS ${epochs}"
for d in "$out/splits/chronological" "$out"/splits/random10/fold-*; do
  [[ -d "$d" ]] || continue
  "$program" --train --seed "$seed" -- "$d/train.csv" "$d/test.csv" "$d/ces.json" $epochs
done
echo "== scikit-learn (standardised inputs; MLP with $hidden hidden units)"
"$py" "$helper" peers "$out/splits" --hidden "$hidden" --seed "$seed"
echo "== report: $out/report.json, $out/confusion.png"
"$py" "$helper" report "$out/splits" "$out"
