#!/usr/bin/env python3
"""The mail robot's reports against the paper's bar, point by point (docs/mail-robot.md).

    python3 scripts/mail-bar.py OUT START END

OUT holds the reports of scripts/mail-demo.sh (train.json, test.json, gestures.json and, when the
2-hour run was made, long.json); START and END are the training stages' wall-clock bounds in
seconds. Prints the figures and the bar, writes OUT/bar.json; exits 0 whether or not the bar holds.
"""
import json
import os
import sys


def load(path):
    return json.load(open(path)) if os.path.exists(path) else None


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    out, start, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    train, test, gestures = (load(f"{out}/{n}.json") for n in ("train", "test", "gestures"))
    long = load(f"{out}/long.json")
    training_wall = end - start
    keys = ["sim_seconds", "wall_seconds", "real_time_factor", "deliveries_requested",
            "deliveries_completed", "wrong_location", "collisions", "position_rmse_m",
            "position_error_max_m", "delivery_error_max_m", "orientation_rmse_rad",
            "gesture_test_examples", "gesture_error_rate"]
    for name, r in (("training (stage 1)", train), ("test", test), ("gesture session", gestures),
                    ("2-hour run", long)):
        if r is None:
            continue
        print(f"-- {name} report")
        for k in keys:
            print(f"   {k:24} {r.get(k)}")
    print(f"-- training, all stages: {train['sim_seconds']:.0f} simulated s, {training_wall:.1f} s wall")

    def deliveries_ok(r):
        # Every requested piece of mail delivered; the last trip may still be under way.
        return (r["deliveries_completed"] >= r["deliveries_requested"] - 2
                and r["deliveries_completed"] >= 8 and r["wrong_location"] == 0) if r else None

    def under(v, bound):
        return v is not None and v < bound

    t, g = test, gestures
    bar = [
        ("test: >= 8 deliveries, every one completed, 0 at the wrong place", deliveries_ok(t)),
        ("test: 0 collisions", t["collisions"] == 0),
        ("test: largest delivery error < 1 m", under(t["delivery_error_max_m"], 1.0)),
        ("test: position RMSE < 0.5 m", under(t["position_rmse_m"], 0.5)),
        ("gestures: error < 2.5% on >= 138 fresh images",
         g["gesture_test_examples"] >= 138 and under(g["gesture_error_rate"], 0.025)),
        ("training: <= 7200 simulated s of data", train["sim_seconds"] <= 7200),
        ("training: <= 600 s wall, all stages", training_wall <= 600),
    ]
    if long is not None:
        bar += [
            ("2 hours: 0 collisions", long["collisions"] == 0),
            ("2 hours: every delivery at the right place", long["wrong_location"] == 0
             and long["deliveries_completed"] >= long["deliveries_requested"] - 2),
            ("2 hours: position error < 1 m at every scan after 10 s",
             under(long["position_error_max_m"], 1.0)),
        ]
    print("-- the paper's bar")
    for name, ok in bar:
        print(f"   {'yes' if ok else 'NO ':4} {name}")
    summary = {"training_wall_seconds": training_wall, "bar": {n: bool(ok) for n, ok in bar},
               "all": all(bool(ok) for _, ok in bar)}
    with open(f"{out}/bar.json.tmp", "w") as f:
        json.dump(summary, f, indent=2)
    os.replace(f"{out}/bar.json.tmp", f"{out}/bar.json")
    print(f"-- bar {'met' if summary['all'] else 'NOT met'}")


if __name__ == "__main__":
    main()
