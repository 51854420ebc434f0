"""Gathering: the summary of what OUT holds, one row per training and cell in grid order
(status ok, failed or not_run; every row has the same keys), per world or log pooled, and the
bar judged over all of it. Only the "timing" fields depend on the machine, the paths and the
moment: `ces-sweep compare` leaves them out, so that the same grid run anywhere, by either
backend, gives an equal summary."""

import datetime
import os
import time

from .bar import (BAR, MAIL_MARGIN_S, MCL_BAR, badness, cell_misses, fmt_pct, long_misses,
                  mcl_badness, mcl_misses, worst)
from .common import say, write_json
from .plan import GESTURE_SEED_OFFSET, failure, finished, unit_dir
from .summary import write_markdown, write_png


def gather(s, plan):
    out = s["out"]
    rows, trows = [], []
    if s["program"] == "mail":
        tstate = {}
        for u in plan["trainings"]:
            r = finished(out, u)
            f = None if r else failure(out, u)
            log = os.path.relpath(os.path.join(unit_dir(out, u), "log.txt"), out)
            row = {"world": u["spec"]["world"], "train_seed": u["spec"]["train_seed"],
                   "long_seed": u["spec"]["long_seed"],
                   "status": "ok" if r else "failed" if f else "not_run", "log": log}
            if r:
                row["long"] = ({k: r["long"][k] for k in (
                    "mail", "delivered", "requested_total", "delivered_total", "wrong_location",
                    "collisions", "position_error_max_m", "rmse_m", "max_delivery_error_m")}
                    if r["long"] else None)
                row["misses"] = long_misses(r["long"])
                row["timing"] = r["timing"]
            else:
                row["error"] = f["error"] if f else "not run yet (queued, cancelled or killed)"
                row["long"] = None
                row["misses"] = ["training " + ("failed" if f else "not run")]
                row["timing"] = f.get("timing", {}) if f else {}
            tstate[u["id"]] = (row, r)
            trows.append(row)
        for u in plan["cells"]:
            sp = u["spec"]
            row = {"world": sp["training"]["world"], "train_seed": sp["training"]["train_seed"],
                   "test_seed": sp["test_seed"], "gesture_seed": sp["gesture_seed"]}
            r = finished(out, u)
            trow, tr = tstate[u["training"]]
            f = None if r else failure(out, u)
            cell_log = os.path.relpath(os.path.join(unit_dir(out, u), "log.txt"), out)
            if r:
                row.update({"status": "ok", "log": cell_log})
            elif tr is None:  # its training failed or has not run: so has the cell
                row.update({"status": "failed" if trow["status"] == "failed" else "not_run",
                            "log": trow["log"], "error": f"training: {trow['error']}"})
            elif f:
                row.update({"status": "failed", "log": f["log"], "error": f["error"]})
            else:
                row.update({"status": "not_run", "log": cell_log,
                            "error": "not run yet (queued, cancelled or killed)"})
            # The figures: null where the cell has none, so that every row has the same keys.
            t = r["test"] if r else {}
            row.update({k: t.get(k) for k in ("mail", "delivered", "requested_total",
                                              "delivered_total", "wrong_location", "collisions",
                                              "rmse_m", "max_delivery_error_m",
                                              "delivery_share_under_0_5m")})
            row["deliveries"] = len(t["delivery_errors_m"]) if r else None
            row["gesture_error"] = r["gesture_error"] if r else None
            row["gesture_images"] = r["gesture_images"] if r else None
            row["delivery_errors_m"] = t["delivery_errors_m"] if r else None
            if r:
                row["misses"] = cell_misses(row)
                row["timing"] = r["timing"]
            else:
                row["misses"] = [f"cell {row['status'].replace('_', ' ')}"]
                row["timing"] = f.get("timing", {}) if f else {}
            rows.append(row)
        worlds = [w["world"] for w in plan["worlds"]]
        per_world = [world_summary(w, [r for r in rows if r["world"] == w],
                                   [t for t in trows if t["world"] == w]) for w in worlds]
    else:
        for u in plan["cells"]:
            sp = u["spec"]
            row = {"log_file": sp["log"], "mode": sp["mode"], "seed": sp["seed"]}
            r = finished(out, u)
            logp = os.path.relpath(os.path.join(unit_dir(out, u), "log.txt"), out)
            if r:
                row.update({"status": "ok", "log": logp, **r["mcl"]})
                row["misses"] = mcl_misses(row)
                row["timing"] = r["timing"]
            else:
                f = failure(out, u)
                row.update({"status": "failed" if f else "not_run",
                            "log": f["log"] if f else logp,
                            "error": f["error"] if f else "not run yet (queued, cancelled or killed)"})
                row["misses"] = [f"cell {row['status'].replace('_', ' ')}"]
                row["timing"] = f.get("timing", {}) if f else {}
            rows.append(row)
        per_world = []
        for lg in plan["logs"]:
            mine = [r for r in rows if r["log_file"] == lg["log"]]
            per_world.append({"log_file": lg["log"], "cells": len(mine),
                              "ok": sum(r["status"] == "ok" for r in mine),
                              "misses": sorted({m for r in mine for m in r["misses"]}),
                              "worst_cell": worst(mine, mcl_badness)})
    # The grid by names and contents (SHA-256), not paths: the same grid swept from another
    # folder or machine gives the same summary; the paths are among the timing fields.
    sweep = {k: s[k] for k in (
        ["program", "train_seeds", "test_seeds", "train_time", "test_time",
         "long_time", "gesture_time"] if s["program"] == "mail" else
        ["program", "modes", "seeds", "particles"])}
    if s["program"] == "mail":
        sweep["worlds"] = [w["world"] for w in plan["worlds"]]
        sweep["world_sha256"] = {w["world"]: w["sha256"] for w in plan["worlds"]}
        sweep["gesture_seed"] = f"test_seed + {GESTURE_SEED_OFFSET}"
        sweep["long_seed"] = "the first test seed" if s["long_time"] > 0 else None
        sweep["mail_margin_s"] = MAIL_MARGIN_S
        sweep["bar"] = BAR
    else:
        sweep["logs"] = [lg["log"] for lg in plan["logs"]]
        sweep["log_sha256"] = {lg["log"]: lg["sha256"] for lg in plan["logs"]}
        sweep["bar"] = MCL_BAR
    summary = {"sweep": sweep, "cells": rows}
    if s["program"] == "mail":
        summary["trainings"] = trows
        summary["worlds"] = per_world
    else:
        summary["logs"] = per_world
    summary["counts"] = {"cells": len(rows), "ok": sum(r["status"] == "ok" for r in rows),
                         "failed": sum(r["status"] == "failed" for r in rows),
                         "not_run": sum(r["status"] == "not_run" for r in rows)}
    summary["bar_met"] = (all(not r["misses"] for r in rows)
                          and all(not t["misses"] for t in trows)
                          and all(not w["misses"] for w in per_world))
    return summary


