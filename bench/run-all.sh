#!/usr/bin/env bash
# Every performance figure of docs/performance.md in one run: the C++ benchmark (each CES case
# beside its hand-written twin, and the particle filter beside Orocos BFL's when ces_bench was
# built with BFL) and the numpy peer, then one table of ratios (ces/baseline, ces/peer,
# ces/numpy).
#
#   bench/run-all.sh [build-dir] [repetitions]       (defaults: build, 3)
#   THREADS=compare bench/run-all.sh ...              also every CES case on 1 and on 2 threads
#
# Builds nothing: build the ces_bench target first. Writes the raw JSON to $OUT (default: a
# scratch directory, removed afterwards) and prints the table of scripts/bench-ratios.py.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
reps="${2:-3}"
bench="$build/bench/ces_bench"
py=/usr/bin/python3 # Debian's python3 with python3-numpy (a pyenv python3 may lack numpy)
[ -x "$bench" ] || { echo "run-all.sh: $bench not built (cmake --build $build --target ces_bench)" >&2; exit 1; }
"$py" -c 'import numpy' 2>/dev/null || { echo "run-all.sh: $py has no numpy (apt-get install python3-numpy)" >&2; exit 1; }

out="${OUT:-}"
if [ -z "$out" ]; then
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"

echo "load before: $(uptime)" >&2
"$bench" --benchmark_format=json --benchmark_repetitions="$reps" \
  --benchmark_report_aggregates_only=false ${BENCH_FILTER:+--benchmark_filter="$BENCH_FILTER"} \
  > "$out/ces.json"
"$py" "$here/bench/numpy_peer.py" --repeats "$reps" > "$out/numpy.json"
echo "load after:  $(uptime)" >&2
if [ "${THREADS:-}" = compare ]; then
  for t in 1 2; do
    CES_THREADS=$t "$bench" --benchmark_format=json --benchmark_repetitions="$reps" \
      --benchmark_report_aggregates_only=false ${BENCH_FILTER:+--benchmark_filter="$BENCH_FILTER"} \
      > "$out/ces_threads$t.json"
  done
  echo "load after the thread runs: $(uptime)" >&2
fi
"$py" "$here/scripts/bench-ratios.py" "$out/ces.json" "$out/numpy.json"
if [ "${THREADS:-}" = compare ]; then
  echo
  "$py" "$here/scripts/bench-ratios.py" --threads "$out/ces_threads1.json" "$out/ces_threads2.json"
fi
