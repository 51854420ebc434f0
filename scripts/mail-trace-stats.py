#!/usr/bin/python3
"""Where a mail-robot run's localisation goes wrong, from its trace (docs/mail-robot.md).

    /usr/bin/python3 scripts/mail-trace-stats.py OUT/test.trace [MORE.trace ...]

For each trace, over the cycles in which the robot drives (not at home, moving) before its first
collision:
  x      RMSE of the estimate across the corridor, and the slope of the estimate regressed on the
         truth: 1 = the estimate follows the robot, 0 = it ignores where the robot is (dead
         reckoning on the goal's line);
  alpha  mean error, RMSE and the slope of the error regressed on the true offset from the
         corridor's axis: 0 = unbiased, -1 = every heading read as the axis;
  y      RMSE of the estimate along the corridor;
and then the last seconds before each collision (pose, estimate, command, front sonars).
Only the standard library: any python3 runs it.
"""
import ces_trace  # docs/trace-format.md: the header, the version, the end line
import math
import sys


def slope(pairs):
    n = len(pairs)
    mx = sum(p[0] for p in pairs) / n
    my = sum(p[1] for p in pairs) / n
    sxx = sum((p[0] - mx) ** 2 for p in pairs)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in pairs)
    return (sxy / sxx if sxx > 0 else float("nan")), math.sqrt(sxx / n)


def rmse(errors):
    return math.sqrt(sum(e * e for e in errors) / len(errors))


def report(path):
    _, rows = ces_trace.read(path, robot="sim")
    xs, alphas, ys = [], [], []
    for r in rows:
        if r["collisions"] > 0:
            break
        e = r["estimates"]
        if r["at_home"] or abs(r["vel"][0]) < 1 or "x" not in e:
            continue
        xs.append((r["pose"][0], e["x"][0]))
        ys.append(e["y"][0] - r["pose"][1])
        if "alpha" in e:
            est, truth = e["alpha"]
            err = (est - truth + math.pi / 2) % math.pi - math.pi / 2  # alpha lives in [0, pi)
            alphas.append((truth - math.pi / 2, err))
    print(f"{path}: {len(xs)} driving cycles before the first collision")
    if len(xs) >= 10:
        s, sd = slope(xs)
        print(f"  x      RMSE {rmse([b - a for a, b in xs]):5.0f} cm, slope estimate~truth {s:5.2f} "
              f"(truth's sd {sd:.0f} cm)")
        print(f"  y      RMSE {rmse(ys):5.0f} cm")
    if len(alphas) >= 10:
        s, sd = slope(alphas)
        mean = sum(a[1] for a in alphas) / len(alphas)
        print(f"  alpha  mean error {mean:+.3f} rad, RMSE {rmse([a[1] for a in alphas]):.3f} rad, "
              f"slope error~offset {s:+.2f} (offset's sd {sd:.3f} rad)")
    seen = 0
    for k, r in enumerate(rows):
        if r["collisions"] <= seen:
            continue
        seen = r["collisions"]
        print(f"  collision {seen} at t = {r['t']:.1f} s:")
        for q in rows[max(0, k - 8):k + 1:2]:
            e, p = q["estimates"], q["pose"]
            est = f"({e['x'][0]:.0f}, {e['y'][0]:.0f})" if "x" in e else "(waiting)"
            print(f"    t={q['t']:7.1f} pose=({p[0]:.0f}, {p[1]:.0f}, {p[2]:.2f}) estimate={est} "
                  f"cmd={q['cmd']} front sonars {q['sonar'][0]:.0f}/{q['sonar'][23]:.0f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for trace in sys.argv[1:]:
        report(trace)
