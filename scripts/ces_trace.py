"""Reading a CES trace, format v1 (docs/trace-format.md), for the scripts beside this file.

    header, rows = ces_trace.read(path)               # any robot's trace
    header, rows = ces_trace.read(path, robot="sim")  # only the simulator's (mail robot)

Refuses, naming the file and line (SystemExit with the message): a file whose first line is not
the header {"format": "ces-trace", "version": 1, ...}, another version, a line that is not JSON,
a trace without its closing {"end": true, "cycles": N} line (truncated), and, when `robot` is
given, a trace of another robot (a log's trace from ces-mcl has other cycle keys than the
simulator's: docs/trace-format.md, "A log's trace").
"""
import json


def read(path, robot=None):
    rows, header, ended = [], None, False
    with open(path) as f:
        for n, line in enumerate(f, 1):
            try:
                j = json.loads(line)
            except ValueError as e:
                raise SystemExit(f"{path}:{n}: not a JSON line ({e}): the trace is damaged or truncated")
            if n == 1:
                if not isinstance(j, dict) or j.get("format") != "ces-trace":
                    raise SystemExit(f"{path}:1: not a CES trace (no header line; docs/trace-format.md)")
                if j.get("version") != 1:
                    raise SystemExit(f"{path}:1: a CES trace of version {j.get('version')!r}, not 1")
                if robot is not None and j.get("robot") != robot:
                    raise SystemExit(f"{path}:1: a trace of the {j.get('robot')!r} robot, not of {robot!r}: "
                                     "this script reads the simulator's traces")
                header = j
            elif ended:
                raise SystemExit(f"{path}:{n}: a line after the end line")
            elif j.get("end") is True:
                if j.get("cycles") != len(rows):
                    raise SystemExit(f"{path}:{n}: the end line says {j.get('cycles')} cycles, the trace has {len(rows)}")
                ended = True
            else:
                rows.append(j)
    if header is None:
        raise SystemExit(f"{path}: empty file: not a CES trace")
    if not ended:
        raise SystemExit(f"{path}: truncated after {len(rows)} cycles (no end line)")
    return header, rows
