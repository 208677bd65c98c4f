#!/usr/bin/env python3
"""The paper's findings (spec section 6) measured on run folders, one row per run, as Markdown.

    /usr/bin/python3 viz/scripts/compare_runs.py runs/alpha0 runs/alpha1 runs/alpha5 [--json out.json]

Columns (every number from the run's own files):
  peak        max sigma11/sigma22 (history.csv, the contact average) and eps11 there
  drop        (peak - final ratio) / peak
  residual    mean sigma11/sigma22 over eps11 in [3.3, 5.5] %
  b peak, b drop, b residual
              the same for the boundary ratio (platen stress / p0, history.csv boundary_ratio)
  turn        eps11 where epsv is largest (compression turns to dilation), epsv at the end
  band        inclination (deg from the horizontal) and thickness (d50) of the main band (band.json)
  rot>10      share of inner discs with |rotation| > 10 deg at the final stage, inside bands 4-5
              and outside them
  m13 4|5     couple stress m_1'3 of bands 4 and 5 at the final stage (N/m), and m13/(s_kk d50)
  asym        max over bands 4, 5 of |s12b - s21b| / (s11b + s22b) at the final stage
  dilation    share of inner discs with a volumetric strain increment below -3 % (dilation) in the
              last stage increment, inside bands 4-5 and outside
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdem_run import Run  # noqa: E402


def measures(path):
    run = Run(path)
    h = run.history
    ratio, eps, epsv = h["stress_ratio"], h["eps11"], h["epsv"]
    k = int(np.argmax(ratio))
    resid = ratio[(eps >= 0.033) & (eps <= 0.055 + 1e-9)]
    out = {
        "run": run.name,
        "alpha": run.alpha,
        "peak": float(ratio[k]),
        "eps_peak": float(eps[k]),
        "drop": float((ratio[k] - ratio[-1]) / ratio[k]),
        "residual": float(resid.mean()) if resid.size else float("nan"),
        "eps_turn": float(eps[int(np.argmax(epsv))]),
        "epsv_max": float(epsv.max()),
        "epsv_end": float(epsv[-1]),
    }
    if "boundary_ratio" in h:
        b = h["boundary_ratio"]
        kb = int(np.argmax(b))
        bres = b[(eps >= 0.033) & (eps <= 0.055 + 1e-9)]
        out.update({"b_peak": float(b[kb]), "b_eps_peak": float(eps[kb]),
                    "b_drop": float((b[kb] - b[-1]) / b[kb]),
                    "b_residual": float(bres.mean()) if bres.size else float("nan")})
    if not run.has("band.json"):
        return out
    b = run.band_json
    out["inclination"] = b["inclination_deg"]
    out["angle"] = b["angle_deg"]
    out["thickness_d50"] = b["thickness_d50"]
    final = run.stage_snapshots()[-1]
    inner = final.inner
    band = final["band"].astype(int)
    rot = np.abs(final["rotation_deg"])
    inside = inner & ((band == 4) | (band == 5))
    outside = inner & ~inside
    out["rot10_in"] = float(np.mean(rot[inside] > 10.0))
    out["rot10_out"] = float(np.mean(rot[outside] > 10.0))
    dev = final["volumetric_strain_increment"]
    out["dil3_in"] = float(np.mean(dev[inside] < -0.03))
    out["dil3_out"] = float(np.mean(dev[outside] < -0.03))
    out["cmp3_in"] = float(np.mean(dev[inside] > 0.03))
    out["cmp3_out"] = float(np.mean(dev[outside] > 0.03))
    cols = run.band_rows(final.index)  # {column: ndarray}, ordered by band
    for n in (4, 5):
        i = int(np.flatnonzero(cols["band"] == n)[0])
        out["m13_b%d" % n] = float(cols["m13b"][i])
        out["m13n_b%d" % n] = float(cols["m13_norm"][i])
        out["asym_b%d" % n] = float(abs(cols["s12b"][i] - cols["s21b"][i]) / (cols["s11b"][i] + cols["s22b"][i]))
    out["m13n_max"] = float(np.max(np.abs(cols["m13_norm"])))
    return out


def fmt(v, f):
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f % v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--json", help="also write the numbers to this file")
    a = ap.parse_args()
    ms = [measures(p) for p in a.runs]
    print("| run | α | peak σ11/σ22 | ε11 at peak % | drop % | residual | peak σ11ᵇ/p0 | ε11 at peak % | drop % "
          "| residual | εv turn at ε11 % | εv end % "
          "| band incl. ° | thickness d50 | rot>10° in / out % | dil<−3% in / out % | m̂13 b4, b5 N/m "
          "| m̂13/(σkk d50) b4, b5 | asym b4, b5 % |")
    print("|" + "---|" * 19)
    nan = float("nan")
    for m in ms:
        g = m.get
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s / %s | %s, %s "
              "| %s, %s | %s, %s |" % (
            m["run"], fmt(g("alpha"), "%g"), fmt(g("peak"), "%.3f"), fmt(100 * g("eps_peak"), "%.2f"),
            fmt(100 * g("drop"), "%.1f"), fmt(g("residual"), "%.3f"),
            fmt(g("b_peak", nan), "%.3f"), fmt(100 * g("b_eps_peak", nan), "%.2f"),
            fmt(100 * g("b_drop", nan), "%.1f"), fmt(g("b_residual", nan), "%.3f"),
            fmt(100 * g("eps_turn"), "%.2f"),
            fmt(100 * g("epsv_end"), "%.2f"), fmt(g("inclination"), "%.1f"), fmt(g("thickness_d50"), "%.1f"),
            fmt(100 * g("rot10_in", float("nan")), "%.1f"), fmt(100 * g("rot10_out", float("nan")), "%.1f"),
            fmt(100 * g("dil3_in", float("nan")), "%.1f"), fmt(100 * g("dil3_out", float("nan")), "%.1f"),
            fmt(g("m13_b4"), "%.3g"), fmt(g("m13_b5"), "%.3g"), fmt(g("m13n_b4"), "%.4f"),
            fmt(g("m13n_b5"), "%.4f"), fmt(100 * g("asym_b4", float("nan")), "%.2f"),
            fmt(100 * g("asym_b5", float("nan")), "%.2f")))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(ms, f, indent=1)


if __name__ == "__main__":
    main()
