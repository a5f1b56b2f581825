#!/usr/bin/env python3
"""The dependency rule of src/smg (docs/architecture.md): each folder includes only itself and
the folders below it in LAYERS. Reads every library file's `#include "smg/..."` lines and
prints each back-edge as FILE:LINE; exits 1 if there is one. Tests (*_test.cpp) are exempt:
they may build their inputs with readers and check writers above the code they test.

Usage: check_layers.py SRC_DIR [--add FILE:INCLUDE]
--add pretends FILE (relative to SRC_DIR) has one more include line, so that a test can show
that a back-edge fails the check without touching the tree."""
import pathlib
import re
import sys

# Bottom to top.
LAYERS = ["util", "renewables", "model", "demand_game", "storage_game", "leader", "inputs", "app",
          "results", "cli"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"smg/([a-z_]+)/[^"]+"')


def violations(src, extra):
    rank = {name: i for i, name in enumerate(LAYERS)}
    found = []
    files = sorted(p for p in src.rglob("*") if p.suffix in (".hpp", ".cpp"))
    for path in files:
        rel = path.relative_to(src)
        if len(rel.parts) == 1:
            continue  # src/smg/version.*: the base, includes nothing of smg
        folder = rel.parts[0]
        if path.name.endswith("_test.cpp"):
            continue
        if folder not in rank:
            found.append(f"{rel}: folder '{folder}' is not in the layer order {LAYERS} (tests/layers/check_layers.py)")
            continue
        lines = path.read_text(encoding="utf-8").splitlines() + extra.get(str(rel), [])
        for number, line in enumerate(lines, 1):
            m = INCLUDE.match(line)
            if m and m.group(1) in rank and rank[m.group(1)] > rank[folder]:
                found.append(f"{rel}:{number}: {folder}/ includes {m.group(1)}/, which is above it "
                             f"({' < '.join(LAYERS)})")
    return found


def main(argv):
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--add"):
        print(__doc__, file=sys.stderr)
        return 2
    src = pathlib.Path(argv[1])
    extra = {}
    if len(argv) == 4:
        file, include = argv[3].split(":", 1)
        extra[file] = [f'#include "{include}"']
    found = violations(src, extra)
    for v in found:
        print(v)
    if found:
        print(f"check_layers: {len(found)} include(s) against the dependency rule")
        return 1
    print(f"check_layers: every include of {src} follows {' < '.join(LAYERS)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
