#!/usr/bin/python3
"""Checks that the runtime's includes point down its layers (docs/runtime.md, "Layers").

Every runtime source and header belongs to a layer: a folder of runtime/src, or, for a public
header, the layer of the folder that implements it (PUBLIC below). A file may include headers of
its own layer or of lower ones, never of a higher one; outside the runtime (compiler/, ros/,
examples/, bench/, peers/) no file includes a private header of runtime/src. The runtime's own
tests (tests/) may include private headers: they test them.

Usage: check-layers.py [ROOT]   (exit 1 and one line per violation, FILE:LINE: why)
"""
import pathlib
import re
import sys

# Ranks, bottom to top. Folders with the same rank are one layer and may include each other:
# core/ and learn/ are the language's semantics together (operations carry the scores training
# needs, learn.hpp; approximators return prob<>).
FOLDERS = {
    "kernels": 0, "io": 0,
    "core": 1, "learn": 1,
    "robot": 2, "datasets": 2,
    "sim": 3, "localization": 3,
    "shell": 4,
}
PUBLIC = {
    "error.hpp": 0, "parallel.hpp": 0, "vector_math.hpp": 0, "atomic_file.hpp": 0,
    "config.hpp": 1, "engine.hpp": 1, "prob.hpp": 1, "library.hpp": 1, "multiply.hpp": 1,
    "gaussian.hpp": 1, "gaussian_mixture.hpp": 1, "gaussian_nd.hpp": 1, "observe.hpp": 1,
    "ops.hpp": 1, "problock.hpp": 1, "pose.hpp": 1,
    "likelihood.hpp": 1, "format.hpp": 1, "tracked.hpp": 1, "approximator.hpp": 1,
    "learn.hpp": 1, "fa.hpp": 1, "train.hpp": 1, "core_events.hpp": 1, "training_losses.hpp": 1,
    "robot.hpp": 2, "datasets.hpp": 2, "watch.hpp": 2,
    "sim.hpp": 3, "ros.hpp": 3, "localization.hpp": 3, "mcl_run.hpp": 3, "laser_robot.hpp": 3,
    "program.hpp": 4, "replay.hpp": 4,
    "ces.hpp": 5,  # everything a CES program sees: what cesc's output includes
}
NAMES = {0: "kernels/io", 1: "core/learn", 2: "robot/datasets", 3: "sim/localization",
         4: "shell", 5: "the umbrella header"}
OUTSIDE = ["compiler", "ros", "examples", "bench", "peers"]
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCES = {".cpp", ".hpp", ".in", ".h"}


def includes(path):
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1), m.group(2)


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    src = root / "runtime" / "src"
    public = root / "runtime" / "include" / "ces"
    problems = []

    def rank_of_private(target):
        rel = target.relative_to(src)
        if len(rel.parts) < 2 or rel.parts[0] not in FOLDERS:
            return None
        return FOLDERS[rel.parts[0]]

    def check(path, own, own_name):
        for number, kind, name in includes(path):
            where = f"{path.relative_to(root)}:{number}"
            if kind == "<" and name.startswith("ces/"):
                header = name[4:]
                if header not in PUBLIC:
                    problems.append(f"{where}: <{name}> has no layer (add it to PUBLIC in "
                                    "scripts/check-layers.py)")
                elif PUBLIC[header] > own:
                    problems.append(f"{where}: {own_name} includes <{name}> of "
                                    f"{NAMES[PUBLIC[header]]}, a higher layer")
            elif kind == '"':
                target = next((p for p in (path.parent / name, src / name) if p.is_file()), None)
                if target is None or src not in target.resolve().parents:
                    continue  # a header of the file's own component outside runtime/src
                r = rank_of_private(target.resolve())
                if r is not None and r > own:
                    problems.append(f"{where}: {own_name} includes \"{name}\" of {NAMES[r]}, "
                                    "a higher layer")

    for path in sorted(src.rglob("*")):
        if path.suffix not in SOURCES or not path.is_file():
            continue
        folder = path.relative_to(src).parts[0]
        if folder not in FOLDERS:
            problems.append(f"{path.relative_to(root)}: runtime/src/{folder} is not a layer "
                            "(add it to FOLDERS in scripts/check-layers.py)")
            continue
        check(path, FOLDERS[folder], f"{folder}/")
    for path in sorted(public.glob("*.hpp")):
        if path.name not in PUBLIC:
            problems.append(f"{path.relative_to(root)}: a public header with no layer (add it "
                            "to PUBLIC in scripts/check-layers.py)")
            continue
        check(path, PUBLIC[path.name], f"<ces/{path.name}>")
    for top in OUTSIDE:
        for path in sorted((root / top).rglob("*")) if (root / top).is_dir() else []:
            if (path.suffix not in SOURCES or not path.is_file()
                    or any(p.startswith("build") for p in path.relative_to(root).parts)):
                continue
            for number, kind, name in includes(path):
                if kind != '"':
                    continue
                for base in (path.parent, src):
                    target = (base / name).resolve()
                    if target.is_file() and src in target.parents:
                        problems.append(f"{path.relative_to(root)}:{number}: {top}/ includes "
                                        f"the runtime's private header \"{name}\"")
                        break

    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} include(s) against the layers (docs/runtime.md, \"Layers\")")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
