#!/usr/bin/env bash
# Soak run of the mail robot (issue #8, docs/reliability.md): the Table 1 program for 1, 4 and 8
# simulated hours, guided through deliveries (CES_GUIDE=1) so that every part of its loop runs
# while the robot moves, with weights from a short training run. Prints the peak resident memory
# of each run (it must not grow with the simulated time) and checks that every run ends cleanly
# with finite figures in its report (a NaN in any distribution is a ces::error and a non-zero exit).
#   bash scripts/soak.sh [BUILD_DIR [OUT_DIR]]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/soak}
mail="$build/examples/mail"
mkdir -p "$out"
rm -f "$out/weights.json"
"$mail" --train --time 600 --seed 31 --weights "$out/weights.json" --report "$out/train.json"
for hours in 1 4 8; do
  seconds=$((hours * 3600))
  CES_GUIDE=1 /usr/bin/time -f "%M" -o "$out/rss.$hours" \
    "$mail" --time "$seconds" --seed 32 --weights "$out/weights.json" --report "$out/soak.$hours.json"
done
/usr/bin/python3 - "$out" <<'PY'
import json, math, sys
out = sys.argv[1]
peaks = []
for h in (1, 4, 8):
    kb = int(open(f"{out}/rss.{h}").read().split()[-1])
    r = json.load(open(f"{out}/soak.{h}.json"))
    finite = all(v is None or not isinstance(v, float) or math.isfinite(v) for v in r.values())
    peaks.append(kb)
    print(f"{h} h: peak RSS {kb / 1024:.1f} MiB, sim {r['sim_seconds']:.0f} s, wall {r['wall_seconds']:.0f} s, "
          f"distance {r['distance_m']:.0f} m, figures finite: {finite}")
    if not finite:
        sys.exit("soak: a report figure is not finite")
growth = peaks[2] / peaks[0]
print(f"peak RSS 8 h / 1 h: {growth:.3f}")
if growth > 1.10:
    sys.exit("soak: peak memory grew by more than 10% from 1 h to 8 h")
PY
