#!/usr/bin/env python3
"""Figures of a mail-robot run from its trace files (docs/mail-robot.md).

    python3 scripts/mail-figures.py TRAIN.trace TEST.trace OUTDIR

writes OUTDIR/fig1_orientation.png (the paper's Figure 1: the wall-orientation estimate alpha over
time, with the true orientation, for the training and the test run) and OUTDIR/fig2c_trajectory.png
(the paper's Figure 2c: raw odometry, the estimated and the true trajectory, with the sonar returns
plotted from the raw odometry, for the test run). Traces are JSON lines (docs/simulator.md, "The
trace"); lengths in cm, shown in m.
"""
import ces_trace  # docs/trace-format.md: the header, the version, the end line
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    return ces_trace.read(path, robot="sim")[1]


def smooth(values, k, wrap=None):
    """Moving average over the last k values; with wrap (a period), the window starts afresh
    where the series jumps by more than half of it (alpha wrapping at 0 and pi)."""
    out, acc = [], []
    for v in values:
        if wrap is not None and acc and abs(v - acc[-1]) > wrap / 2:
            acc = []
        acc.append(v)
        if len(acc) > k:
            acc.pop(0)
        out.append(sum(acc) / len(acc))
    return out


def orientation_panel(ax, rows, title, window=600.0):
    # The last `window` seconds of the run, where the estimate is what training made of it.
    end = rows[-1]["t"]
    rows = [r for r in rows if r["t"] >= end - window and "alpha" in r.get("estimates", {})]
    t = [r["t"] for r in rows]
    est = [r["estimates"]["alpha"][0] for r in rows]
    true = [r["estimates"]["alpha"][1] for r in rows]
    # The band is the estimate's own spread (its standard deviation, traced by the program as
    # "alphaSpread"), smoothed over 9 cycles like the estimate, as in the paper's Figure 1.
    spread = [r.get("values", {}).get("alphaSpread", [float("nan")])[0] for r in rows]
    centre, width = smooth(est, 9, math.pi), smooth(spread, 9)
    ax.fill_between(t, [c - w for c, w in zip(centre, width)], [c + w for c, w in zip(centre, width)],
                    color="0.8", label="smoothed estimate ± its standard deviation")
    ax.plot(t, est, ".", ms=2, color="0.45", label="estimate (each cycle)")
    # alpha lives on [0, pi): break the true line where it wraps instead of drawing the jump.
    tt, tv = [], []
    for i, (a, b) in enumerate(zip(t, true)):
        if i and abs(b - true[i - 1]) > math.pi / 2:
            tt.append(a)
            tv.append(float("nan"))
        tt.append(a)
        tv.append(b)
    ax.plot(tt, tv, "-", lw=1.2, color="k", label="true orientation")
    ax.set_ylim(0, math.pi)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("wall orientation alpha (rad)")
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=7)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    train, test, outdir = read(sys.argv[1]), read(sys.argv[2]), sys.argv[3]
    if not train or not test:
        sys.exit("mail-figures: a trace file is empty")

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharey=True)
    orientation_panel(axes[0], train, "training run (last 600 s)")
    orientation_panel(axes[1], test, "test run (last 600 s)")
    fig.tight_layout()
    fig.savefig(f"{outdir}/fig1_orientation.png", dpi=120)

    fig, ax = plt.subplots(figsize=(5, 9))
    sx, sy = [], []
    for r in test[::2]:
        ox, oy, oth = r["odom_pose"]
        for k, z in enumerate(r["sonar"]):
            if z < 300.0:
                a = oth - math.radians(15 * k)
                sx.append((ox + (26 + z) * math.cos(a)) / 100)
                sy.append((oy + (26 + z) * math.sin(a)) / 100)
    ax.plot(sx, sy, ",", color="0.7", label="sonar returns (from raw odometry)")
    ax.plot([r["odom_pose"][0] / 100 for r in test], [r["odom_pose"][1] / 100 for r in test], "-",
            color="tab:red", lw=0.8, label="raw odometry")
    est = [r["estimates"] for r in test if "x" in r.get("estimates", {}) and "y" in r["estimates"]]
    ax.plot([e["x"][0] / 100 for e in est], [e["y"][0] / 100 for e in est], "-", color="tab:blue",
            lw=0.8, label="estimate (x, y)")
    ax.plot([r["pose"][0] / 100 for r in test], [r["pose"][1] / 100 for r in test], "-", color="k",
            lw=0.8, label="true trajectory")
    ax.set_xlabel("x across the corridor (m)")
    ax.set_ylabel("y along the corridor (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("test run: trajectories")
    fig.tight_layout()
    fig.savefig(f"{outdir}/fig2c_trajectory.png", dpi=120)
    print(f"wrote {outdir}/fig1_orientation.png and {outdir}/fig2c_trajectory.png")


if __name__ == "__main__":
    main()
