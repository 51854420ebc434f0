#!/usr/bin/env bash
# Soak run of the mail robot (docs/reliability.md): the paper's program, examples/table1.ces,
# for 8 simulated hours, guided through deliveries (CES_GUIDE=1) so that every part of its loop runs while the
# robot moves, with weights from a short training run. The report gives, at each simulated hour,
# the process's peak resident memory and the heap bytes in use. Memory must not grow with the
# simulated time: the heap in use at the last hour within 5% of the first hour's (a leak of even
# 100 bytes a cycle would add 0.7 MiB over 7 hours). The peak may rise by a bounded step: a
# kernel density estimate of widely spread samples takes its grid's cap (65,536 cells, about
# 1.3 MiB while it lives), and the peak keeps the largest such moment for good; at most 12 MiB
# above the first hour's (a Table 1 cycle holds at most 7 estimates). Every figure must be finite: a NaN in a distribution is a
# ces::error and a non-zero exit; the report's error figures must be numbers, not null.
# CTest runs it as "robot program: 8 simulated hours".
#   bash scripts/soak.sh [BUILD_DIR [OUT_DIR [HOURS]]]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/soak}
hours=${3:-8}
mail="$build/examples/table1"
mkdir -p "$out"
rm -f "$out/weights.json"
"$mail" --train --time 600 --seed 31 --weights "$out/weights.json" --report "$out/train.json"
CES_GUIDE=1 "$mail" --time $((hours * 3600)) --seed 32 --weights "$out/weights.json" \
  --report "$out/soak.json"
/usr/bin/python3 - "$out/soak.json" "$hours" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1]))
hours = int(sys.argv[2])
rss, heap = r["peak_rss_mib_by_hour"], r["heap_in_use_mib_by_hour"]
if len(rss) != hours or len(heap) != hours:
    sys.exit(f"soak: {len(rss)}/{len(heap)} hourly memory figures, expected {hours}")
for h in sorted({1, min(4, hours), hours}):
    print(f"{h} h: peak RSS {rss[h - 1]:.2f} MiB, heap in use {heap[h - 1]:.3f} MiB")
print(f"sim {r['sim_seconds']:.0f} s, wall {r['wall_seconds']:.0f} s, distance {r['distance_m']:.0f} m, "
      f"{r['scans']} scans, position RMSE {r['position_rmse_m']}, orientation RMSE {r['orientation_rmse_rad']}")
for key in ("position_rmse_m", "orientation_rmse_rad", "gesture_error_rate", "distance_m"):
    v = r[key]
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        sys.exit(f"soak: {key} is {v}, not a finite number")
growth, heap_growth = rss[-1] / rss[0], heap[-1] / heap[0]
print(f"{hours} h / 1 h: peak RSS {growth:.3f}, heap in use {heap_growth:.3f}")
if heap_growth > 1.05:
    sys.exit(f"soak: the heap in use grew by more than 5% from 1 h to {hours} h")
if rss[-1] > rss[0] + 12.0:
    sys.exit(f"soak: peak memory grew by more than 12 MiB from 1 h to {hours} h")
PY