def world_summary(world, rows, trows):
    ok = [r for r in rows if r["status"] == "ok"]
    errors = [e for r in ok for e in r["delivery_errors_m"]]
    under = sum(1 for e in errors if e < BAR["delivery_error_below_m"])
    share = under / len(errors) if errors else None
    mail = sum(r["mail"] for r in ok)
    delivered = sum(r["delivered"] for r in ok)
    w = {"world": world, "cells": len(rows), "ok": len(ok),
         "failed": sum(r["status"] == "failed" for r in rows),
         "not_run": sum(r["status"] == "not_run" for r in rows),
         "mail": mail, "delivered": delivered,
         "collisions": sum(r["collisions"] for r in ok),
         "wrong_location": sum(r["wrong_location"] for r in ok),
         "deliveries": len(errors), "delivery_share_under_0_5m": share,
         "max_delivery_error_m": max(errors) if errors else None,
         "rmse_m_max": max((r["rmse_m"] for r in ok if r["rmse_m"] is not None), default=None),
         "gesture_error_max": max((r["gesture_error"] for r in ok
                                   if r["gesture_error"] is not None), default=None),
         "trainings": len(trows), "trainings_ok": sum(t["status"] == "ok" for t in trows),
         "long_collisions": sum(t["long"]["collisions"] for t in trows if t["long"]),
         "long_position_error_max_m": max((t["long"]["position_error_max_m"] for t in trows
                                           if t["long"] and t["long"]["position_error_max_m"]
                                           is not None), default=None)}
    m = []
    if w["failed"] or w["not_run"]:
        m.append(f"{w['failed']} cell(s) failed, {w['not_run']} not run")
    if delivered < mail:
        m.append(f"mail: {delivered} of {mail} pieces delivered")
    if w["collisions"]:
        m.append(f"collisions: {w['collisions']}")
    if w["wrong_location"]:
        m.append(f"wrong place: {w['wrong_location']} honk(s)")
    n_g = sum(1 for r in ok if r["gesture_error"] is None
              or r["gesture_error"] >= BAR["gesture_error_below"])
    if n_g:
        m.append(f"gesture error >= 1% in {n_g} cell(s)")
    n_r = sum(1 for r in ok if r["rmse_m"] is None or r["rmse_m"] >= BAR["rmse_below_m"])
    if n_r:
        m.append(f"position RMSE >= 0.5 m in {n_r} cell(s)")
    if share is not None and share < BAR["delivery_share_at_least"]:
        m.append(f"delivery error < 0.5 m in {fmt_pct(share)} of {len(errors)} deliveries, "
                 "pooled (bar: >= 95%)")
    n_c = sum(1 for r in ok if r["delivery_share_under_0_5m"] is not None
              and r["delivery_share_under_0_5m"] < BAR["delivery_share_at_least"])
    if n_c:
        m.append(f"delivery error < 0.5 m in under 95% of deliveries in {n_c} cell(s)")
    n_t = sum(1 for t in trows if t["misses"])
    if n_t:
        m.append(f"{n_t} training(s) miss a point (long run or failed)")
    w["misses"] = m
    wc = worst(rows, badness)
    w["worst_cell"] = ({"train_seed": wc["train_seed"], "test_seed": wc["test_seed"]}
                       if wc else None)
    return w


