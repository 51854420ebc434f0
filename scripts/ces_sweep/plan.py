"""The grid: trainings and cells, each a unit with its folder under OUT and its spec (everything
its result depends on; a result with another spec is not this unit's). A unit is finished when
its folder holds a result.json with status ok and the unit's spec: that is how reruns skip
finished units, and why a changed setting runs the units it changes again."""

import json
import os
import re

from .common import UsageError, load_json, sha256_of


# The gesture session's seed is the test seed plus this: a stream no test run of a grid of
# ordinary seeds uses (the camera draws its frames from (seed, frame), so a session seeded
# test_seed + 1 would see the next test run's images).
GESTURE_SEED_OFFSET = 1_000_000


def label_of(path, strip=()):
    name = os.path.basename(path)
    for suffix in strip:
        if name.endswith(suffix):
            name = name[: -len(suffix)]
    return re.sub(r"[^A-Za-z0-9._-]", "_", name)


def make_plan(s):
    """Resolves the grid: {"worlds"/"logs": ..., "trainings": [...], "cells": [...]}. Each unit is
    a dict with id (its folder, relative to OUT), kind, spec, and for a cell its training's id."""
    plan = {"trainings": [], "cells": []}
    passthrough = s["env"]
    if s["program"] == "mail":
        worlds = []
        labels = set()
        for w in s["worlds"]:
            if w == "builtin":
                entry = {"world": "builtin", "file": None, "sha256": None}
            else:
                if not os.path.isfile(w):
                    raise UsageError(f"the world file '{w}' does not exist")
                try:
                    with open(w) as f:
                        json.load(f)
                except ValueError as e:
                    raise UsageError(f"the world file '{w}' is not JSON: {e}") from None
                entry = {"world": label_of(w, (".json",)), "file": w, "sha256": sha256_of(w)}
            if entry["world"] in labels:
                raise UsageError(f"two worlds are named '{entry['world']}' (file names must differ)")
            labels.add(entry["world"])
            worlds.append(entry)
        plan["worlds"] = worlds
        long_seed = s["test_seeds"][0]
        for w in worlds:
            for t in s["train_seeds"]:
                tspec = {"program": "mail", "world": w["world"], "world_sha256": w["sha256"],
                         "train_seed": t, "train_time_s": s["train_time"],
                         "guide_weave": "1.5", "guide_turn_every": "5",
                         "long_time_s": s["long_time"],
                         "long_seed": long_seed if s["long_time"] > 0 else None,
                         "env": passthrough}
                tid = f"trainings/{w['world']}/train-{t}"
                plan["trainings"].append({"id": tid, "kind": "training", "world": w,
                                          "spec": tspec})
                for e in s["test_seeds"]:
                    cspec = {"training": tspec, "test_seed": e, "test_time_s": s["test_time"],
                             "gesture_seed": e + GESTURE_SEED_OFFSET,
                             "gesture_time_s": s["gesture_time"]}
                    plan["cells"].append({"id": f"cells/{w['world']}/train-{t}-test-{e}",
                                          "kind": "cell", "world": w, "training": tid,
                                          "spec": cspec})
    else:
        logs = []
        labels = set()
        for p in s["logs"]:
            if not os.path.isfile(p):
                raise UsageError(f"the log file '{p}' does not exist")
            lab = label_of(p, (".gz", ".log", "-corrected"))
            lab = label_of(lab, (".log", "-corrected"))
            if lab in labels:
                raise UsageError(f"two logs are named '{lab}' (file names must differ)")
            labels.add(lab)
            logs.append({"log": lab, "file": p, "sha256": sha256_of(p)})
        plan["logs"] = logs
        for lg in logs:
            for m in s["modes"]:
                for seed in s["seeds"]:
                    spec = {"program": "ces-mcl", "log": lg["log"], "log_sha256": lg["sha256"],
                            "mode": m, "seed": seed, "particles": s["particles"],
                            "env": passthrough}
                    plan["cells"].append({"id": f"cells/{lg['log']}/{m}-seed-{seed}",
                                          "kind": "cell", "log": lg, "training": None,
                                          "spec": spec})
    return plan


def unit_dir(out, unit):
    return os.path.join(out, unit["id"])


def finished(out, unit):
    """The unit's result, when it is complete and for this spec; otherwise None."""
    r = load_json(os.path.join(unit_dir(out, unit), "result.json"))
    if r is not None and r.get("spec") == unit["spec"] and r.get("status") == "ok":
        return r
    return None


def failure(out, unit):
    r = load_json(os.path.join(unit_dir(out, unit), "failed.json"))
    if r is not None and r.get("spec") == unit["spec"]:
        return r
    return None


def pending_units(s, plan):
    out = s["out"]
    trainings = [u for u in plan["trainings"] if not finished(out, u)]
    cells = [u for u in plan["cells"] if not finished(out, u)]
    return trainings, cells
