#!/usr/bin/env python3
"""The include rules of docs/DESIGN.md "Parts", checked on the source tree.

    include_rules.py SOURCE_DIR              check every file; exit 1 on a violation
    include_rules.py SOURCE_DIR --self-test  also prove that each rule catches a
                                             forbidden include planted in a file of
                                             the folder it guards

A rule names the files it applies to (a path prefix) and the includes they may
not have (a prefix of the included path). Comments are ignored; both "..." and
<...> includes count.
"""
import os
import re
import sys

# (where: path prefixes, forbidden include prefixes, why)
RULES = [
    (["rt_mesh/"], ["vulkan/", "GLFW/", "engine/"], "rt_mesh has no Vulkan, GLFW or engine include"),
    (["engine/"], ["CGAL/", "coin/", "opensubdiv/", "Eigen/", "rt_mesh/bake/", "rt_mesh/core/weights.h"],
     "the engine links runtime and asset only (no CGAL, CLP, OpenSubdiv, Eigen, bake)"),
    (["rt_mesh/include/rt_mesh/core/", "rt_mesh/src/core/"], ["rt_mesh/asset/", "rt_mesh/runtime/", "rt_mesh/bake/"],
     "core depends on nothing else of rt_mesh"),
    (["rt_mesh/include/rt_mesh/asset/", "rt_mesh/src/asset/"], ["rt_mesh/runtime/", "rt_mesh/bake/",
                                                                "rt_mesh/core/weights.h"],
     "asset depends on core only"),
    (["rt_mesh/include/rt_mesh/runtime/", "rt_mesh/src/runtime/"], ["rt_mesh/bake/", "rt_mesh/core/weights.h"],
     "runtime depends on asset and core only (never the bake)"),
    (["samples/"], ["CGAL/", "coin/", "opensubdiv/", "Eigen/"], "samples use the libraries' own headers"),
    (["rt_mesh/include/"], ["CGAL/", "coin/", "opensubdiv/", "Eigen/", "tiny_gltf", "nlohmann/"],
     "public headers expose no third-party type"),
    # The GPL boundary: CGAL's triangulations (rt_mesh/cgal/) are the tests'
    # oracle and the bench's baseline, never in what a game links or the bake.
    (["rt_mesh/include/rt_mesh/core/", "rt_mesh/src/core/", "rt_mesh/include/rt_mesh/asset/", "rt_mesh/src/asset/",
      "rt_mesh/include/rt_mesh/runtime/", "rt_mesh/src/runtime/", "rt_mesh/include/rt_mesh/bake/", "rt_mesh/src/bake/",
      "engine/", "samples/embed/", "samples/walkthrough/", "samples/common/"], ["rt_mesh/cgal/"],
     "only tests, benchmarks and the CLI's bench link the CGAL oracle (GPL-3)"),
]

# Third-party headers confined to the translation units that own them.
CONFINED = [
    ("CGAL/", ["rt_mesh/src/cgal/regular_cgal.cpp", "rt_mesh/src/cgal/mesh_metrics.cpp"]),
    ("coin/", ["rt_mesh/src/core/weights/lp_clp.cpp"]),
    ("opensubdiv/", ["rt_mesh/src/bake/subdiv.cpp"]),
    ("tiny_gltf", ["rt_mesh/src/asset/", "tests/fuzz/"]),
    ("Eigen/", ["rt_mesh/src/core/weights/", "rt_mesh/src/bake/", "tests/"]),
    ("GLFW/", ["engine/src/present/"]),
]

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
SOURCES = (".h", ".hpp", ".cpp", ".cc")


def includes(text):
    """(line number, included path) of every include outside comments."""
    out, in_block = [], False
    for no, line in enumerate(text.splitlines(), 1):
        if in_block:
            if "*/" not in line:
                continue
            line, in_block = line.split("*/", 1)[1], False
        if "/*" in line and "*/" not in line.split("/*", 1)[1]:
            line, in_block = line.split("/*", 1)[0], True
        m = INCLUDE.match(line)
        if m:
            out.append((no, m.group(1)))
    return out


def violations(rel, text):
    found = []
    for no, inc in includes(text):
        for where, forbidden, why in RULES:
            if any(rel.startswith(w) for w in where) and any(inc.startswith(f) for f in forbidden):
                found.append(f"{rel}:{no}: #include {inc}: {why}")
        for prefix, owners in CONFINED:
            if inc.startswith(prefix) and not any(rel.startswith(o) for o in owners):
                found.append(f"{rel}:{no}: #include {inc}: only {', '.join(owners)} may include {prefix}")
    return found


def tree(root):
    for top in ("rt_mesh", "engine", "samples", "tests"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if f.endswith(SOURCES):
                    path = os.path.join(dirpath, f)
                    yield os.path.relpath(path, root).replace(os.sep, "/"), path


def self_test():
    """Each rule must catch a planted include in a file of its folder."""
    planted = []
    for where, forbidden, why in RULES:
        for f in forbidden:
            planted.append((where[0] + "planted.cpp", f + "x.h"))
    for prefix, owners in CONFINED:
        planted.append(("engine/src/planted.cpp" if not prefix.startswith("GLFW") else "rt_mesh/src/planted.cpp",
                        prefix + "x.h"))
    missed = [(rel, inc) for rel, inc in planted if not violations(rel, f'#include "{inc}"\n')]
    for rel, inc in missed:
        print(f"self-test: a planted #include {inc} in {rel} was not caught")
    print(f"self-test: {len(planted) - len(missed)}/{len(planted)} planted forbidden includes caught")
    return not missed


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    root = sys.argv[1]
    found, files = [], 0
    for rel, path in tree(root):
        files += 1
        with open(path, encoding="utf-8", errors="replace") as fh:
            found += violations(rel, fh.read())
    for v in found:
        print(v)
    print(f"include rules: {files} files, {len(found)} violation(s)")
    ok = not found
    if "--self-test" in sys.argv[2:]:
        ok = self_test() and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