def strip_timing(x):
    if isinstance(x, dict):
        return {k: strip_timing(v) for k, v in x.items() if k != "timing"}
    if isinstance(x, list):
        return [strip_timing(v) for v in x]
    return x


def write_summary(s, plan, started, backend_status):
    summary = gather(s, plan)
    summary["timing"] = {"backend": s["backend"], "jobs": s["jobs"], "out": s["out"],
                         "binaries": s.get("binaries"),
                         "files": {e.get("world", e.get("log")): e["file"]
                                   for e in plan.get("worlds", plan.get("logs", []))},
                         "wall_s": time.monotonic() - started if started else None,
                         "gathered_at": datetime.datetime.now().astimezone().isoformat(
                             timespec="seconds"),
                         "cell_wall_s_total": sum(r["timing"].get("wall_s", 0) or 0
                                                  for r in summary["cells"])
                         + sum(t["timing"].get("wall_s", 0) or 0
                               for t in summary.get("trainings", []))}
    out = s["out"]
    write_json(os.path.join(out, "summary.json"), summary)
    write_markdown(s, summary, os.path.join(out, "summary.md"))
    write_png(s, summary, os.path.join(out, "summary.png"))
    c = summary["counts"]
    say(f"{c['ok']} of {c['cells']} cells ok, {c['failed']} failed, {c['not_run']} not run; bar "
        f"{'met' if summary['bar_met'] else 'NOT met'}; {out}/summary.md")
    for r in summary["cells"]:
        if r["status"] == "failed":
            say(f"failed: {r.get('world', r.get('log_file'))} "
                f"{r.get('train_seed', r.get('mode'))} {r.get('test_seed', r.get('seed'))}: "
                f"{r['error']}, see {os.path.join(out, r['log'])}")
    if backend_status is not None and backend_status != 0:
        return backend_status
    return 0 if c["ok"] == c["cells"] else 3


def first_difference(a, b, where):
    if type(a) is not type(b):
        return f"{where or '/'}: {a!r} vs {b!r}"
    if isinstance(a, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return f"{where}/{k}: only in {'the second' if k not in a else 'the first'}"
            d = first_difference(a[k], b[k], f"{where}/{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} vs {len(b)} entries"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{where}: {a!r} vs {b!r}"
