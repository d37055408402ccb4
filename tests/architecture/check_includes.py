#!/usr/bin/env python3
"""Checks the layering of docs/architecture.md: every `#include "hexflesh/<folder>/X.h"` in common/,
gpu/ and stages/ names a folder that the including folder may use, and the header exists there.

  python3 tests/architecture/check_includes.py [SOURCE_DIR]

Prints each include that breaks the rule and exits 1, or prints a count and exits 0.
"""
import os
import re
import sys

# What each concept folder of common/ may include, besides itself: the layers of docs/architecture.md.
COMMON = {
    "util": set(),
    "grid": {"util"},
    "hdf5": {"util", "grid"},
    "model": {"util"},
    "mesh": {"util"},
    "scene": {"util", "mesh"},
    "winding": {"util", "mesh"},
    "nurbs": {"util"},
    "voxel": {"util", "grid"},
    "sampling": {"util", "grid", "voxel", "model", "mesh", "scene", "winding"},
    "vdb": {"util", "grid", "voxel"},
    "tables": {"util", "grid", "hdf5", "voxel", "model", "mesh"},
    "stage": {"util", "grid", "hdf5"},
    "inputs": {"util", "grid", "model", "mesh", "scene", "voxel", "sampling", "winding"},
}
SOLVER = {"util", "grid", "hdf5"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"hexflesh/([^"]+)"', re.M)


def folders(source):
    """(folder name, path, what it may include) for common/*, gpu/ and every stage."""
    for name, allowed in COMMON.items():
        yield name, os.path.join(source, "common", name), allowed
    yield "solver", os.path.join(source, "gpu"), SOLVER
    stages = os.path.join(source, "stages")
    for stage in sorted(os.listdir(stages)):
        if os.path.isdir(os.path.join(stages, stage)):
            # A stage may use all of common/ and the solver, but no other stage.
            yield stage, os.path.join(stages, stage), set(COMMON) | {"solver"}


def main():
    source = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", ".."))
    homes = {name: path for name, path, _ in folders(source)}
    unknown = sorted(set(os.listdir(os.path.join(source, "common"))) - set(COMMON) - {"CMakeLists.txt"})
    problems = [f"common/{u}: a folder docs/architecture.md and this check do not know" for u in unknown]
    checked = 0
    for name, path, allowed in folders(source):
        for file in sorted(os.listdir(path)):
            if not file.endswith((".h", ".cpp", ".cu")):
                continue
            text = open(os.path.join(path, file), encoding="utf-8").read()
            for match in INCLUDE.finditer(text):
                checked += 1
                target = match.group(1)
                where = f"{os.path.relpath(os.path.join(path, file), source)}: hexflesh/{target}"
                if "/" not in target:
                    if target != "Version.h":
                        problems.append(f"{where}: not in a folder")
                    continue
                folder, header = target.split("/", 1)
                if folder not in homes:
                    problems.append(f"{where}: no folder '{folder}'")
                elif not os.path.isfile(os.path.join(homes[folder], header)):
                    problems.append(f"{where}: no such header")
                elif folder != name and folder not in allowed:
                    problems.append(f"{where}: '{name}' may not include '{folder}'")
    for problem in problems:
        print(problem)
    print(f"{checked} includes checked, {len(problems)} breaking the layers of docs/architecture.md")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
