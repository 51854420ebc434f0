#!/usr/bin/env python3
"""Record a run's snapshots, replay it, compare (tests/replay/CMakeLists.txt).

  replay_runs.py small PROGRAM DIR   the small program: its printed lines
  replay_runs.py mail PROGRAM DIR    the mail robot: its trace rows and its report
  replay_runs.py mcl PROGRAM DIR LOG ces-mcl on a log, in each mode: its trace rows and outputs

A replay must print (or trace) exactly the recorded run's lines from its snapshot's cycle to its
stop; recording must not change the run; a foreign, old, truncated or corrupt snapshot and a
replay with other flags are refused with a message that says which.
"""
import json
import os
import shutil
import subprocess
import sys

mode, program, out = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)


def run(*args, expect=0):
    p = subprocess.run([program, *args], capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"{' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p


def refused(args, words):
    p = run(*args, expect=1)
    for w in words:
        if w not in p.stderr:
            sys.exit(f"{' '.join(args)}: the error does not say '{w}':\n{p.stderr}")


def check_bad_snapshots(flags, snaps, stop):
    """Copies of the snapshot directory with one bad file each, and a replay with another seed."""
    # The snapshot the replay starts from: the latest at or before the stop.
    latest = max(f for f in os.listdir(snaps) if f.endswith(".snap") and int(f[6:15]) <= int(stop))
    text = open(os.path.join(snaps, latest), "rb").read()
    for name, content, words in [
        ("truncated", text[: len(text) - 100], ["truncated"]),
        ("corrupt", text[:-1] + bytes([text[-1] ^ 1]), ["corrupt"]),
        ("old", text.replace(b"CES snapshot 1\n", b"CES snapshot 0\n", 1), ["format version 0"]),
        ("foreign", b'{"not": "a snapshot"}\n' + text, ["is not a CES snapshot"]),
    ]:
        bad = os.path.join(out, "bad-" + name)
        shutil.copytree(snaps, bad)
        with open(os.path.join(bad, latest), "wb") as f:
            f.write(content)
        refused([*flags, "--replay", bad, "--stop-at", stop], [words[0], latest])
    seed_at = flags.index("--seed") + 1
    other = [*flags[:seed_at], str(int(flags[seed_at]) + 1), *flags[seed_at + 1 :]]
    refused([*other, "--replay", snaps, "--stop-at", stop], ["was recorded with seed"])
    print("bad snapshot directories and another seed: refused")


def trace_parts(lines, what):
    """A version-1 trace's header and its cycle rows (docs/trace-format.md), its end line checked."""
    if not lines or not lines[0].startswith('{"format":"ces-trace"'):
        sys.exit(f"{what}: the trace does not start with a ces-trace header")
    if not lines[-1].startswith('{"end":true'):
        sys.exit(f"{what}: the trace has no end line")
    return lines[0], lines[1:-1]


def lines_match(original, replayed, what):
    if not replayed:
        sys.exit(f"{what}: the replay wrote no line")
    if len(replayed) >= len(original):
        sys.exit(f"{what}: the replay wrote {len(replayed)} lines, the whole run {len(original)}")
    first = original.index(replayed[0]) if replayed[0] in original else -1
    if first < 0 or original[first : first + len(replayed)] != replayed:
        sys.exit(f"{what}: the replay's lines are not the recorded run's\n{replayed[0]}")
    print(f"{what}: {len(replayed)} lines equal to the recorded run's lines {first}-{first + len(replayed) - 1}")
    return first


if mode == "small":
    snaps = os.path.join(out, "snaps")
    flags = ["--seed", "7", "--samples", "500"]
    plain = run(*flags).stdout.splitlines()
    recorded = run(*flags, "--snapshots", snaps, "--snapshot-every", "40").stdout.splitlines()
    if plain != recorded:
        sys.exit("recording snapshots changed the program's output")
    if len(plain) != 400:
        sys.exit(f"{len(plain)} lines, expected 400")
    # Stop at cycle 250: the snapshot of cycle 240 is restored, cycles 240-249 run again.
    p = run(*flags, "--replay", snaps, "--stop-at", "250")
    replayed = p.stdout.splitlines()
    first = lines_match(plain, replayed, "small program, --stop-at 250")
    if first != 240 or len(replayed) != 10 or "cycle-000000240.snap" not in p.stderr:
        sys.exit(f"expected cycles 240-249 from the snapshot of cycle 240:\n{p.stderr}")
    # From the start (no snapshot at or before cycle 30).
    replayed = run(*flags, "--replay", snaps, "--stop-at", "30").stdout.splitlines()
    if replayed != plain[:30]:
        sys.exit("a replay to cycle 30 does not print the run's first 30 lines")
    run(*flags, "--stop-at", "12x", expect=1)
    refused([*flags, "--replay", snaps, "--stop-at", "500"], ["before reaching --stop-at 500"])
    check_bad_snapshots(flags, snaps, "250")
elif mode == "mcl":
    log = sys.argv[4]
    # Each mode on the short log: a recording leaves the outputs and the trace as they were; a
    # replay to a middle cycle (and, tracking, to a time) traces the recorded rows from its
    # snapshot on, string for string.
    for name, particles in (("tracking", "500"), ("global", "3000"), ("kidnapped", "3000")):
        d = os.path.join(out, name)
        os.makedirs(d)
        snaps = os.path.join(d, "snaps")
        flags = ["--log", log, "--mode", name, "--particles", particles, "--seed", "5"]
        run(*flags, "--out", os.path.join(d, "plain"), "--trace", os.path.join(d, "plain.trace"))
        run(*flags, "--out", os.path.join(d, "rec"), "--trace", os.path.join(d, "rec.trace"),
            "--snapshots", snaps, "--snapshot-every", "40")
        for f in ("trajectory.csv", "plain.trace"):
            a = open(os.path.join(d, "plain", f) if f != "plain.trace" else os.path.join(d, f)).read()
            b = open(os.path.join(d, "rec", f) if f != "plain.trace" else os.path.join(d, "rec.trace")).read()
            if a != b:
                sys.exit(f"mcl {name}: recording snapshots changed {f}")
        header, original = trace_parts(open(os.path.join(d, "rec.trace")).read().splitlines(),
                                       f"mcl {name}")
        rows = [json.loads(r) for r in original]
        if [r["cycle"] for r in rows] != list(range(len(rows))) or len(rows) < 100:
            sys.exit(f"mcl {name}: {len(rows)} rows, not numbered 0, 1, ...")
        stops = ["100"] + ([f"{rows[110]['t']}s"] if name == "tracking" else [])
        for stop in stops:
            trace = os.path.join(d, f"replay-{stop}.trace")
            p = run(*flags, "--out", os.path.join(d, "replay"), "--replay", snaps, "--stop-at", stop,
                    "--trace", trace)
            replayed_header, replayed = trace_parts(open(trace).read().splitlines(),
                                                    f"mcl {name}, --stop-at {stop}")
            if replayed_header != header:
                sys.exit(f"mcl {name}, --stop-at {stop}: the replay's trace header is not the run's")
            first = lines_match(original, replayed, f"mcl {name}, --stop-at {stop}")
            # A time stops at the first cycle whose reading is at least that late.
            end = 100 if stop == "100" else next(i for i, r in enumerate(rows) if r["t"] >= rows[110]["t"])
            if first != 80 or first + len(replayed) != end or "cycle-000000080.snap" not in p.stderr:
                sys.exit(f"mcl {name}, --stop-at {stop}: expected the rows of cycles 80-{end - 1} "
                         f"from the snapshot of cycle 80, got {first}-{first + len(replayed) - 1}:\n{p.stderr}")
            if os.path.exists(os.path.join(d, "replay", "report.json")):
                sys.exit(f"mcl {name}: a stopped replay wrote the run's report")
        if name == "tracking":
            check_bad_snapshots(flags, snaps, "100")
            other = [*flags[:3], "global", *flags[4:]]
            refused([*other, "--replay", snaps, "--stop-at", "100"], ["another run on a log", "mode global"])
else:
    weights = os.path.join(out, "weights.json")
    snaps = os.path.join(out, "snaps")
    run("--train", "--time", "60", "--seed", "3", "--weights", weights)
    flags = ["--time", "300", "--seed", "4", "--weights", weights]
    run(*flags, "--report", os.path.join(out, "plain.json"))
    run(*flags, "--report", os.path.join(out, "recorded.json"),
        "--trace", os.path.join(out, "recorded.jsonl"), "--snapshots", snaps, "--snapshot-every", "100")

    def report(name):
        r = json.load(open(os.path.join(out, name)))
        for k in ("wall_seconds", "real_time_factor", "peak_rss_mib_by_hour", "heap_in_use_mib_by_hour"):
            r.pop(k)
        return r

    if report("plain.json") != report("recorded.json"):
        sys.exit("recording snapshots changed the run's report")
    header, original = trace_parts(open(os.path.join(out, "recorded.jsonl")).read().splitlines(),
                                   "the recorded run")
    for stop in ("450", "180s"):
        trace = os.path.join(out, f"replay-{stop}.jsonl")
        p = run(*flags, "--replay", snaps, "--stop-at", stop, "--trace", trace)
        replayed_header, replayed = trace_parts(open(trace).read().splitlines(),
                                                f"mail, --stop-at {stop}")
        if replayed_header != header:
            sys.exit(f"mail, --stop-at {stop}: the replay's trace header is not the run's")
        lines_match(original, replayed, f"mail, --stop-at {stop}")
        if "from '" not in p.stderr:
            sys.exit(f"--stop-at {stop} did not start from a snapshot:\n{p.stderr}")
    check_bad_snapshots(flags, snaps, "450")
print("ok")
