"""The sweep's settings: the defaults, under the sweep file (.toml or .json), under the flags;
resolve() checks them all before anything runs, so that bad input costs no cell. The resolved
settings are what every other part reads, and what OUT/sweep.json and a Slurm submission's
settings.json hold: a dict of plain values, so that an array task reads them back from JSON."""

import json
import math
import os
import re
import shlex

from .common import UsageError


DEFAULTS = {
    "program": None, "out": None, "backend": "local", "jobs": 0, "build": None, "wait": False,
    "partition": None, "time_limit": None, "sbatch_args": [], "max_running": 0,
    "cpus_per_task": 1, "keep_traces": False,
    # CES_ variables every run gets (default: those of the environment ces-sweep starts in)
    "env": None,
    # mail
    "worlds": None, "train_seeds": None, "test_seeds": None,
    "train_time": 7200.0, "test_time": 1200.0, "long_time": 7200.0, "gesture_time": 300.0,
    # mcl
    "logs": None, "modes": ["tracking"], "seeds": None, "particles": None,
}
FILE_KEYS = set(DEFAULTS)
MAIL_KEYS = {"worlds", "train_seeds", "test_seeds", "train_time", "test_time", "long_time",
             "gesture_time", "keep_traces"}
MCL_KEYS = {"logs", "modes", "seeds", "particles"}
MCL_MODES = ("tracking", "global", "kidnapped")
# Environment variables ces-sweep sets itself for each run (a caller's would change the runs).
OWN_ENV = ("CES_GUIDE", "CES_GUIDE_WEAVE", "CES_GUIDE_TURN_EVERY", "CES_WORLD", "CES_THREADS",
           "CES_SEED")


def parse_seeds(value, what):
    """A seed list: a list of whole numbers, or text like "1,2,10-14"."""
    if isinstance(value, int) and not isinstance(value, bool):
        value = [value]
    items = []
    if isinstance(value, str):
        for part in [p.strip() for p in value.split(",")]:
            m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", part)
            if m:
                a, b = int(m.group(1)), int(m.group(2))
                if b < a:
                    raise UsageError(f"{what}: the range '{part}' runs backwards")
                items.extend(range(a, b + 1))
            elif re.fullmatch(r"\d+", part):
                items.append(int(part))
            else:
                raise UsageError(f"{what}: '{part}' is not a seed (a whole number >= 0, or a range "
                                 f"like 1-5) in '{value}'")
    elif isinstance(value, list):
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise UsageError(f"{what}: {v!r} is not a seed (a whole number >= 0)")
            items.append(v)
    else:
        raise UsageError(f"{what}: {value!r} is not a seed list")
    if not items:
        raise UsageError(f"{what}: no seeds given")
    seen = set()
    for s in items:
        if s in seen:
            raise UsageError(f"{what}: seed {s} is given twice")
        seen.add(s)
    return items


def parse_list(value, what):
    if isinstance(value, str):
        items = [p.strip() for p in value.split(",") if p.strip()]
    elif isinstance(value, list) and all(isinstance(v, str) for v in value):
        items = value
    else:
        raise UsageError(f"{what}: {value!r} is not a list of names")
    if not items:
        raise UsageError(f"{what}: empty")
    return items


def parse_time(value, what, zero_ok=False):
    try:
        t = float(value)
    except (TypeError, ValueError):
        raise UsageError(f"{what}: '{value}' is not a number of seconds") from None
    if not math.isfinite(t) or t < 0 or (t == 0 and not zero_ok):
        raise UsageError(f"{what}: {value} must be {'>= 0' if zero_ok else '> 0'} seconds")
    return t


def read_sweep_file(path):
    if not os.path.isfile(path):
        raise UsageError(f"the sweep file '{path}' does not exist")
    if path.endswith(".toml"):
        try:
            import tomllib
        except ImportError:
            raise UsageError("TOML sweep files need Python 3.11 (tomllib); write it as JSON") from None
        try:
            with open(path, "rb") as f:
                data = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise UsageError(f"{path}: not TOML: {e}") from None
    elif path.endswith(".json"):
        try:
            with open(path) as f:
                data = json.load(f)
        except ValueError as e:
            raise UsageError(f"{path}: not JSON: {e}") from None
    else:
        raise UsageError(f"{path}: a sweep file is .toml or .json")
    if not isinstance(data, dict):
        raise UsageError(f"{path}: a sweep file is a table of settings")
    # A null (JSON) is a key not given.
    data = {k: v for k, v in data.items() if v is not None}
    unknown = sorted(set(data) - FILE_KEYS)
    if unknown:
        raise UsageError(f"{path}: unknown key(s) {', '.join(unknown)} (known: "
                         f"{', '.join(sorted(FILE_KEYS))})")
    # Paths in the file are relative to the file's folder.
    base = os.path.dirname(os.path.abspath(path))

    def rel(p):
        return p if os.path.isabs(p) else os.path.normpath(os.path.join(base, p))
    for key in ("out", "build"):
        if isinstance(data.get(key), str):
            data[key] = rel(data[key])
    for key in ("worlds", "logs"):
        if key in data:
            items = parse_list(data[key], f"{path}: {key}")
            data[key] = [w if w == "builtin" else rel(w) for w in items]
    return data


