"""Running one unit: a mail training (stage 1, the guided data run; stage 2, the labelled
sensor training; the long run), a mail cell (the test run and the gesture session) or a ces-mcl
cell. run_unit holds the unit folder's lock (a unit another process holds is left to it),
writes result.json or failed.json atomically, and neither while the sweep is being stopped
(Interrupted): a stopped unit is simply run again. Runner keeps the commands' process
groups so that stopping a sweep ends every program it started."""

import fcntl
import os
import shlex
import shutil
import signal
import subprocess
import threading
import time

from .bar import BAR, MAIL_MARGIN_S
from .common import fmt_num, load_json, say, write_json
from .plan import finished, unit_dir
from .settings import OWN_ENV


class Interrupted(Exception):
    """The sweep is being stopped: the unit leaves no result and no failure behind."""


class Runner:
    """Runs units' commands; stop() ends every command still running (their process groups)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.procs = set()
        self.stopping = False

    def run(self, cmd, env, log, cwd):
        with self.lock:
            if self.stopping:
                raise Interrupted()
            log.write(f"== {' '.join(shlex.quote(c) for c in cmd)}\n")
            extra = {k: env[k] for k in OWN_ENV if k in env}
            if extra:
                log.write(f"   with {' '.join(f'{k}={v}' for k, v in extra.items())}\n")
            log.flush()
            p = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                 stdin=subprocess.DEVNULL, start_new_session=True)
            self.procs.add(p)
        try:
            rc = p.wait()
        finally:
            with self.lock:
                self.procs.discard(p)
        if self.stopping:
            raise Interrupted()
        return rc

    def stop(self):
        with self.lock:
            self.stopping = True
            procs = list(self.procs)
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except OSError:
                pass


def base_env(s, threads):
    """The runs' environment: ces-sweep's own without any CES_ variable, then the sweep's (a
    Slurm task's environment is a copy of the submitter's, and the spec records these)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("CES_")}
    env.update(s["env"])
    env["CES_THREADS"] = str(max(1, threads))
    return env


def status_text(rc):
    return f"killed by signal {-rc}" if rc < 0 else f"exited with status {rc}"


