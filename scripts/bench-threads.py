#!/usr/bin/env python3
"""Print every CES case of ces_bench on one thread beside the same case on two, with its
hand-written baseline (or peer) from each run.

Usage:
  scripts/bench-threads.py one-thread.json two-threads.json

The two files are Google Benchmark JSON from `CES_THREADS=1 ces_bench` and `CES_THREADS=2
ces_bench` (bench/run-all.sh with THREADS=compare makes both). The baselines and peers do not
use the runtime's threads: their times in the two runs show the machine's noise between them.
Columns: CES time at 1 and 2 threads, their ratio (2/1: below 1 the second thread pays), and
ces/baseline (or ces/peer) in each run. Medians of the repetitions, as scripts/bench-ratios.py.
"""
import importlib.util
import os
import sys

_spec = importlib.util.spec_from_file_location(
    "bench_ratios", os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench-ratios.py"))
_ratios = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ratios)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: bench-threads.py one-thread.json two-threads.json")
    with open(sys.argv[1]) as a, open(sys.argv[2]) as b:
        one, two = _ratios.load([a]), _ratios.load([b])
    head = (f"{'case':<24} {'ces 1 thread':>14} {'ces 2 threads':>14} {'2/1':>6} "
            f"{'vs':>9} {'1 thread':>9} {'2 threads':>9}")
    print(head)
    print("-" * len(head))
    for name in sorted(one):
        case, _, arg = name.partition("/")
        if not case.endswith("_ces") or name not in two:
            continue
        stem, suffix = case[: -len("_ces")], "/" + arg if arg else ""
        other, kind = None, ""
        for k in ("baseline", "peer"):
            if stem + "_" + k + suffix in one:
                other, kind = stem + "_" + k + suffix, k
                break
        s1, s2 = _ratios.seconds(one[name]), _ratios.seconds(two[name])

        def vs(times, s):
            return f"{s / _ratios.seconds(times[other]):.2f}" if other and other in times else ""

        print(f"{stem + suffix:<24} {_ratios.fmt_time(one[name]):>14} "
              f"{_ratios.fmt_time(two[name]):>14} {s2 / s1:>6.2f} {kind:>9} "
              f"{vs(one, s1):>9} {vs(two, s2):>9}")


if __name__ == "__main__":
    main()
