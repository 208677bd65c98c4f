#!/usr/bin/python3
"""The paper's Fig. 6 for one or more mdem run folders: stress ratio sigma11/sigma22 and volumetric
strain eps_v against axial strain eps11, one curve per run, on one chart.

    /usr/bin/python3 viz/scripts/fig6.py RUN [RUN ...] -o fig6.png

Each run is labelled by its alpha (from summary.json, else scene.toml) unless --labels is given.
Strains are shown in percent; eps_v is compression positive (the paper's sign: first compressive,
then dilatant). The chart itself is figures.fig6 (viz/scripts/figures.py makes it with the others).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from figures import fig6  # noqa: E402
from mdem_run import Run  # noqa: E402


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="run folders (each with history.csv)")
    ap.add_argument("-o", "--out", default="fig6.png", help="PNG to write")
    ap.add_argument("--labels", nargs="*", help="one label per run")
    a = ap.parse_args(argv)
    if a.labels and len(a.labels) != len(a.runs):
        sys.exit("fig6: give one label per run")
    fig6([Run(r) for r in a.runs], a.out, a.labels)


if __name__ == "__main__":
    main(sys.argv[1:])
