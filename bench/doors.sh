#!/usr/bin/env bash
# The mixed-state measurement of docs/performance.md ("Parametric form", mixed states): the
# doors program (tests/programs/doors.ces) with the Gaussian-mixture form on K components against
# the same program on samples with ratio * K particles, over many seeds, in two regimes of the
# range reading. Each line: both filters' position RMSE (mean, median, 10% and 90% quantiles over
# the seeds), time per run, and the paired difference with its standard error.
#
#   bench/doors.sh [build-dir] [seeds] [first-seed]   (defaults: build, 50, 1; seeds 1-50 are the
#                                                     test's and the tuning's; 51 on: held out)
#
# Builds nothing: build the ces_doors target first (it is a test program). About a minute at
# 50 seeds. Prints the CPU (lscpu) first.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
seeds="${2:-50}"
first="${3:-1}"
doors="$build/tests/programs/ces_doors"
[ -x "$doors" ] || { echo "doors.sh: $doors not built (ninja -C $build ces_doors)" >&2; exit 1; }
lscpu | grep -E '^(Model name|CPU\(s\)|Thread|Core)' || true
echo "load before: $(uptime)"
run() { # q r K ratio
  echo "== q = $1, r = $2: mixture K = $3 against samples $4 x K"
  "$doors" --seeds "$seeds" --first-seed "$first" --q "$1" --r "$2" --components "$3" --ratio "$4" | sed -n "2,4p" || true
}
# Informative readings (the test's regime, sd 0.02 against 0.2 of odometry noise per step).
for k in 5 10 20 50; do run 0.04 0.0004 "$k" 10; done
run 0.04 0.0004 10 1
run 0.04 0.0004 10 100
# Weak readings (sd 0.3 against 0.1): the sampled filter is near its best at 100 particles.
for k in 10 20; do run 0.01 0.09 "$k" 10; done
run 0.01 0.09 200 10
echo "load after: $(uptime)"
