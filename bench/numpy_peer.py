#!/usr/bin/python3
"""The numpy peer of ces_bench: the type-I and multiply cases as a researcher would write them
with numpy (Debian's python3-numpy; run with /usr/bin/python3).

Prints Google-Benchmark-shaped JSON ({"benchmarks": [{"name", "real_time", "time_unit", ...}]})
with one entry per case named <case>_numpy (<case> as in ces_bench), so that
scripts/bench-ratios.py can pair it with <case>_ces. Each time is the median of REPEATS
repetitions, each repetition the mean over enough calls to last at least MIN_TIME seconds.

  /usr/bin/python3 bench/numpy_peer.py [--repeats 3] [--min-time 0.2]
"""
import argparse
import json
import math
import platform
import statistics
import time

import numpy as np

MILLION = 1000000


def timed(fn, repeats, min_time):
    """Median over repeats of the mean seconds per call."""
    fn()  # warm up (page faults, caches)
    per_call = []
    for _ in range(repeats):
        calls, start = 0, time.perf_counter()
        while True:
            fn()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed >= min_time:
                break
        per_call.append(elapsed / calls)
    return statistics.median(per_call)


def kde_multiply(x, y, rng, grid_points=512):
    """The prior's samples x reweighted by a binned Gaussian kernel density of y's samples, then
    systematically resampled back to len(x): the algorithm of ces_bench's multiply_kde_baseline
    (Silverman's bandwidth, linear binning onto 512 points, kernel cut at 4 bandwidths)."""
    n = y.size
    h = max(1.06 * y.std() * n ** -0.2, 1e-12)
    lo, hi = y.min() - 4 * h, y.max() + 4 * h
    dx = (hi - lo) / (grid_points - 1)
    p = (y - lo) / dx
    b = np.minimum(p.astype(np.int64), grid_points - 2)
    r = p - b
    grid = np.bincount(b, weights=1.0 - r, minlength=grid_points)
    grid += np.bincount(b + 1, weights=r, minlength=grid_points)
    half = int(math.ceil(4 * h / dx))
    k = np.arange(-half, half + 1) * dx / h
    kern = np.exp(-0.5 * k * k) / (math.sqrt(2 * math.pi) * h * n)
    dens = np.convolve(grid, kern, mode="same")
    grid_x = lo + dx * np.arange(grid_points)
    w = np.interp(x, grid_x, dens, left=0.0, right=0.0)
    cum = np.cumsum(w)
    step = cum[-1] / x.size
    pos = step * (rng.random() + np.arange(x.size))
    idx = np.minimum(np.searchsorted(cum, pos), x.size - 1)
    return x[idx]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=0.2)
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    out = []

    def record(name, seconds, unit, n):
        scale = {"ms": 1e3, "us": 1e6}[unit]
        out.append({"name": name, "run_type": "iteration", "real_time": seconds * scale,
                    "cpu_time": seconds * scale, "time_unit": unit, "n": n})

    # type I: z = x + y (operands drawn beforehand)
    x = rng.uniform(0.0, 1.0, MILLION)
    y = rng.normal(0.0, 1.0, MILLION)
    record("sum_numpy", timed(lambda: x + y, args.repeats, args.min_time), "ms", MILLION)
    # the same with the draws: default_rng's uniform and normal (ziggurat), then the sum
    record("draw_and_sum_numpy",
           timed(lambda: rng.uniform(0.0, 1.0, MILLION) + rng.normal(0.0, 1.0, MILLION),
                 args.repeats, args.min_time), "ms", MILLION)
    # type I: x * cos(theta)
    xs = rng.normal(1.0, math.sqrt(0.1), MILLION)
    th = rng.uniform(0.0, math.pi, MILLION)
    record("cos_product_numpy", timed(lambda: xs * np.cos(th), args.repeats, args.min_time),
           "ms", MILLION)
    # the problock with a branch, vectorised: y = 2x where x > 0.5, else -x
    record("problock_branch_numpy",
           timed(lambda: np.where(x > 0.5, 2.0 * x, -x), args.repeats, args.min_time), "ms",
           MILLION)
    # multiply of two sampled distributions (kernel density, binned)
    for n in (1000, 10000, 100000):
        px = rng.normal(0.0, 1.0, n)
        ly = rng.normal(0.7, math.sqrt(0.3), n)
        record(f"multiply_kde_numpy/{n}",
               timed(lambda: kde_multiply(px, ly, rng), args.repeats, args.min_time), "us", n)

    print(json.dumps({"context": {"python": platform.python_version(), "numpy": np.__version__,
                                  "repeats": args.repeats, "statistic": "median"},
                      "benchmarks": out}, indent=1))


if __name__ == "__main__":
    main()
