"""Reading a CES trace, format v1 (docs/trace-format.md), for the scripts beside this file.

    header, rows = ces_trace.read(path)

Refuses, naming the file and line (SystemExit with the message): a file whose first line is not
the header {"format": "ces-trace", "version": 1, ...}, another version, a line that is not JSON,
and a trace without its closing {"end": true, "cycles": N} line (truncated).
"""
import json


def read(path):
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
