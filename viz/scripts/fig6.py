#!/usr/bin/python3
"""The paper's Fig. 6 for one or more mdem run folders: stress ratio sigma11/sigma22 and volumetric
strain eps_v against axial strain eps11, one curve per run, on one chart.

    /usr/bin/python3 viz/scripts/fig6.py RUN [RUN ...] -o fig6.png

Each run is labelled by its alpha (from summary.json) unless --labels is given. Strains are shown
in percent; eps_v is compression positive (the paper's sign: first compressive, then dilatant).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_history(run):
    """history.csv of a run folder as a dict of columns (floats)."""
    path = os.path.join(run, "history.csv")
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.reader(lines))
    header, data = rows[0], rows[1:]
    cols = {name: [] for name in header}
    for r in data:
        for name, v in zip(header, r):
            cols[name].append(float(v))
    return cols


def label_of(run):
    try:
        with open(os.path.join(run, "summary.json")) as f:
            return "alpha = %g" % json.load(f)["alpha"]
    except (OSError, KeyError, ValueError):
        return os.path.basename(os.path.normpath(run))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="run folders (each with history.csv)")
    ap.add_argument("-o", "--out", default="fig6.png", help="PNG to write")
    ap.add_argument("--labels", nargs="*", help="one label per run")
    a = ap.parse_args(argv)
    labels = a.labels or [label_of(r) for r in a.runs]
    if len(labels) != len(a.runs):
        sys.exit("fig6: give one label per run")

    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6.5, 7.5))
    for run, lab in zip(a.runs, labels):
        h = read_history(run)
        e11 = [100 * v for v in h["eps11"]]
        top.plot(e11, h["stress_ratio"], label=lab)
        bottom.plot(e11, [100 * v for v in h["epsv"]], label=lab)
    top.set_ylabel(r"stress ratio $\sigma_{11}/\sigma_{22}$")
    top.grid(alpha=0.3)
    top.legend()
    bottom.axhline(0, color="0.6", lw=0.8)
    bottom.set_xlabel(r"axial strain $\varepsilon_{11}$ (%)")
    bottom.set_ylabel(r"volumetric strain $\varepsilon_v$ (%), compression +")
    bottom.grid(alpha=0.3)
    fig.suptitle("Biaxial compression (mdem; cf. Iwashita & Oda 1998, Fig. 6)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)
    print("fig6: wrote", a.out)


if __name__ == "__main__":
    main(sys.argv[1:])
