#!/usr/bin/env bash
# Runs ces-mcl and the MRPT peer ces_mrpt_mcl on one laser log with the same options and puts
# their reports side by side (docs/localization.md).
#   scripts/mcl-compare.sh LOG OUT [ces-mcl options]
# OUT/ces and OUT/mrpt get each filter's report.json, trajectory.csv and mcl.png; OUT/compare.json
# is {"ces": {...}, "mrpt": {...}}, the two report.json objects, written atomically.
# The binaries are looked for in ${CES_BUILD:-build} (examples/ces-mcl, peers/mrpt/ces_mrpt_mcl)
# unless CES_MCL / MRPT_MCL name them.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scripts/mcl-compare.sh LOG OUT [ces-mcl options]

Runs ces-mcl and ces_mrpt_mcl (MRPT 2.5's CMonteCarloLocalization2D) on LOG with the same
options, into OUT/ces and OUT/mrpt, writes OUT/compare.json {"ces": report, "mrpt": report}
and prints the two side by side.

Options passed to both: --map MAP.yaml  --mode tracking|global|kidnapped  --particles N
                        --odom-noise A1,A2,A3,A4  --seed S   (--out is set by this script)
Environment: CES_BUILD  the build directory (default: build)
             CES_MCL, MRPT_MCL  the two binaries (default: found in CES_BUILD)
example: scripts/mcl-compare.sh data/radish/intel-corrected.log.gz out/intel --odom-noise 0,0,0,0
EOF
}

for a in "$@"; do
  if [ "$a" = "--help" ] || [ "$a" = "-h" ]; then usage; exit 0; fi
done
if [ $# -lt 2 ]; then usage >&2; exit 2; fi
log=$1 out=$2
shift 2
for a in "$@"; do
  if [ "$a" = "--out" ] || [[ "$a" == --out=* ]]; then
    echo "mcl-compare: --out is set by this script (OUT/ces, OUT/mrpt)" >&2; exit 2
  fi
done
if [ ! -f "$log" ]; then echo "mcl-compare: no log file $log" >&2; exit 2; fi

build=${CES_BUILD:-build}
find_binary() { # $1: explicit path or empty, rest: candidates under $build
  local given=$1; shift
  if [ -n "$given" ]; then
    [ -x "$given" ] && { echo "$given"; return 0; }
    return 1
  fi
  for c in "$@"; do [ -x "$build/$c" ] && { echo "$build/$c"; return 0; }; done
  return 1
}
ces_bin=$(find_binary "${CES_MCL:-}" examples/ces-mcl examples/ces_mcl bin/ces-mcl) || {
  echo "mcl-compare: ces-mcl not found (looked for ${CES_MCL:-$build/examples/ces-mcl}; build it:" \
       "cmake --build $build --target ces_mcl, or set CES_BUILD or CES_MCL)" >&2; exit 1; }
mrpt_bin=$(find_binary "${MRPT_MCL:-}" peers/mrpt/ces_mrpt_mcl bin/ces_mrpt_mcl) || {
  echo "mcl-compare: ces_mrpt_mcl not found (looked for ${MRPT_MCL:-$build/peers/mrpt/ces_mrpt_mcl};" \
       "build it: cmake --build $build --target ces_mrpt_mcl (needs libmrpt-dev), or set" \
       "CES_BUILD or MRPT_MCL)" >&2; exit 1; }

mkdir -p "$out"
echo "== ces-mcl: $ces_bin --log $log $* --out $out/ces"
"$ces_bin" --log "$log" "$@" --out "$out/ces"
echo "== mrpt:    $mrpt_bin --log $log $* --out $out/mrpt"
"$mrpt_bin" --log "$log" "$@" --out "$out/mrpt"

/usr/bin/python3 - "$out" <<'EOF'
import json, os, sys, tempfile
out = sys.argv[1]
reports = {}
for name in ("ces", "mrpt"):
    with open(os.path.join(out, name, "report.json")) as f:
        reports[name] = json.load(f)
fd, tmp = tempfile.mkstemp(dir=out, prefix=".compare.json.")
try:
    with os.fdopen(fd, "w") as f:
        json.dump(reports, f, indent=2)
        f.write("\n")
    os.chmod(tmp, 0o644)
    os.replace(tmp, os.path.join(out, "compare.json"))
except BaseException:
    os.unlink(tmp)
    raise

def show(v):
    if v is None: return "-"
    if isinstance(v, float): return f"{v:.4g}"
    if isinstance(v, list): return ",".join(show(x) for x in v)
    return str(v)
keys = ["log", "mode", "particles", "scans", "position_rmse_m", "heading_rmse_deg",
        "max_error_m", "lost_fraction", "converged_after_s", "recovered_after_s",
        "updates_per_s", "update_seconds", "odom_noise", "seed"]
keys += [k for k in reports["ces"] if k not in keys and k != "filter"]
ces, mrpt = reports["ces"], reports["mrpt"]
rows = []
for k in keys:
    if k not in ces and k not in mrpt: continue
    a, b = show(ces.get(k)), show(mrpt.get(k))
    if k == "log": a, b = os.path.basename(a), os.path.basename(b)
    rows.append((k, a, b))
w = max(len(k) for k, _, _ in rows)
c = max([14] + [max(len(a), len(b)) for _, a, b in rows])
print(f"{'':{w}}  {'ces':>{c}}  {'mrpt':>{c}}")
for k, a, b in rows:
    print(f"{k:{w}}  {a:>{c}}  {b:>{c}}")
print(f"wrote {os.path.join(out, 'compare.json')}")
EOF
