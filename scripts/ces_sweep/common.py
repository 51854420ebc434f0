"""What every part of ces-sweep shares: bad input (UsageError, exit status 2), its messages on
stderr, and its files. Every file ces-sweep writes goes through write_atomically, so that a sweep
stopped at any moment leaves each file whole or absent (a half-written result.json would be taken
for a result by the next run)."""

import hashlib
import json
import os
import sys
import threading


class UsageError(Exception):
    """Bad input: printed as one line, no traceback, exit status 2."""


def say(msg):
    print(f"ces-sweep: {msg}", file=sys.stderr, flush=True)


def write_atomically(path, text):
    """Writes text to path through a temporary name beside it, fsynced, then renamed: a reader
    sees the old file or the whole new one, never a part."""
    tmp = f"{path}.tmp{os.getpid()}.{threading.get_ident()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def write_json(path, obj):
    write_atomically(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def sha256_of(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def fmt_num(x):
    return str(int(x)) if float(x).is_integer() else repr(float(x))
