#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Checks docs/architecture.md against the tree, so the maintainer's guide cannot drift:
- ptm/ptm.hpp (the umbrella header) includes every public header of core/include/ptm/;
- every public header has exactly one row in the guide's table of public headers;
- every folder of core/src/ is named in that table, and every source file there is covered by a row
  (the row names the file or its folder);
- every file a row names beside a folder (`src/rti/` (`rti.cpp`, `hsh_kernels.*`)) is in that folder;
- every path the guide names (core/src/..., src/<folder>/<file>, photo_io/src/...) exists.
Usage: check_guide.py SOURCE_DIR. Exit 0 when the guide agrees with the tree, 1 with the list of
disagreements otherwise."""
import glob
import os
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
guide_path = os.path.join(root, "docs", "architecture.md")
guide = open(guide_path, encoding="utf-8").read()
include_dir = os.path.join(root, "core", "include", "ptm")
src_dir = os.path.join(root, "core", "src")
problems = []

headers = sorted(f for f in os.listdir(include_dir) if f.endswith(".hpp"))
umbrella = open(os.path.join(include_dir, "ptm.hpp"), encoding="utf-8").read()
included = set(re.findall(r'#include "ptm/([^"]+)"', umbrella))
# version.hpp is generated into the build tree, so it is not in core/include/ptm/ but is included.
for h in headers:
    if h != "ptm.hpp" and h not in included:
        problems.append(f"ptm/ptm.hpp does not include ptm/{h}")

table = guide.split("## Public headers", 1)[-1].split("\n## ", 1)[0]
rows = {}  # header -> its sources column
for line in table.splitlines():
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    m = re.fullmatch(r"`([a-z0-9_]+\.hpp)`", cells[0]) if len(cells) >= 3 else None
    if not m:
        continue
    if m.group(1) in rows:
        problems.append(f"docs/architecture.md: two rows for the public header {m.group(1)}")
    rows[m.group(1)] = cells[-1]
for h in headers:
    if h != "ptm.hpp" and h not in rows:
        problems.append(f"docs/architecture.md: no row for the public header {h}")
for h in rows:
    if h != "version.hpp" and h not in headers:
        problems.append(f"docs/architecture.md: a row for {h}, which is not in core/include/ptm/")

# Each row's sources, in order: `src/<folder>/` or `src/<folder>/<file>` sets the folder that the
# bare file names after it (`rti.cpp`, `web_jpeg.*`) are looked up in.
covered_folders, covered_files = set(), set()
for h, sources in rows.items():
    folder = None
    for token in re.findall(r"`([^`]+)`", sources):
        named = re.fullmatch(r"src/([a-z0-9_]+)(?:/([A-Za-z0-9_.*]*))?", token)
        if named:
            folder = named.group(1)
            if named.group(2):
                covered_files.add(f"{folder}/{named.group(2)}")
            else:
                covered_folders.add(folder)
        elif folder and re.fullmatch(r"[a-z0-9_]+\.(cpp|hpp|\*)", token):
            found = glob.glob(os.path.join(src_dir, folder, token))
            if not found:
                problems.append(f"docs/architecture.md: the row of {h} names `{token}` beside src/{folder}/, "
                                f"which has no such file")
for dirpath, _, files in os.walk(src_dir):
    for f in files:
        if not f.endswith((".cpp", ".hpp")):
            continue
        rel = os.path.relpath(os.path.join(dirpath, f), src_dir).replace(os.sep, "/")
        folder = rel.split("/")[0]
        stem = rel.rsplit(".", 1)[0]
        if folder not in covered_folders and rel not in covered_files and f"{stem}.*" not in covered_files:
            problems.append(f"docs/architecture.md: no row of the public headers names core/src/{rel} or its folder")
for folder in sorted(os.listdir(src_dir)):
    if os.path.isdir(os.path.join(src_dir, folder)) and not re.search(rf"src/{re.escape(folder)}\b", table):
        problems.append(f"docs/architecture.md: the table of public headers never names core/src/{folder}/")

for path in sorted(set(re.findall(r"`((?:core/|photo_io/)?src/[A-Za-z0-9_./-]+)`", guide))):
    if "<" in path:
        continue
    candidates = [os.path.join(root, path)] if path.startswith(("core/", "photo_io/")) else []
    if path.startswith("src/"):
        candidates += [os.path.join(root, "core", path), os.path.join(root, "photo_io", path),
                       os.path.join(root, "opencv_module", "ptm", path), os.path.join(root, "viewer", path)]
    if not any(os.path.exists(c.rstrip("/")) for c in candidates):
        problems.append(f"docs/architecture.md names `{path}`, which is not in the tree")

for p in problems:
    print(p)
print(f"guide check: {len(problems)} disagreement(s) over {len(headers)} public headers")
sys.exit(1 if problems else 0)
