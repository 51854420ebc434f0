"""The command line: the subcommands, their flags (each flag overrides the sweep file's key of
the same name, see settings.py), one ces-sweep per OUT (a lock), and the exit statuses. `script`
is the entry script's absolute path: the Slurm tasks run it again, and the programs are found
relative to it."""

import argparse
import fcntl
import os
import shutil
import sys
import time

from .common import UsageError, load_json, say, write_json
from .gather import first_difference, strip_timing, write_summary
from .local import run_local
from .plan import make_plan, pending_units
from .settings import DEFAULTS, MAIL_KEYS, MCL_KEYS, find_binaries, read_sweep_file, resolve
from .slurm import refuse_if_queued, run_slurm, slurm_queued, task_main


USAGE = """\
ces-sweep: run a grid of CES cells locally or on Slurm and gather their reports (docs/sweeps.md).

  ces-sweep mail --worlds builtin,W.json --train-seeds 1,2 --test-seeds 3-5 --out DIR [options]
  ces-sweep mcl --logs A.log.gz,B.log.gz --modes tracking,global --seeds 1,2 --out DIR [options]
  ces-sweep run SWEEP.toml|SWEEP.json [options]      the grid from a file; flags override it
  ces-sweep gather DIR                               summarise what DIR holds (after --backend slurm)
  ces-sweep compare A/summary.json B/summary.json    equal but for the timing fields?

Writes DIR/summary.json, DIR/summary.md and DIR/summary.png. Exit status: 0 when every cell ran
(whether or not the bar holds: the summary says), 3 when some failed or have not run yet, 2 for
bad input, 130 when interrupted.
"""


def add_common(p):
    g = p.add_argument_group("where and how")
    g.add_argument("--out", help="the sweep's folder (summary, cells, logs)")
    g.add_argument("--backend", choices=["local", "slurm"], help="local (default) or slurm")
    g.add_argument("--jobs", type=int, help="local: cells at a time (default: the machine's cores)")
    g.add_argument("--build", help="the CMake build folder with the programs (default: the source "
                                   "tree's build/)")
    g.add_argument("--wait", action="store_true", default=None,
                   help="slurm: block until the jobs end, then gather")
    g.add_argument("--partition", help="slurm: the partition (sbatch --partition)")
    g.add_argument("--time-limit", dest="time_limit", help="slurm: each task's time limit "
                                                           "(sbatch --time, e.g. 30:00)")
    g.add_argument("--cpus-per-task", dest="cpus_per_task", type=int,
                   help="slurm: CPUs per task, also the programs' CES_THREADS (default 1)")
    g.add_argument("--max-running", dest="max_running", type=int,
                   help="slurm: at most this many tasks of an array at once (--array=...%%N)")
    g.add_argument("--dry-run", dest="dry_run", action="store_true",
                   help="say what would run (the grid, what has finished) and run nothing")
    g.add_argument("--sbatch-arg", dest="sbatch_args", action="append", default=[],
                   help="slurm: one more sbatch argument, e.g. --sbatch-arg=--account=robots "
                        "(repeatable)")


def add_mail(p):
    g = p.add_argument_group("the mail grid")
    g.add_argument("--worlds", help="builtin and/or world files, comma-separated")
    g.add_argument("--train-seeds", dest="train_seeds", help="e.g. 1,2 or 1-5")
    g.add_argument("--test-seeds", dest="test_seeds", help="e.g. 3,4 or 101-110")
    g.add_argument("--train-time", dest="train_time", type=float,
                   help="simulated s of the guided data run (default 7200)")
    g.add_argument("--test-time", dest="test_time", type=float,
                   help="simulated s of each test run (default 1200)")
    g.add_argument("--long-time", dest="long_time", type=float,
                   help="simulated s of each training's long run (default 7200; 0: none)")
    g.add_argument("--gesture-time", dest="gesture_time", type=float,
                   help="simulated s of each gesture session (default 300)")
    g.add_argument("--keep-traces", dest="keep_traces", action="store_true", default=None,
                   help="keep the guided runs' traces (large) after training")


def add_mcl(p):
    g = p.add_argument_group("the ces-mcl grid")
    g.add_argument("--logs", help="CARMEN logs, comma-separated")
    g.add_argument("--modes", help="tracking,global,kidnapped (default tracking)")
    g.add_argument("--seeds", help="e.g. 1,2 or 1-5")
    g.add_argument("--particles", type=int, help="ces-mcl --particles (default: its own)")