def resolve(args, file_settings):
    """The sweep's settings: flags over the file over the defaults, checked."""
    s = dict(DEFAULTS)
    s.update(file_settings or {})
    for key in FILE_KEYS:
        v = getattr(args, key, None)
        if v is not None and v != []:
            s[key] = v
    if args.command in ("mail", "mcl"):
        if s["program"] not in (None, args.command):
            raise UsageError(f"the sweep file's program is {s['program']}, not {args.command}")
        s["program"] = args.command
    if s["program"] not in ("mail", "mcl"):
        raise UsageError("the sweep names no program: `program = \"mail\"` or \"mcl\" in the file, "
                         "or ces-sweep mail|mcl")
    if not s["out"]:
        raise UsageError("no output folder: --out DIR (or `out` in the sweep file)")
    s["out"] = os.path.abspath(s["out"])
    if s["backend"] not in ("local", "slurm"):
        raise UsageError(f"--backend {s['backend']}: local or slurm")
    try:
        s["jobs"] = int(s["jobs"])
        s["max_running"] = int(s["max_running"])
        s["cpus_per_task"] = int(s["cpus_per_task"])
    except (TypeError, ValueError):
        raise UsageError("jobs, max_running and cpus_per_task are whole numbers") from None
    if s["jobs"] < 0 or s["max_running"] < 0 or s["cpus_per_task"] < 1:
        raise UsageError("--jobs and --max-running are >= 0 (0: the default), --cpus-per-task >= 1")
    if s["jobs"] == 0:
        s["jobs"] = os.cpu_count() or 1
    if isinstance(s["sbatch_args"], str):
        s["sbatch_args"] = shlex.split(s["sbatch_args"])
    if s["env"] is None:
        s["env"] = {k: v for k, v in sorted(os.environ.items())
                    if k.startswith("CES_") and k not in OWN_ENV}
    if not isinstance(s["env"], dict) or not all(
            isinstance(k, str) and k.startswith("CES_") and isinstance(v, str)
            for k, v in s["env"].items()):
        raise UsageError("env: a table of CES_ variables and their values (text)")
    own = sorted(set(s["env"]) & set(OWN_ENV))
    if own:
        raise UsageError(f"env: ces-sweep sets {', '.join(own)} itself for each run")
    if s["program"] == "mail":
        for key, flag in (("worlds", "--worlds"), ("train_seeds", "--train-seeds"),
                          ("test_seeds", "--test-seeds")):
            if s[key] is None:
                raise UsageError(f"a mail sweep needs {flag}")
        s["worlds"] = parse_list(s["worlds"], "--worlds")
        s["train_seeds"] = parse_seeds(s["train_seeds"], "--train-seeds")
        s["test_seeds"] = parse_seeds(s["test_seeds"], "--test-seeds")
        s["train_time"] = parse_time(s["train_time"], "--train-time")
        s["test_time"] = parse_time(s["test_time"], "--test-time")
        s["gesture_time"] = parse_time(s["gesture_time"], "--gesture-time")
        s["long_time"] = parse_time(s["long_time"], "--long-time", zero_ok=True)
        s["worlds"] = [w if w == "builtin" else os.path.abspath(w) for w in s["worlds"]]
    else:
        for key, flag in (("logs", "--logs"), ("seeds", "--seeds")):
            if s[key] is None:
                raise UsageError(f"an mcl sweep needs {flag}")
        s["logs"] = [os.path.abspath(p) for p in parse_list(s["logs"], "--logs")]
        s["modes"] = parse_list(s["modes"], "--modes")
        for m in s["modes"]:
            if m not in MCL_MODES:
                raise UsageError(f"--modes: '{m}' is not one of {', '.join(MCL_MODES)}")
        s["seeds"] = parse_seeds(s["seeds"], "--seeds")
        if s["particles"] is not None:
            try:
                s["particles"] = int(s["particles"])
            except (TypeError, ValueError):
                raise UsageError(f"--particles: '{s['particles']}' is not a whole number") from None
            if s["particles"] < 1:
                raise UsageError("--particles must be >= 1")
    return s


def find_binaries(s, script):
    """The programs the cells run, as absolute paths; a clear error when one is not built.
    script: the entry script's absolute path."""
    here = os.path.dirname(script)
    names = ["mail", "mail_sensors"] if s["program"] == "mail" else ["ces-mcl"]
    if s["build"]:
        build = os.path.abspath(s["build"])
        if not os.path.isdir(build):
            raise UsageError(f"--build {s['build']}: no such folder")
        places = [os.path.join(build, "examples")]
    else:
        # From the source tree: its build folder; installed: beside ces-sweep (ces-mcl only).
        places = [os.path.join(here, "..", "build", "examples"), here]
    found = {}
    for n in names:
        for p in places:
            c = os.path.normpath(os.path.join(p, n))
            if os.path.isfile(c) and os.access(c, os.X_OK):
                found[n] = c
                break
        else:
            where = " or ".join(os.path.normpath(p) for p in places)
            targets = "mail mail_sensors" if s["program"] == "mail" else "ces_mcl"
            raise UsageError(f"{n} is not built in {where} (cmake --build BUILD --target {targets}; "
                             f"--build BUILD names the build folder)")
    return found
