#!/usr/bin/env python3
"""The dependency rule of src/smg (docs/architecture.md): each folder includes only itself and
the folders below it in LAYERS. Reads every library file's `#include "smg/..."` lines and
prints each back-edge as FILE:LINE; exits 1 if there is one. Tests (*_test.cpp) are exempt:
they may build their inputs with readers and check writers above the code they test.

Usage: check_layers.py SRC_DIR [--add FILE:INCLUDE | --graph | --doc DOC]
--add pretends FILE (relative to SRC_DIR) has one more include line, so that a test can show
that a back-edge fails the check without touching the tree.
--graph prints the folders and their include edges as a Mermaid diagram (docs/architecture.md);
--doc DOC checks that DOC holds that diagram as it is now (exit 1 if not)."""
import pathlib
import re
import sys

# Bottom to top.
LAYERS = ["util", "renewables", "model", "demand_game", "storage_game", "leader", "inputs", "app",
          "results", "cli"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"smg/([a-z_]+)/[^"]+"')


def library_includes(src, extra=None):
    """(file relative to src, line number, folder, included folder) for every smg include of the
    library's files in folders (tests exempt), with the lines of `extra` appended to their file."""
    extra = extra or {}
    for path in sorted(p for p in src.rglob("*") if p.suffix in (".hpp", ".cpp")):
        rel = path.relative_to(src)
        if len(rel.parts) == 1 or path.name.endswith("_test.cpp"):
            continue  # src/smg/version.*: the base, includes nothing of smg; tests are exempt
        lines = path.read_text(encoding="utf-8").splitlines() + extra.get(str(rel), [])
        yield rel, 0, rel.parts[0], None  # the file itself, so that an unknown folder is named
        for number, line in enumerate(lines, 1):
            m = INCLUDE.match(line)
            if m:
                yield rel, number, rel.parts[0], m.group(1)


def violations(src, extra):
    rank = {name: i for i, name in enumerate(LAYERS)}
    found = []
    for rel, number, folder, included in library_includes(src, extra):
        if folder not in rank:
            if included is None:
                found.append(f"{rel}: folder '{folder}' is not in the layer order {LAYERS} (tests/layers/check_layers.py)")
            continue
        if included in rank and rank[included] > rank[folder]:
            found.append(f"{rel}:{number}: {folder}/ includes {included}/, which is above it "
                         f"({' < '.join(LAYERS)})")
    return found


def graph(src):
    """Mermaid flowchart of the folder-level include edges of the library (tests exempt)."""
    edges = {(folder, included) for _, _, folder, included in library_includes(src)
             if included is not None and included != folder}
    lines = ["```mermaid", "flowchart BT"]
    lines += [f"  {a} --> {b}" for a, b in sorted(edges, key=lambda e: (-LAYERS.index(e[0]), -LAYERS.index(e[1])))]
    lines.append("```")
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) == 3 and argv[2] == "--graph":
        print(graph(pathlib.Path(argv[1])), end="")
        return 0
    if len(argv) == 4 and argv[2] == "--doc":
        expected = graph(pathlib.Path(argv[1]))
        if expected not in pathlib.Path(argv[3]).read_text(encoding="utf-8"):
            print(f"{argv[3]} does not hold the include graph as it is now; replace its mermaid block with:\n{expected}")
            return 1
        print(f"check_layers: {argv[3]} shows the include graph as it is")
        return 0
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
