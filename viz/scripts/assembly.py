#!/usr/bin/env python3
"""What kind of specimen a reference assembly is: one row per run folder, as Markdown.

    /usr/bin/python3 viz/scripts/assembly.py runs/alpha5 runs/seed2 ... [--json out.json]

Every number is read from the run's own files at the start of the compression (history.csv's
first row, particles_0000.vtu, contacts_0000.vtu, summary.json):
  prep cycles, s   preparation_cycles and preparation_seconds of summary.json (0 s when the
                   assembly came from the cache)
  W0 x H0          the specimen's mean width A0/H0 and height (m)
  solid fraction   sum of pi r^2 of the inner discs / A0
  coordination     contacts per inner disc, walls and membranes included (history.csv), and
                   2 x inner-inner touching contacts / inner discs
  rattlers         inner discs with fewer than 2 contacts (share)
  fabric           anisotropy of the contact normals of touching inner-inner contacts:
                   F = <n n>, a = 2 (F1 - F2)/(F1 + F2), and F_yy - F_xx (> 0: more vertical
                   contacts; y is the paper's x1)
  sigma11/p0, sigma22/p0   contact-based stresses of the first history row
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdem_run import Run, read_vtu  # noqa: E402


def stats(path):
    run = Run(path)
    h = run.history
    s = run.summary
    p0 = float(s.get("confining_pressure_pa", 1.32e5))
    snap = run.snapshot(0)
    inner = snap.inner
    r = snap["radius"]
    a0 = float(s["initial_area_m2"])
    h0 = float(s["initial_height_m"])
    points, cells, _ = read_vtu_lines(os.path.join(run.path, "contacts_0000.vtu"))
    n = np.array([0.0, 0.0])
    fxx = fyy = fxy = 0.0
    nc = 0
    if cells is not None:
        pa, pb, boundary, fn = cells
        keep = (boundary == 0) & (fn > 0)
        d = points[pb[keep], :2] - points[pa[keep], :2]
        d /= np.linalg.norm(d, axis=1)[:, None]
        nc = int(keep.sum())
        fxx, fyy, fxy = float(np.mean(d[:, 0] ** 2)), float(np.mean(d[:, 1] ** 2)), float(np.mean(d[:, 0] * d[:, 1]))
    lam = np.linalg.eigvalsh(np.array([[fxx, fxy], [fxy, fyy]]))
    coord = snap["coordination"] if "coordination" in snap else None
    return {
        "run": run.name,
        "seed": run.scene.get("specimen", {}).get("seed") if run.scene else None,
        "prep_cycles": int(s.get("preparation_cycles", 0)),
        "prep_seconds": float(s.get("preparation_seconds", 0.0)) if not s.get("reference_from_cache") else 0.0,
        "width": a0 / h0,
        "height": h0,
        "solid_fraction": float(np.sum(np.pi * r[inner] ** 2) / a0),
        "coordination": float(h["coordination"][0]),
        "coordination_inner": 2.0 * nc / float(inner.sum()),
        "rattlers": float(np.mean(coord[inner] < 2)) if coord is not None else float("nan"),
        "anisotropy": float(2 * (lam[1] - lam[0]) / (lam[1] + lam[0])),
        "fyy_minus_fxx": fyy - fxx,
        "sigma11_p0": float(h["sigma11"][0] / p0),
        "sigma22_p0": float(h["sigma22"][0] / p0),
    }


def read_vtu_lines(path):
    """The points of a contacts VTU and, per line cell, (end a, end b, boundary flag, normal force)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    g = reader.GetOutput()
    points = vtk_to_numpy(g.GetPoints().GetData()).astype(float)
    if g.GetNumberOfCells() == 0:
        return points, None, None
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 2)
    cd = g.GetCellData()
    boundary = vtk_to_numpy(cd.GetArray("boundary")).astype(int)
    fn = vtk_to_numpy(cd.GetArray("normal_force")).astype(float)
    return points, (conn[:, 0], conn[:, 1], boundary, fn), None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--json", help="also write the numbers to this file")
    a = ap.parse_args()
    ms = [stats(p) for p in a.runs]
    print("| run | seed | prep cycles | prep s | W0 × H0 m | solid fraction | coordination (all / inner) | rattlers % "
          "| fabric a | F_yy − F_xx | σ11/p0 | σ22/p0 |")
    print("|" + "---|" * 12)
    for m in ms:
        print("| %s | %s | %d | %.1f | %.4f × %.4f | %.4f | %.3f / %.3f | %.1f | %.4f | %+.4f | %.4f | %.4f |" % (
            m["run"], m["seed"], m["prep_cycles"], m["prep_seconds"], m["width"], m["height"], m["solid_fraction"],
            m["coordination"], m["coordination_inner"], 100 * m["rattlers"], m["anisotropy"], m["fyy_minus_fxx"],
            m["sigma11_p0"], m["sigma22_p0"]))
    if len(ms) > 1:
        keys = ["solid_fraction", "coordination", "coordination_inner", "anisotropy", "sigma11_p0", "sigma22_p0"]
        print("\nspread (max - min): " + ", ".join("%s %.4g" % (k, max(m[k] for m in ms) - min(m[k] for m in ms))
                                                  for k in keys))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(ms, f, indent=1)


if __name__ == "__main__":
    main()
