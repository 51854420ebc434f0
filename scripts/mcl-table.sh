#!/usr/bin/env bash
# The localization table of docs/localization.md: ces-mcl and the MRPT peer (scripts/mcl-compare.sh)
# on every log of data/radish in every mode, then OUT/table.md (the table), OUT/summary.json (every
# pair of reports) and the issue's bars checked per row.
#   scripts/mcl-table.sh OUT [--seed S] [--logs "intel csail ..."] [--modes "tracking global kidnapped"]
#                           [--ces-only] [-- more ces-mcl options]
# --ces-only runs ces-mcl alone (a check on other seeds: the issue's own bars, no peer bars).
# A cell whose report exists is kept (a rerun resumes).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; }
[ $# -ge 1 ] || { usage >&2; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
out=$1; shift
seed=1
logs="intel csail freiburg-079 freiburg-101 seattle"
modes="tracking global kidnapped"
extra=()
ces_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed=$2; shift 2 ;;
    --logs) logs=$2; shift 2 ;;
    --modes) modes=$2; shift 2 ;;
    --ces-only) ces_only=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) usage; exit 0 ;;
    *) echo "mcl-table: unknown option $1" >&2; usage >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
for mode in $modes; do
  for log in $logs; do
    dir="$out/$log-$mode"
    if [ -f "$dir/compare.json" ]; then echo "== $log $mode: done before, kept"; continue; fi
    echo "== $log $mode (seed $seed)"
    if [ $ces_only = 1 ]; then
      "${CES_MCL:-${CES_BUILD:-build}/examples/ces-mcl}" --log "data/radish/$log-corrected.log.gz" \
        --mode "$mode" --seed "$seed" "${extra[@]}" --out "$dir/ces" > "$out/$log-$mode.log" 2>&1 &&
        /usr/bin/python3 -c 'import json,sys; json.dump({"ces": json.load(open(sys.argv[1]))}, open(sys.argv[2], "w"), indent=2)' \
          "$dir/ces/report.json" "$dir/compare.json" || echo "mcl-table: $log $mode failed, see $out/$log-$mode.log" >&2
      tail -n 1 "$out/$log-$mode.log"
      continue
    fi
    bash scripts/mcl-compare.sh "data/radish/$log-corrected.log.gz" "$dir" --mode "$mode" \
      --seed "$seed" "${extra[@]}" > "$out/$log-$mode.log" 2>&1 || {
        echo "mcl-table: $log $mode failed, see $out/$log-$mode.log" >&2; continue; }
    tail -n 4 "$out/$log-$mode.log"
  done
done
/usr/bin/python3 - "$out" "$logs" "$modes" <<'PY'
import json, os, sys
out, logs, modes = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
rows, summary, misses = [], {}, []
def f(v, fmt):
    return "–" if v is None else fmt.format(v)
for mode in modes:
    for log in logs:
        p = os.path.join(out, f"{log}-{mode}", "compare.json")
        if not os.path.exists(p):
            rows.append(f"| {log} | {mode} | (failed) | | | | | | |"); misses.append(f"{log} {mode}: no result"); continue
        c = json.load(open(p)); summary[f"{log}-{mode}"] = c
        for name in [n for n in ("ces", "mrpt") if n in c]:
            r = c[name]
            rows.append("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
                log, mode, name, r["particles"], f(r["position_rmse_m"], "{:.3f}"),
                f(r["max_error_m"], "{:.2f}"), f(100 * r["lost_fraction"], "{:.1f}"),
                f(r.get("converged_at_fraction"), "{:.2f}"), f(r.get("recovered_after_s"), "{:.1f}"),
                f(r["updates_per_s"], "{:.0f}")))
        ces, mrpt = c["ces"], c.get("mrpt")
        if mode == "tracking" and (ces["position_rmse_m"] > 0.15 or ces["max_error_m"] > 1.0):
            misses.append(f"{log} {mode}: ces RMSE {ces['position_rmse_m']:.3f} m, max {ces['max_error_m']:.2f} m")
        if mode != "tracking":
            cf = ces.get("converged_at_fraction")
            if cf is None or cf > 0.3: misses.append(f"{log} {mode}: ces converged at {cf}")
            if ces["lost_fraction"] > 0.05: misses.append(f"{log} {mode}: ces lost {ces['lost_fraction']:.3f}")
        if mode == "kidnapped" and ces.get("recovered_after_s") is None:
            misses.append(f"{log} {mode}: ces did not recover")
        if mrpt is None: continue
        if ces["position_rmse_m"] > mrpt["position_rmse_m"] + 0.02: misses.append(f"{log} {mode}: RMSE above MRPT's + 2 cm")
        if ces["lost_fraction"] > mrpt["lost_fraction"]: misses.append(f"{log} {mode}: lost share above MRPT's")
        if ces["updates_per_s"] < mrpt["updates_per_s"]: misses.append(f"{log} {mode}: slower than MRPT")
head = ("| log | mode | filter | particles | position RMSE m | max error m | lost % | converged at | "
        "recovered after s | updates/s |\n|---|---|---|---|---|---|---|---|---|---|\n")
table = head + "\n".join(rows) + "\n"
with open(os.path.join(out, "table.md"), "w") as t: t.write(table)
with open(os.path.join(out, "summary.json"), "w") as s: json.dump({"runs": summary, "misses": misses}, s, indent=2)
print(table)
print("bars missed:" if misses else "every bar met", *misses, sep="\n  ")
PY