def run_unit(s, unit, runner, threads):
    """Runs one unit to its result.json (status ok) or failed.json; returns "ok" or "failed"."""
    out = s["out"]
    d = unit_dir(out, unit)
    os.makedirs(d, exist_ok=True)
    lock = open(os.path.join(d, ".lock"), "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.close()
        say(f"{unit['id']} is being run by another process; left to it")
        return "busy"
    try:
        if finished(out, unit):
            return "ok"
        for n in ("result.json", "failed.json"):
            try:
                os.remove(os.path.join(d, n))
            except FileNotFoundError:
                pass
        t0 = time.monotonic()
        with open(os.path.join(d, "log.txt"), "w") as log:
            try:
                if s["program"] == "mail" and unit["kind"] == "training":
                    result = run_training(s, unit, runner, threads, d, log)
                elif s["program"] == "mail":
                    result = run_mail_cell(s, unit, runner, threads, d, log)
                else:
                    result = run_mcl_cell(s, unit, runner, threads, d, log)
            except Interrupted:
                log.write("== interrupted (the sweep was stopped)\n")
                raise
        wall = time.monotonic() - t0
        if isinstance(result, str):  # a failure, in words
            write_json(os.path.join(d, "failed.json"),
                       {"status": "failed", "spec": unit["spec"], "error": result,
                        "log": os.path.relpath(os.path.join(d, "log.txt"), out),
                        "timing": {"wall_s": wall}})
            return "failed"
        result["timing"]["wall_s"] = wall
        write_json(os.path.join(d, "result.json"), {"status": "ok", "spec": unit["spec"], **result})
        return "ok"
    finally:
        lock.close()


def world_env(env, world):
    if world["file"]:
        env["CES_WORLD"] = world["file"]
    return env


def read_report(path, what):
    r = load_json(path)
    if r is None:
        return None, f"{what}: no report written ({os.path.basename(path)})"
    return r, None


def run_training(s, unit, runner, threads, d, log):
    spec, w, bins = unit["spec"], unit["world"], s["binaries"]
    weights = os.path.join(d, "weights.json")
    # A weight file left by an earlier try would be trained on, not from scratch.
    for n in ("weights.json", "train.json", "train.trace", "long.json"):
        try:
            os.remove(os.path.join(d, n))
        except FileNotFoundError:
            pass
    timing = {}
    env = world_env(base_env(s, threads), w)
    env["CES_GUIDE_WEAVE"], env["CES_GUIDE_TURN_EVERY"] = spec["guide_weave"], spec["guide_turn_every"]
    t = time.monotonic()
    rc = runner.run([bins["mail"], "--train", "--time", fmt_num(spec["train_time_s"]),
                     "--seed", str(spec["train_seed"]), "--weights", weights,
                     "--trace", os.path.join(d, "train.trace"),
                     "--report", os.path.join(d, "train.json")], env, log, d)
    timing["stage1_s"] = time.monotonic() - t
    if rc != 0:
        return f"stage 1 (mail --train, the guided data run) {status_text(rc)}"
    env = world_env(base_env(s, threads), w)
    t = time.monotonic()
    rc = runner.run([bins["mail_sensors"], "--train", "--seed", str(spec["train_seed"]),
                     "--weights", weights, "--", os.path.join(d, "train.trace")], env, log, d)
    timing["stage2_s"] = time.monotonic() - t
    if rc != 0:
        return f"stage 2 (mail_sensors --train) {status_text(rc)}"
    if not s["keep_traces"]:
        os.remove(os.path.join(d, "train.trace"))
    train, err = read_report(os.path.join(d, "train.json"), "stage 1")
    if err:
        return err
    result = {"train": {k: train.get(k) for k in ("sim_seconds", "deliveries_requested",
                                                   "deliveries_completed", "collisions")},
              "long": None, "timing": timing}
    timing["train_real_time_factor"] = train.get("real_time_factor")
    if spec["long_time_s"] > 0:
        t = time.monotonic()
        rc = runner.run([bins["mail"], "--time", fmt_num(spec["long_time_s"]),
                         "--seed", str(spec["long_seed"]), "--weights", weights,
                         "--report", os.path.join(d, "long.json")], env, log, d)
        timing["long_s"] = time.monotonic() - t
        if rc != 0:
            return f"the long run (mail --time {fmt_num(spec['long_time_s'])}) {status_text(rc)}"
        long, err = read_report(os.path.join(d, "long.json"), "the long run")
        if err:
            return err
        m = mail_figures(long)
        if isinstance(m, str):
            return f"the long run: {m}"
        result["long"] = m
        timing["long_real_time_factor"] = long.get("real_time_factor")
    return result


def mail_figures(r):
    """A delivery run's figures for the summary; a string when the report lacks them."""
    if "requests" not in r:
        return ("the report has no 'requests' (the program was built before the simulator "
                "itemised its mail: rebuild it)")
    end = r["sim_seconds"]
    # Settled requests were made more than 120 s before the report's present, so all count.
    settled = r.get("requests_settled") or {}
    mail = settled.get("pieces", 0)
    delivered = settled.get("delivered", 0)
    for q in r["requests"]:
        if q["t_s"] <= end - MAIL_MARGIN_S:
            mail += len(q["pieces"])
            delivered += sum(1 for p in q["pieces"] if p["delivered_s"] is not None)
    errors = r.get("delivery_errors_m") or []
    under = sum(1 for e in errors if e < BAR["delivery_error_below_m"])
    return {"mail": mail, "delivered": delivered,
            "requested_total": r["deliveries_requested"],
            "delivered_total": r["deliveries_completed"],
            "wrong_location": r["wrong_location"], "collisions": r["collisions"],
            "rmse_m": r["position_rmse_m"], "position_error_max_m": r["position_error_max_m"],
            "max_delivery_error_m": r["delivery_error_max_m"],
            "delivery_errors_m": errors,
            "delivery_share_under_0_5m": under / len(errors) if errors else None,
            "orientation_rmse_rad": r.get("orientation_rmse_rad")}


def run_mail_cell(s, unit, runner, threads, d, log):
    spec, w, bins = unit["spec"], unit["world"], s["binaries"]
    weights = os.path.join(s["out"], unit["training"], "weights.json")
    timing = {}
    env = world_env(base_env(s, threads), w)
    t = time.monotonic()
    rc = runner.run([bins["mail"], "--time", fmt_num(spec["test_time_s"]),
                     "--seed", str(spec["test_seed"]), "--weights", weights,
                     "--report", os.path.join(d, "test.json")], env, log, d)
    timing["test_s"] = time.monotonic() - t
    if rc != 0:
        return f"the test run {status_text(rc)}"
    env["CES_GUIDE"] = "hold"
    t = time.monotonic()
    rc = runner.run([bins["mail"], "--time", fmt_num(spec["gesture_time_s"]),
                     "--seed", str(spec["gesture_seed"]), "--weights", weights,
                     "--report", os.path.join(d, "gestures.json")], env, log, d)
    timing["gestures_s"] = time.monotonic() - t
    if rc != 0:
        return f"the gesture session {status_text(rc)}"
    test, err = read_report(os.path.join(d, "test.json"), "the test run")
    if err:
        return err
    gest, err = read_report(os.path.join(d, "gestures.json"), "the gesture session")
    if err:
        return err
    m = mail_figures(test)
    if isinstance(m, str):
        return f"the test run: {m}"
    timing["test_real_time_factor"] = test.get("real_time_factor")
    return {"test": m, "gesture_error": gest["gesture_error_rate"],
            "gesture_images": gest["gesture_test_examples"], "timing": timing}


def run_mcl_cell(s, unit, runner, threads, d, log):
    spec = unit["spec"]
    work = os.path.join(d, "mcl")
    shutil.rmtree(work, ignore_errors=True)
    cmd = [s["binaries"]["ces-mcl"], "--log", unit["log"]["file"], "--mode", spec["mode"],
           "--seed", str(spec["seed"]), "--out", work]
    if spec["particles"] is not None:
        cmd += ["--particles", str(spec["particles"])]
    t = time.monotonic()
    rc = runner.run(cmd, base_env(s, threads), log, d)
    wall = time.monotonic() - t
    if rc != 0:
        return f"ces-mcl {status_text(rc)}"
    r, err = read_report(os.path.join(work, "report.json"), "ces-mcl")
    if err:
        return err
    timing = {"mcl_s": wall, "updates_per_s": r.get("updates_per_s"),
              "update_seconds": r.get("update_seconds")}
    keep = ("particles", "scans", "position_rmse_m", "heading_rmse_deg", "max_error_m",
            "lost_fraction", "converged_after_s", "converged_at_fraction", "recovered_after_s")
    return {"mcl": {k: r.get(k) for k in keep}, "timing": timing}
