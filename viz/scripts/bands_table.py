#!/usr/bin/env python3
"""The observation bands of run folders at one stage, as Markdown: what Figs. 13 and 14 show.

    /usr/bin/python3 viz/scripts/bands_table.py RUN [RUN ...] [--stage -1] [--bands 3 4 5 8]

Per run and band (bands.csv, the snapshot of the stage; -1: the final one): the discs, the Mohr
circle of the symmetric band stress (centre (σ1 + σ2)/2 and radius (σ1 − σ2)/2, kPa), the
direction of σ1 from the vertical (deg, counter-clockwise), the non-symmetry (σ̂1'2' − σ̂2'1')/σ̂kk
and the couple stress m̂1'3 (N/m) and m̂1'3/(σ̂kk d50). band.json says how the bands were cut
(band_width_m, band_length_m: 0 = strips through the specimen).
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdem_run import Run  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--stage", type=int, default=-1, help="index into the run's stages (default -1: the final one)")
    ap.add_argument("--bands", type=int, nargs="*", default=[3, 4, 5, 8])
    a = ap.parse_args()
    print("| run | bands cut | band | discs | Mohr centre kPa | radius kPa | σ1 from vertical ° | asym % | m̂1'3 N/m "
          "| m̂1'3/(σkk d50) |")
    print("|" + "---|" * 10)
    for path in a.runs:
        run = Run(path)
        b = run.band_json
        width = b["band_width_m"] / b["d50_m"]
        length = b.get("band_length_m", 0.0) / b["d50_m"]
        cut = "strips %.1f d50" % width if length <= 0 else "%.1f × %.1f d50" % (width, length)
        snap = run.stage_snapshots()[a.stage]
        cols = run.band_rows(snap.index)
        for n in a.bands:
            k = int(np.flatnonzero(cols["band"] == n)[0])
            s1, s2 = cols["sigma_1"][k], cols["sigma_2"][k]
            kk = cols["s11b"][k] + cols["s22b"][k]
            print("| %s | %s | %d | %d | %.0f | %.0f | %+.1f | %.2f | %+.0f | %+.4f |" % (
                run.name, cut, n, cols["discs"][k], 0.5e-3 * (s1 + s2), 0.5e-3 * (s1 - s2),
                cols["major_from_vertical"][k], 100 * (cols["s12b"][k] - cols["s21b"][k]) / kk,
                cols["m13b"][k], cols["m13_norm"][k]))


if __name__ == "__main__":
    main()