def main(argv, script):
    ap = argparse.ArgumentParser(
        prog="ces-sweep", description=USAGE.split("\n\n")[0].split(": ", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(USAGE.split("\n")[2:]))
    sub = ap.add_subparsers(dest="command", metavar="COMMAND")
    pm = sub.add_parser("mail", help="the mail robot: worlds x training seeds x test seeds")
    add_mail(pm)
    add_common(pm)
    pc = sub.add_parser("mcl", help="ces-mcl: logs x modes x seeds")
    add_mcl(pc)
    add_common(pc)
    pr = sub.add_parser("run", help="the grid of a sweep file (.toml or .json)")
    pr.add_argument("file")
    add_mail(pr)
    add_mcl(pr)
    add_common(pr)
    pg = sub.add_parser("gather", help="summarise a sweep's folder")
    pg.add_argument("dir")
    pq = sub.add_parser("compare", help="two summary.json files equal but for their timing fields")
    pq.add_argument("a")
    pq.add_argument("b")
    pt = sub.add_parser("_task")  # one Slurm array task (internal)
    pt.add_argument("sub")
    pt.add_argument("list")
    pt.add_argument("index")
    args = ap.parse_args(argv)
    if args.command is None:
        ap.print_help()
        return 2
    if args.command == "_task":
        return task_main(args.sub, args.list, args.index)
    if args.command == "compare":
        a, b = load_json(args.a), load_json(args.b)
        for p, x in ((args.a, a), (args.b, b)):
            if x is None:
                raise UsageError(f"'{p}' is not a readable summary.json")
        if strip_timing(a) == strip_timing(b):
            print("the same (timing fields left out)")
            return 0
        diff = first_difference(strip_timing(a), strip_timing(b), "")
        print(f"different: {diff}")
        return 1
    if args.command == "gather":
        loaded = load_json(os.path.join(args.dir, "sweep.json"))
        if loaded is None:
            raise UsageError(f"'{args.dir}' holds no sweep (no sweep.json)")
        s = dict(DEFAULTS) | loaded
        s["out"] = os.path.abspath(args.dir)
        try:  # only for the summary's timing fields: gathering needs no programs
            s["binaries"] = find_binaries(s, script)
        except UsageError:
            pass
        plan = make_plan(s)
        if s["backend"] == "slurm":
            jobs = load_json(os.path.join(args.dir, "slurm", "jobs.json")) or {"submissions": []}
            ids = [j for sb in jobs["submissions"] for j in sb["jobs"]]
            q = slurm_queued(ids) if ids and shutil.which("squeue") else []
            if q:
                say(f"jobs {', '.join(sorted(set(q)))} are still queued or running: the summary "
                    "has what is finished so far")
        return write_summary(s, plan, None, None)
    file_settings = read_sweep_file(args.file) if args.command == "run" else None
    s = resolve(args, file_settings)
    s["binaries"] = find_binaries(s, script)
    plan = make_plan(s)
    if args.dry_run:
        trainings, cells = pending_units(s, plan)
        print(f"{s['program']} sweep into {s['out']}, backend {s['backend']}: "
              f"{len(plan['trainings'])} trainings and {len(plan['cells'])} cells, of which "
              f"{len(trainings)} trainings and {len(cells)} cells still to run")
        for u in trainings + cells:
            print(f"  {u['id']}")
        return 0
    os.makedirs(s["out"], exist_ok=True)
    # One ces-sweep at a time on a folder: two would run the same cells twice.
    lock = open(os.path.join(s["out"], ".lock"), "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        raise UsageError(f"another ces-sweep is running on {s['out']}") from None
    # OUT/sweep.json: the resolved grid, itself a sweep file (`ces-sweep run OUT/sweep.json`).
    other = MCL_KEYS if s["program"] == "mail" else MAIL_KEYS
    write_json(os.path.join(s["out"], "sweep.json"),
               {k: s[k] for k in DEFAULTS if k != "wait" and k not in other and s[k] is not None})
    started = time.monotonic()
    if s["backend"] == "local":
        refuse_if_queued(s["out"], required=False)
        status = run_local(s, plan)
    else:
        status = run_slurm(s, plan, sys.executable, script)
        if status is None:
            return 0
    return write_summary(s, plan, started, status)


def run(argv, script):
    """main() with its errors as exit statuses (the entry script exits with the result)."""
    try:
        return main(argv, script)
    except UsageError as e:
        say(str(e))
        return 2
    except KeyboardInterrupt:
        say("interrupted")
        return 130
    except BrokenPipeError:  # the reader of our output went away (| head): nothing to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as e:
        say(f"{e.strerror or e}: {e.filename or ''}".rstrip(": "))
        return 1
