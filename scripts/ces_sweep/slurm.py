"""The Slurm backend: the unfinished units as sbatch job arrays (the trainings, then the cells
depending on them), each array task `ces-sweep _task` running one unit from the submission's
frozen settings; with --wait, polling squeue with the local backend's progress bar. Every
submission's job ids go to OUT/slurm/jobs.json, so that no second sweep on OUT starts while
they are queued."""

import os
import re
import shlex
import shutil
import signal
import subprocess
import time

from .cell import Interrupted, Runner, run_unit
from .common import UsageError, load_json, say, write_atomically, write_json
from .local import Progress
from .plan import failure, finished, make_plan, pending_units


def slurm_cmd(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True)
    except FileNotFoundError:
        raise UsageError(f"{cmd[0]} is not installed: --backend slurm needs Slurm's commands "
                         "(apt-get install slurm-client; scripts/slurm-local.sh for one node)") from None


def slurm_max_array_size():
    r = slurm_cmd(["scontrol", "show", "config"])
    m = re.search(r"^MaxArraySize\s*=\s*(\d+)", r.stdout, re.M)
    return int(m.group(1)) if m else 1001


def slurm_queued(job_ids):
    """The sweep's jobs still known to Slurm (pending or running), or None if Slurm does not
    answer."""
    r = slurm_cmd(["squeue", "-h", "-o", "%F %t"])
    if r.returncode != 0:
        return None
    ids = {str(j) for j in job_ids}
    return [ln.split()[0] for ln in r.stdout.splitlines() if ln.split() and ln.split()[0] in ids]


def refuse_if_queued(out, required):
    """Refuses to run a sweep whose earlier Slurm jobs are still queued or running: they would
    run the same units. Without Slurm's commands (a local sweep) nothing is checked unless
    `required`."""
    earlier = load_json(os.path.join(out, "slurm", "jobs.json")) or {"submissions": []}
    ids = [j for sub in earlier["submissions"] for j in sub["jobs"]]
    if not ids or (not required and shutil.which("squeue") is None):
        return
    q = slurm_queued(ids)
    if q is None:
        if required:
            raise UsageError("squeue does not answer (is SLURM_CONF set? scripts/slurm-local.sh "
                             "status)")
        return
    if q:
        raise UsageError(f"jobs {', '.join(sorted(set(q)))} of this sweep are still queued or "
                         f"running: wait for them (ces-sweep gather {out}) or scancel them")


