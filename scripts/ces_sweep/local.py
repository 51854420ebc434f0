"""The local backend: a pool of --jobs worker threads on this machine, each running one unit's
programs (CES_THREADS shares the cores among them), and the progress bar (also the Slurm
backend's while it waits). The main thread schedules and draws the bar; a signal stops every
running program and leaves the finished units for a rerun (exit status 128 + the signal)."""

import os
import signal
import sys
import threading
import time

from .cell import Interrupted, Runner, run_unit
from .common import say, write_json
from .plan import finished, pending_units, unit_dir


def fmt_duration(sec):
    sec = int(round(sec))
    h, m = divmod(sec, 3600)
    m, s = divmod(m, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else f"{m}m{s:02d}s"


class Progress:
    """cells done/total, trainings, failures, elapsed and ETA on stderr: one updated line on a
    terminal, a line per finished unit otherwise."""

    def __init__(self, s, plan, todo):
        self.tty = sys.stderr.isatty()
        self.start = time.monotonic()
        self.n_cells = len(plan["cells"])
        self.n_train = len(plan["trainings"])
        self.cells_done = self.n_cells - sum(1 for u in todo if u["kind"] == "cell")
        self.train_done = self.n_train - sum(1 for u in todo if u["kind"] == "training")
        self.failed = 0
        # The ETA weighs a unit by its simulated seconds at the programs' rough speeds (guided
        # training ~100x real time and its labelled stage, delivery runs ~500x).
        if s["program"] == "mail":
            self.w_train = s["train_time"] / 60 + s["long_time"] / 500
            self.w_cell = (s["test_time"] + s["gesture_time"]) / 500
        else:
            self.w_train, self.w_cell = 0.0, 1.0
        self.w_todo = sum(self.w_train if u["kind"] == "training" else self.w_cell for u in todo)
        self.w_done = 0.0

    def update(self, unit, status, final=False):
        if unit is not None:
            self.w_done += self.w_train if unit["kind"] == "training" else self.w_cell
            if unit["kind"] == "training":
                self.train_done += 1
            else:
                self.cells_done += 1
            if status == "failed":
                self.failed += 1
        el = time.monotonic() - self.start
        eta = (el / self.w_done * (self.w_todo - self.w_done)) if self.w_done > 0 else None
        width = 24
        frac = self.w_done / self.w_todo if self.w_todo > 0 else 1.0
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        line = (f"[{bar}] {self.cells_done}/{self.n_cells} cells"
                + (f", {self.train_done}/{self.n_train} trainings" if self.n_train else "")
                + f", {self.failed} failed, {fmt_duration(el)}"
                + (f", ETA {fmt_duration(eta)}" if eta is not None and not final else ""))
        if self.tty:
            sys.stderr.write("\r\x1b[Kces-sweep: " + line + ("\n" if final else ""))
            sys.stderr.flush()
        elif unit is not None or final:
            what = f"{unit['id']} {status}; " if unit is not None else ""
            say(what + line)


def run_local(s, plan):
    """A pool of --jobs workers; trainings first (they are the long part), each cell once its
    training is done, a failed training's cells not run (the summary reports them failed)."""
    out = s["out"]
    trainings, cells = pending_units(s, plan)
    ok_trainings = {u["id"] for u in plan["trainings"] if finished(out, u)}
    waiting = {}
    ready = []
    for c in cells:
        if c["training"] is None or c["training"] in ok_trainings:
            ready.append(c)
        else:
            waiting.setdefault(c["training"], []).append(c)
    todo = trainings + cells
    if not todo:
        say("every cell has finished before; gathering")
        return 0
    jobs = max(1, min(s["jobs"], len(todo)))
    threads = max(1, (os.cpu_count() or 1) // jobs)
    say(f"{len(todo)} units to run ({len(trainings)} trainings, {len(cells)} cells; "
        f"{len(plan['cells']) - len(cells)} cells finished before), {jobs} at a time, "
        f"CES_THREADS={threads}")
    runner = Runner()
    progress = Progress(s, plan, todo)
    queue_train = list(trainings)
    lock = threading.Condition()
    results = []  # (unit, status)
    running = [0]

    def worker(unit):
        try:
            st = run_unit(s, unit, runner, threads)
        except Interrupted:
            st = "interrupted"
        except Exception as e:  # a bug or a file error: the unit fails, the sweep goes on
            st = "failed"
            try:
                write_json(os.path.join(unit_dir(out, unit), "failed.json"),
                           {"status": "failed", "spec": unit["spec"],
                            "error": f"ces-sweep: {type(e).__name__}: {e}",
                            "log": os.path.relpath(os.path.join(unit_dir(out, unit), "log.txt"),
                                                   out), "timing": {}})
            except OSError:
                pass
        with lock:
            results.append((unit, st))
            running[0] -= 1
            lock.notify()

    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum
        runner.stop()
        with lock:
            lock.notify()

    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        while True:
            with lock:
                while results:
                    unit, st = results.pop(0)
                    if st in ("ok", "failed"):
                        progress.update(unit, st)
                    if unit["kind"] == "training":
                        for c in waiting.pop(unit["id"], []):
                            if st == "ok":
                                ready.append(c)
                            elif st == "failed":
                                progress.update(c, "failed")
                if stop["signal"] is None:
                    while running[0] < jobs and (queue_train or ready):
                        unit = queue_train.pop(0) if queue_train else ready.pop(0)
                        running[0] += 1
                        threading.Thread(target=worker, args=(unit,), daemon=True).start()
                if running[0] == 0 and (stop["signal"] is not None or not (queue_train or ready)):
                    break
                lock.wait(timeout=1.0)
            if progress.tty:
                progress.update(None, None)
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
    progress.update(None, None, final=True)
    if stop["signal"] is not None:
        say(f"stopped by signal {stop['signal']}; finished cells are kept, a rerun goes on")
        return 128 + stop["signal"]
    return 0
