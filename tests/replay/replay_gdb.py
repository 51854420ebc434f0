#!/usr/bin/env python3
"""gdb on a replay (tests/replay/CMakeLists.txt): record the small program's snapshots, replay it
to cycle 250 under gdb in batch mode with `break ces::replay_stop`, go `up` into the .ces frame
and print the prob<> x through runtime/share/ces/gdb/ces_printers.py. The frame must be replay_small.ces
and the printed mean the one the program printed for cycle 249 (x at the top of cycle 250).

  replay_gdb.py GDB PROGRAM PRINTERS DIR
"""
import os
import re
import shutil
import subprocess
import sys

gdb, program, printers, out = sys.argv[1:5]
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
snaps = os.path.join(out, "snaps")
flags = ["--seed", "7", "--samples", "500"]
rec = subprocess.run([program, *flags, "--snapshots", snaps, "--snapshot-every", "40"],
                     capture_output=True, text=True, check=True)
line = next(l for l in rec.stdout.splitlines() if l.startswith("cycle 249 "))
program_mean = float(line.split()[3])

cmd = [gdb, "-nx", "-batch", "-ex", "set confirm off", "-ex", f"source {printers}",
       "-ex", "break ces::replay_stop", "-ex", "run", "-ex", "up", "-ex", "frame",
       "-ex", "print x", "-ex", "print k", "-ex", "continue",
       "--args", program, *flags, "--replay", snaps, "--stop-at", "250"]
p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
text = p.stdout + p.stderr
print(text)
if "Breakpoint 1, " not in text or "replay_stop" not in text:
    sys.exit("gdb did not stop at ces::replay_stop")
if not re.search(r"replay_small\.ces:\d+", text):
    sys.exit("`up` did not land in replay_small.ces")
m = re.search(r"= prob<double> sampled: 500 samples, mean ([-+0-9.eE]+), sd ([0-9.eE+-]+)", text)
if not m:
    sys.exit("`print x` did not go through the prob<> printer")
if float(m.group(1)) != program_mean:
    sys.exit(f"the printer's mean {m.group(1)} is not the program's {program_mean!r}")
if not re.search(r"\$\d+ = 250\b", text):
    sys.exit("the loop counter k at the stop is not 250")
if "exited normally" not in text:
    sys.exit("the replay did not end cleanly after the stop")
print(f"gdb: stopped in replay_small.ces, x's mean {m.group(1)} = the program's")