def run_slurm(s, plan, argv_python, entry):
    """Submits the unfinished units as job arrays: the trainings, then the cells with
    --dependency=afterany on the training arrays (a cell whose training failed then ends at once
    and is reported failed, instead of waiting for ever as with afterok). entry: the entry
    script's absolute path, which each task runs."""
    out = s["out"]
    sdir = os.path.join(out, "slurm")
    os.makedirs(sdir, exist_ok=True)
    jobs_file = os.path.join(sdir, "jobs.json")
    earlier = load_json(jobs_file) or {"submissions": []}
    refuse_if_queued(out, required=True)
    trainings, cells = pending_units(s, plan)
    if not trainings and not cells:
        say("every cell has finished before; gathering")
        return 0
    if shutil.which("sbatch") is None:
        raise UsageError("sbatch is not installed: --backend slurm needs Slurm's commands "
                         "(apt-get install slurm-client; scripts/slurm-local.sh for one node)")
    n = len(earlier["submissions"])
    sub = os.path.join(sdir, f"submit-{n}")
    os.makedirs(sub, exist_ok=True)
    # The task reads this copy of the settings: a later invocation cannot change a queued task.
    write_json(os.path.join(sub, "settings.json"), s)
    script = os.path.join(sub, "task.sh")
    write_atomically(script, "#!/bin/sh\n# One unit of a ces-sweep (docs/sweeps.md).\n"
                     f"exec {shlex.quote(argv_python)} {shlex.quote(entry)} "
                     f"_task {shlex.quote(sub)} \"$1\" \"$SLURM_ARRAY_TASK_ID\"\n")
    os.chmod(script, 0o755)
    max_array = slurm_max_array_size()
    common = ["--parsable", f"--cpus-per-task={s['cpus_per_task']}", f"--chdir={out}"]
    if s["partition"]:
        common.append(f"--partition={s['partition']}")
    if s["time_limit"]:
        common.append(f"--time={s['time_limit']}")
    common += list(s["sbatch_args"])
    submitted = []

    def submit(kind, units, dependency):
        ids = []
        for k in range(0, len(units), max_array):
            chunk = units[k:k + max_array]
            name = f"{kind}-{k // max_array}"
            write_atomically(os.path.join(sub, f"{name}.txt"),
                             "".join(u["id"] + "\n" for u in chunk))
            arr = f"0-{len(chunk) - 1}" + (f"%{s['max_running']}" if s["max_running"] else "")
            cmd = ["sbatch", *common, f"--array={arr}", f"--job-name=ces-sweep-{kind}",
                   f"--output={os.path.join(sub, name + '-%a.out')}"]
            if dependency:
                cmd.append(f"--dependency=afterany:{':'.join(dependency)}")
            cmd += [script, name]
            r = slurm_cmd(cmd)
            if r.returncode != 0:
                raise UsageError(f"sbatch failed: {r.stderr.strip() or r.stdout.strip()}")
            ids.append(r.stdout.strip().split(";")[0])
        return ids

    train_ids = submit("trainings", trainings, None) if trainings else []
    submitted += train_ids
    if cells:
        submitted += submit("cells", cells, train_ids)
    earlier["submissions"].append({"dir": os.path.relpath(sub, out), "jobs": submitted,
                                   "trainings": len(trainings), "cells": len(cells)})
    write_json(jobs_file, earlier)
    say(f"submitted {len(trainings)} trainings and {len(cells)} cells as job(s) "
        f"{', '.join(submitted)}")
    if not s["wait"]:
        say(f"not waiting: `ces-sweep gather {out}` once they have run (squeue shows them)")
        return None
    progress = Progress(s, plan, trainings + cells)
    seen = set()
    quiet_since = None
    try:
        while True:
            for u in trainings + cells:
                if u["id"] in seen:
                    continue
                if finished(out, u):
                    seen.add(u["id"])
                    progress.update(u, "ok")
                elif failure(out, u):
                    seen.add(u["id"])
                    progress.update(u, "failed")
            q = slurm_queued(submitted)
            if q is None:
                quiet_since = quiet_since or time.monotonic()
                if time.monotonic() - quiet_since > 120:
                    raise UsageError("squeue has not answered for 2 minutes; the jobs may still "
                                     f"run: ces-sweep gather {out} later")
            else:
                quiet_since = None
                if not q:
                    break
            if progress.tty:
                progress.update(None, None)
            time.sleep(2)
    except KeyboardInterrupt:
        say(f"no longer waiting; the jobs go on (scancel {' '.join(submitted)} stops them)")
        return 130
    progress.update(None, None, final=True)
    return 0


def task_main(sub, listname, index):
    """One Slurm array task: the unit on line `index` of the submission's list."""
    s = load_json(os.path.join(sub, "settings.json"))
    if s is None:
        say(f"{sub}/settings.json is missing")
        return 2
    with open(os.path.join(sub, f"{listname}.txt")) as f:
        ids = [ln.strip() for ln in f if ln.strip()]
    uid = ids[int(index)]
    plan = make_plan(s)
    units = {u["id"]: u for u in plan["trainings"] + plan["cells"]}
    unit = units[uid]
    if unit["kind"] == "cell" and unit["training"] is not None:
        tr = units[unit["training"]]
        if not finished(s["out"], tr):
            say(f"{uid}: its training {tr['id']} has not finished; not run")
            return 1
    runner = Runner()

    def on_signal(signum, frame):
        runner.stop()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    threads = int(os.environ.get("SLURM_CPUS_PER_TASK", s.get("cpus_per_task", 1)))
    try:
        st = run_unit(s, unit, runner, threads)
    except Interrupted:
        say(f"{uid}: cancelled")
        return 143
    say(f"{uid}: {st}")
    return 0 if st in ("ok", "busy") else 1
