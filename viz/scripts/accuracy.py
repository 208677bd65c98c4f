#!/usr/bin/env python3
"""Speed against error: variants of a reference run, their cost and their errors, against the
noise floor of the same run with other specimen seeds.

    /usr/bin/python3 viz/scripts/accuracy.py --reference runs/alpha5 \
        --seeds runs/sens/alpha5_seed2 runs/sens/alpha5_seed3 \
        --variant "loading.cycles = 1e5=runs/sens/alpha5_cycles1e5" ... \
        [--markdown table.md] [--png pareto.png]

Errors of a run against the reference (all from history.csv and band.json):
  peak      |peak sigma11/sigma22 - reference| / reference
  eps_peak  |eps11 at the peak - reference| (percentage points)
  residual  |mean ratio over eps11 3.3-5.5 % - reference| / reference
  epsv      |epsv at 5.5 % - reference| (percentage points)
  rms       RMS over eps11 of the ratio curves' difference / reference peak, and of the epsv curves
            (percentage points), both on a common eps11 grid (0.05 % steps)
  band      |band inclination - reference| (deg)
Cost: cycles of a fresh run (the preparation of its reference assembly + the compression) relative
to the reference's. Contended wall times are printed
as measured but are not the cost measure (runs shared the machine).
The noise floor of each error is the largest error of the other seeds against the reference.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdem_run import Run  # noqa: E402

GRID = np.arange(0.0, 0.0550001, 0.0005)


def curves(run):
    h = run.history
    e = h["eps11"]
    return np.interp(GRID, e, h["stress_ratio"]), np.interp(GRID, e, h["epsv"])


def scalars(run):
    h = run.history
    r, e, v = h["stress_ratio"], h["eps11"], h["epsv"]
    k = int(np.argmax(r))
    res = r[(e >= 0.033) & (e <= 0.0550001)]
    b = run.band_json if run.has("band.json") else {}
    return {"peak": r[k], "eps_peak": e[k], "residual": res.mean(), "epsv": v[-1],
            "band": b.get("inclination_deg", float("nan"))}


def errors(run, ref):
    s, t = scalars(run), scalars(ref)
    cr, cv = curves(run)
    tr, tv = curves(ref)
    return {
        "peak": abs(s["peak"] - t["peak"]) / t["peak"],
        "eps_peak": 100 * abs(s["eps_peak"] - t["eps_peak"]),
        "residual": abs(s["residual"] - t["residual"]) / t["residual"],
        "epsv": 100 * abs(s["epsv"] - t["epsv"]),
        "rms_ratio": float(np.sqrt(np.mean((cr - tr) ** 2)) / t["peak"]),
        "rms_epsv": 100 * float(np.sqrt(np.mean((cv - tv) ** 2))),
        "band": abs(s["band"] - t["band"]),
    }


def cost(run, ref):
    s, t = run.summary, ref.summary
    # a fresh run prepares its reference once: count its preparation whether it came from the cache or not
    return (s["preparation_cycles"] + s["cycles"]) / (t["preparation_cycles"] + t["cycles"]), s.get("wall_seconds", float("nan"))


KEYS = ["peak", "eps_peak", "residual", "epsv", "rms_ratio", "rms_epsv", "band"]
HEAD = ["peak ratio", "ε11 at peak (pp)", "residual", "εv at 5.5 % (pp)", "RMS ratio", "RMS εv (pp)", "band (°)"]


def fmt(k, v):
    if k in ("peak", "residual", "rms_ratio"):
        return "%.1f %%" % (100 * v)
    return "%.2f" % v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference", required=True)
    ap.add_argument("--seeds", nargs="*", default=[])
    ap.add_argument("--variant", action="append", default=[], help="LABEL=RUN")
    ap.add_argument("--markdown")
    ap.add_argument("--png")
    a = ap.parse_args()
    ref = Run(a.reference)
    noise = {k: 0.0 for k in KEYS}
    rows = []
    for p in a.seeds:
        r = Run(p)
        e = errors(r, ref)
        for k in KEYS:
            noise[k] = max(noise[k], e[k])
        rows.append(("seed %s (noise)" % r.scene.get("specimen", {}).get("seed", "?"), r, e))
    variants = []
    for v in a.variant:
        label, path = v.rsplit("=", 1)
        r = Run(path)
        e = errors(r, ref)
        variants.append((label, r, e))
    lines = ["| run | cost (cycles, × reference) | wall s (contended) | " + " | ".join(HEAD) + " | within noise |",
             "|" + "---|" * (len(HEAD) + 4)]
    s = scalars(ref)
    c0, w0 = cost(ref, ref)
    lines.append("| reference (%s): peak %.3f at %.2f %%, residual %.3f, εv %.2f %%, band %.1f° | 1.00 | %.0f | %s | |" % (
        ref.name, s["peak"], 100 * s["eps_peak"], s["residual"], 100 * s["epsv"], s["band"], w0,
        " | ".join("0" for _ in KEYS)))
    for label, r, e in rows + variants:
        c, w = cost(r, ref)
        ok = all(e[k] <= noise[k] + 1e-12 for k in KEYS) if noise["peak"] > 0 else False
        lines.append("| %s | %.2f | %.0f | %s | %s |" % (label, c, w, " | ".join(fmt(k, e[k]) for k in KEYS),
                                                          "—" if "noise" in label else ("yes" if ok else "no")))
    lines.append("| noise floor (largest seed error) | | | %s | |" % " | ".join(fmt(k, noise[k]) for k in KEYS))
    text = "\n".join(lines)
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text + "\n")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
        for label, r, e in variants:
            c, _ = cost(r, ref)
            ax[0].scatter(c, 100 * e["rms_ratio"])
            ax[0].annotate(label, (c, 100 * e["rms_ratio"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
            ax[1].scatter(c, 100 * e["peak"])
            ax[1].annotate(label, (c, 100 * e["peak"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        for axis, k, name in ((ax[0], "rms_ratio", "RMS difference of σ11/σ22 curves (% of the peak)"),
                              (ax[1], "peak", "peak σ11/σ22 error (%)")):
            axis.axhline(100 * noise[k], color="grey", ls="--", label="noise floor (3 seeds)")
            axis.scatter([1.0], [0.0], marker="*", s=120, color="k", label="reference")
            axis.set_xlabel("cost: cycles relative to the reference run")
            axis.set_ylabel(name)
            axis.set_xscale("log")
            axis.grid(alpha=0.3)
            axis.legend(fontsize=7)
        fig.suptitle("mdem, α = 5 biaxial test: speed against error")
        fig.tight_layout()
        fig.savefig(a.png, dpi=130)


if __name__ == "__main__":
    main()
