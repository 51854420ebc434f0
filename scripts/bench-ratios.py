#!/usr/bin/env python3
"""Print <case>_ces / <case>_baseline time ratios from Google Benchmark JSON output.

Usage: build/bench/ces_bench --benchmark_format=json | scripts/bench-ratios.py
"""
import json
import sys

data = json.load(sys.stdin)
times = {}
for b in data["benchmarks"]:
    if b.get("run_type", "iteration") != "iteration":
        continue
    times[b["name"]] = (b["real_time"], b["time_unit"])

print(f"{'case':<32} {'ces':>12} {'baseline':>12} {'ratio':>7}")
for name, (t, unit) in sorted(times.items()):
    # Pairs: <case>_ces and <case>_baseline, optionally with the same /argument suffix.
    case, _, arg = name.partition("/")
    if not case.endswith("_ces"):
        continue
    base_name = case[: -len("_ces")] + "_baseline" + ("/" + arg if arg else "")
    base = times.get(base_name)
    if base is None:
        continue
    label = case[: -len("_ces")] + ("/" + arg if arg else "")
    print(f"{label:<32} {t:>10.3f}{unit:>2} {base[0]:>10.3f}{base[1]:>2} {t / base[0]:>7.2f}")

# Growth of the unpaired scaling benchmarks: the exponent of time ~ N^k between the smallest
# and the largest N.
import math
growth = {}
for name, (t, unit) in times.items():
    case, _, arg = name.partition("/")
    if case.endswith("_growth") and arg.isdigit():
        growth.setdefault(case, []).append((int(arg), t))
for case, points in sorted(growth.items()):
    points.sort()
    (n0, t0), (n1, t1) = points[0], points[-1]
    k = math.log(t1 / t0) / math.log(n1 / n0)
    print(f"{case}: N {n0} -> {n1}, time x{t1 / t0:.1f}, exponent {k:.2f}")
