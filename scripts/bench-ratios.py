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

print(f"{'case':<28} {'ces':>12} {'baseline':>12} {'ratio':>7}")
for name, (t, unit) in sorted(times.items()):
    if not name.endswith("_ces"):
        continue
    case = name[: -len("_ces")]
    base = times.get(case + "_baseline")
    if base is None:
        continue
    print(f"{case:<28} {t:>10.3f}{unit:>2} {base[0]:>10.3f}{base[1]:>2} {t / base[0]:>7.2f}")
