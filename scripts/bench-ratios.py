#!/usr/bin/env python3
"""Print one table of time ratios from Google Benchmark JSON output (and the numpy peer's).

Usage:
  build/bench/ces_bench --benchmark_format=json | scripts/bench-ratios.py
  scripts/bench-ratios.py ces.json numpy.json        (any number of JSON files)
  scripts/bench-ratios.py --threads one-thread.json two-threads.json

Pairs: <case>_ces with <case>_baseline (the hand-written C++), with <case>_peer (the same work
with a robotics library: bench/pf_peer.cpp, Orocos BFL) and with <case>_numpy
(bench/numpy_peer.py), each optionally with the same /argument suffix. With
--benchmark_repetitions the median of the repetitions is used (Google Benchmark's "median"
aggregate when present, else the median of the iteration rows). Also prints the growth exponent
k of time ~ N^k between the smallest and largest N of every case run at several N, and the
kernels on each instruction-set path (kernel_<name>/<path>, bench/ces_bench.cpp) side by side,
a path the CPU could not run marked as skipped.

--threads: every CES case on one thread beside the same case on two (`CES_THREADS=1 ces_bench`
and `CES_THREADS=2 ces_bench`; bench/run-all.sh with THREADS=compare makes both), with its
baseline (or peer) from each run. The baselines and peers do not use the runtime's threads:
their times in the two runs show the machine's noise between them. Columns: CES time at 1 and 2
threads, their ratio (2/1: below 1 the second thread pays), and ces/baseline (or ces/peer) in
each run.
"""
import json
import math
import statistics
import sys


def case_name(name):
    """The name without Google Benchmark's option suffixes ("/iterations:10", "/manual_time")."""
    parts = name.split("/")
    return "/".join([parts[0]] + [p for p in parts[1:] if ":" not in p and p not in ("manual_time", "real_time")])


SKIPPED = set()  # names of the rows that reported an error (a kernel path the CPU lacks)


def load(streams):
    rows = {}    # name -> list of (time, unit) iteration rows
    medians = {}  # name -> (time, unit) from the "median" aggregate
    for f in streams:
        data = json.load(f)
        for b in data["benchmarks"]:
            if b.get("error_occurred"):
                SKIPPED.add(case_name(b.get("run_name", b["name"])))
                continue
            if b.get("run_type", "iteration") == "aggregate":
                if b.get("aggregate_name") == "median":
                    medians[case_name(b["run_name"])] = (b["real_time"], b["time_unit"])
                continue
            rows.setdefault(case_name(b.get("run_name", b["name"])), []).append((b["real_time"], b["time_unit"]))
    times = {}
    for name, r in rows.items():
        times[name] = (statistics.median(t for t, _ in r), r[0][1])
    times.update(medians)
    return times


SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def seconds(tu):
    return tu[0] * SCALE[tu[1]]


def fmt_time(tu):
    return "" if tu is None else f"{tu[0]:.3f} {tu[1]}"


def pairs(times, compared_only=True):
    """(row name, the CES case, {kind: the case it is compared with}) for every <case>_ces in
    `times` (with compared_only: that has a baseline, a peer or a numpy case), in name order."""
    for name in sorted(times):
        case, _, arg = name.partition("/")
        if not case.endswith("_ces"):
            continue
        stem, suffix = case[: -len("_ces")], "/" + arg if arg else ""
        others = {k: stem + "_" + k + suffix for k in ("baseline", "peer", "numpy")
                  if stem + "_" + k + suffix in times}
        if others or not compared_only:
            yield stem + suffix, name, others


def threads_table(one, two):
    head = (f"{'case':<24} {'ces 1 thread':>14} {'ces 2 threads':>14} {'2/1':>6} "
            f"{'vs':>9} {'1 thread':>9} {'2 threads':>9}")
    print(head)
    print("-" * len(head))
    for row, name, others in pairs(one, compared_only=False):
        if name not in two:
            continue
        kind = next((k for k in ("baseline", "peer") if k in others), "")
        other = others.get(kind)
        s1, s2 = seconds(one[name]), seconds(two[name])

        def vs(times, s):
            return f"{s / seconds(times[other]):.2f}" if other and other in times else ""

        print(f"{row:<24} {fmt_time(one[name]):>14} {fmt_time(two[name]):>14} {s2 / s1:>6.2f} "
              f"{kind:>9} {vs(one, s1):>9} {vs(two, s2):>9}")


def main():
    if sys.argv[1:2] == ["--threads"]:
        if len(sys.argv) != 4:
            sys.exit("usage: bench-ratios.py --threads one-thread.json two-threads.json")
        with open(sys.argv[2]) as a, open(sys.argv[3]) as b:
            return threads_table(load([a]), load([b]))
    streams = [open(p) for p in sys.argv[1:]] or [sys.stdin]
    times = load(streams)

    head = (f"{'case':<28} {'ces':>13} {'baseline':>13} {'peer':>13} {'numpy':>13} "
            f"{'ces/base':>9} {'ces/peer':>9} {'ces/numpy':>9}")
    print(head)
    print("-" * len(head))
    for row, name, others in pairs(times):
        t = times[name]
        base, peer, numpy = (times.get(others[k]) if k in others else None
                             for k in ("baseline", "peer", "numpy"))

        def ratio(other):
            return f"{seconds(t) / seconds(other):.2f}" if other else ""

        print(f"{row:<28} {fmt_time(t):>13} {fmt_time(base):>13} {fmt_time(peer):>13} "
              f"{fmt_time(numpy):>13} {ratio(base):>9} {ratio(peer):>9} {ratio(numpy):>9}")

    # Growth: time ~ N^k between the smallest and the largest N of cases run at several N.
    growth = {}
    for name, tu in times.items():
        case, _, arg = name.partition("/")
        if arg.isdigit():
            growth.setdefault(case, []).append((int(arg), seconds(tu)))
    lines = []
    for case, points in sorted(growth.items()):
        if len(points) < 2:
            continue
        points.sort()
        (n0, t0), (n1, t1) = points[0], points[-1]
        k = math.log(t1 / t0) / math.log(n1 / n0)
        lines.append(f"{case}: N {n0} -> {n1}, time x{t1 / t0:.1f}, exponent {k:.2f}")
    if lines:
        print()
        print("\n".join(lines))

    # The kernels on each path: kernel_<name>/<path>.
    paths = ("scalar", "avx2", "avx512")
    kernels = sorted({n.partition("/")[0] for n in list(times) + list(SKIPPED)
                      if n.startswith("kernel_") and n.partition("/")[2] in paths})
    if kernels:
        print()
        head = (f"{'kernel (10^6 values)':<28} {'scalar':>11} {'avx2':>11} {'avx512':>11} "
                f"{'avx2/scalar':>12} {'avx512/avx2':>12}")
        print(head)
        print("-" * len(head))
        for k in kernels:
            cell = {p: times.get(f"{k}/{p}") for p in paths}

            def show(p):
                return fmt_time(cell[p]) if cell[p] else ("skipped" if f"{k}/{p}" in SKIPPED else "")

            def ratio(a, b):
                return f"{seconds(cell[a]) / seconds(cell[b]):.2f}" if cell[a] and cell[b] else ""

            print(f"{k[len('kernel_'):]:<28} {show('scalar'):>11} {show('avx2'):>11} "
                  f"{show('avx512'):>11} {ratio('avx2', 'scalar'):>12} {ratio('avx512', 'avx2'):>12}")
        if any(n.endswith("/avx512") for n in SKIPPED):
            print("avx512: skipped, this CPU has no AVX-512F")


if __name__ == "__main__":
    main()
