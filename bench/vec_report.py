#!/usr/bin/env python3
"""The vectoriser's remarks for the hot loops, from a build directory's compile_commands.json:
g++ -fopt-info-vec-optimized / -fopt-info-vec-missed, clang -Rpass[-missed|-analysis]=loop-vectorize.
Writes OUTDIR/<source>.<gcc|clang>.txt, each remark counted once per distinct text.

  bench/vec_report.py BUILD_DIR OUTDIR
"""
import json
import os
import shlex
import subprocess
import sys
import tempfile
from collections import Counter

# (the contact law is vectorised by hand with Highway, kernels/src/contact_law-inl.hpp; what is left to
# the compilers' vectorisers: the gather, the leapfrog and the bench floor loops)
SOURCES = ("kernels/src/contacts.cpp", "kernels/src/integrate.cpp", "bench/bench_contacts.cpp")
KEEP = SOURCES


def main():
    build, outdir = sys.argv[1], sys.argv[2]
    os.makedirs(outdir, exist_ok=True)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + "/"
    for e in json.load(open(os.path.join(build, "compile_commands.json"))):
        if not e["file"].endswith(SOURCES):
            continue
        cmd = shlex.split(e["command"])
        cmd[cmd.index("-o") + 1] = "/dev/null"
        name = os.path.basename(e["file"]).removesuffix(".cpp")
        if "clang" in os.path.basename(cmd[0]):
            tag = "clang"
            r = subprocess.run(cmd + ["-Rpass=loop-vectorize", "-Rpass-missed=loop-vectorize",
                                      "-Rpass-analysis=loop-vectorize"],
                               cwd=e["directory"], capture_output=True, text=True)
            text = r.stderr
        else:
            tag = "gcc"
            text = ""
            for kind in ("optimized", "missed"):
                with tempfile.NamedTemporaryFile(suffix=".txt", delete=False) as t:
                    path = t.name
                os.unlink(path)  # -fopt-info appends to an existing file
                subprocess.run(cmd + [f"-fopt-info-vec-{kind}={path}"], cwd=e["directory"], check=True)
                text += open(path).read()
                os.unlink(path)
        lines = [l.replace(root, "") for l in text.splitlines()
                 if any(k in l for k in KEEP) and any(m in l for m in ("remark", "optimized:", "missed:", "warning"))
                 and "statement clobbers memory" not in l and "can throw an exception" not in l]
        with open(os.path.join(outdir, f"{name}.{tag}.txt"), "w") as f:
            for l, n in sorted(Counter(lines).items()):
                f.write(f"{n:3d}x {l}\n")


if __name__ == "__main__":
    main()
