#!/usr/bin/env python3
"""A study's table: the measures of compare_runs.py for many runs, grouped over specimen seeds.

    /usr/bin/python3 viz/scripts/study.py RUN [RUN ...] [--seed-suffix _s] [--json out.json]

Runs whose folder names differ only by a trailing seed suffix ("a5_width_s1", "a5_width_s2", ...)
form a group; each group gets one row per measure with the mean over its seeds and the spread
(max - min) that is the noise floor of that measure. Measures (see compare_runs.py):
  peak, eps_peak, drop, residual        contact-average sigma11/sigma22
  b_peak, b_eps_peak, b_drop, b_residual  boundary ratio, platen stress / p0
  eps_turn, epsv_end                    eps11 where eps_v turns from compression to dilation, eps_v at the end
  inclination, thickness_d50            the main band
  rot10_in/out, dil3_in/out             shares of discs rotated > 10 deg and dilating < -3 % in the last
                                        stage increment, inside bands 4-5 / outside
  m13n_b4, m13n_b5                      m_1'3 / (sigma_kk d50) in bands 4 and 5 at the final stage
"""
import argparse
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_runs import measures  # noqa: E402

COLUMNS = [("peak", "peak σ11/σ22", 1, "%.3f"), ("eps_peak", "ε11 at peak %", 100, "%.2f"),
           ("drop", "drop %", 100, "%.1f"), ("residual", "residual", 1, "%.3f"),
           ("b_peak", "peak σ11ᵇ/p0", 1, "%.3f"), ("b_eps_peak", "ε11 at peak %", 100, "%.2f"),
           ("b_drop", "drop %", 100, "%.1f"), ("b_residual", "residual", 1, "%.3f"),
           ("eps_turn", "εv turn at ε11 %", 100, "%.2f"), ("epsv_end", "εv end %", 100, "%.2f"),
           ("inclination", "band °", 1, "%.1f"), ("thickness_d50", "thickness d50", 1, "%.1f"),
           ("rot10_in", "rot>10° in %", 100, "%.1f"), ("rot10_out", "out %", 100, "%.1f"),
           ("dil3_in", "dil<−3 % in %", 100, "%.1f"), ("dil3_out", "out %", 100, "%.1f"),
           ("m13n_b4", "m̂/(σkk d50) b4", 1, "%.4f"), ("m13n_b5", "b5", 1, "%.4f")]


def group_of(name, suffix):
    m = re.match(r"^(.*)%s(\d+)$" % re.escape(suffix), name)
    return (m.group(1), int(m.group(2))) if m else (name, None)


def row(cells):
    return "| " + " | ".join(cells) + " |"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--seed-suffix", default="_s", help="the seed suffix of the folder names (default _s)")
    ap.add_argument("--json", help="also write every run's numbers to this file")
    a = ap.parse_args()
    ms = []
    for p in a.runs:
        m = measures(p)
        m["group"], m["seed"] = group_of(os.path.basename(os.path.normpath(p)), a.seed_suffix)
        ms.append(m)
    header = ["run", "α"] + [c[1] for c in COLUMNS]
    print(row(header))
    print("|" + "---|" * len(header))
    nan = float("nan")
    for m in ms:
        print(row([m["run"], "%g" % m.get("alpha", nan)] +
                  [f % (s * m[k]) if np.isfinite(m.get(k, nan)) else "-" for k, _, s, f in COLUMNS]))
    groups = {}
    for m in ms:
        groups.setdefault(m["group"], []).append(m)
    print("\nMean over the seeds (spread = max - min in brackets):\n")
    print(row(["group", "seeds"] + [c[1] for c in COLUMNS]))
    print("|" + "---|" * (len(COLUMNS) + 2))
    for g, members in groups.items():
        cells = [g, str(len(members))]
        for k, _, s, f in COLUMNS:
            v = np.array([m.get(k, nan) for m in members], dtype=float) * s
            v = v[np.isfinite(v)]
            cells.append((f % v.mean() + (" (" + f % (v.max() - v.min()) + ")" if v.size > 1 else "")) if v.size else "-")
        print(row(cells))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(ms, f, indent=1)


if __name__ == "__main__":
    main()
