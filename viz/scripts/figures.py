#!/usr/bin/python3
"""The paper's figures (Iwashita & Oda 1998, Figs. 6-9, 11, 13, 14) for mdem run folders, as PNG.

    /usr/bin/python3 viz/scripts/figures.py RUN [RUN ...] --out DIR
    /usr/bin/python3 viz/scripts/figures.py RUN --self-test

DIR/fig6.png holds every run on one chart (stress ratio sigma11/sigma22 and eps_v against eps11,
labelled by alpha). For each run folder NAME that has been analysed (band.json, bands.csv and the
particle snapshots of the stages), DIR/NAME_figK.png for
  fig7   the tracer discs (the paper's black grid) at the final stage, others light grey;
  fig8   cumulative rotation classes at the final stage: > +10 deg (CCW), < -10 deg (CW);
  fig9   rotation against the signed distance from the band centre line (in d50): the cumulative
         rotation at the final stage (scatter and binned mean) and the binned mean of the rotation
         increment of each stage interval;
  fig11  local volumetric strain increment classes (> +3 % compression, < -3 % dilation) over the
         five stage intervals, drawn at the end of each interval;
  fig13  couple stress m_1'3 (and m_1'3 / (sigma_kk d50), and the non-symmetry) per band per stage;
  fig14  Mohr circles of bands 3 and 8 (solid) and 4 and 5 (dotted) at the final stage, with the
         point of the plane parallel to the band;
and DIR/NAME_numbers.json with the numbers the figures show. Discs are drawn as circles of their
true radius (data units, equal aspect). The band centre line (solid) and the observation band
boundaries (dashed) are drawn on fig7, fig8 and fig11: at the final stage from band.json; at an
earlier stage as the straight lines that best fit the traced-back band membership (the final
signed distance fitted as an affine function of the positions at that stage).

--self-test makes every figure of the run(s) in a temporary folder, checks each PNG is a non-empty
image, and checks the figures' inputs against independent recomputations (distance and band
index from band.json, Mohr radii against the principal stresses, the counts). Exit status 1 on
any failure.
"""
import argparse
import json
import math
import os
import sys
import tempfile

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdem_run import Run  # noqa: E402

GREY = "0.82"         # discs that are in no class
MEMBRANE = "0.55"     # membrane discs
CCW = "#c1272d"       # > +10 deg counter-clockwise
CW = "#2166ac"        # < -10 deg clockwise
COMPRESSION = "#2166ac"
DILATION = "#c1272d"
DPI = 150


# --------------------------------------------------------------------------------------------
# drawing helpers

def draw_discs(ax, x, y, r, colors, zorder=1):
    """Discs as true circles (radius in data units)."""
    kw = dict(widths=2 * r, heights=2 * r, angles=np.zeros_like(r), units="xy",
              offsets=np.column_stack([x, y]), facecolors=colors, edgecolors="none",
              linewidths=0, zorder=zorder)
    try:
        coll = EllipseCollection(offset_transform=ax.transData, **kw)
    except TypeError:  # matplotlib < 3.6
        coll = EllipseCollection(transOffset=ax.transData, **kw)
    ax.add_collection(coll)
    return coll


def specimen_axes(ax, snap, title=None):
    r = snap["radius"]
    x, y = snap.x, snap.y
    pad = 0.01 * (y.max() - y.min())
    ax.set_xlim(float((x - r).min() - pad), float((x + r).max() + pad))
    ax.set_ylim(float((y - r).min() - pad), float((y + r).max() + pad))
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)


def specimen_figsize(snap, height=9.0, ncols=1, extra_w=1.2, extra_h=1.5):
    """A figure size whose specimen panels (ncols of them side by side) fill it at equal aspect."""
    r = snap["radius"]
    aspect = float(((snap.x + r).max() - (snap.x - r).min()) / ((snap.y + r).max() - (snap.y - r).min()))
    panel_h = height - extra_h
    return (ncols * (panel_h * aspect + extra_w) + 0.3, height)


def clip_line(g, c, v, box):
    """The segment of the line {p : g.p + c = v} inside box (xmin, xmax, ymin, ymax), or None."""
    gg = float(g @ g)
    p0 = g * (v - c) / gg
    d = np.array([-g[1], g[0]]) / math.sqrt(gg)
    t0, t1 = -1e9, 1e9
    for k, (lo, hi) in enumerate(((box[0], box[1]), (box[2], box[3]))):
        if abs(d[k]) < 1e-15:
            if p0[k] < lo or p0[k] > hi:
                return None
            continue
        a, b = (lo - p0[k]) / d[k], (hi - p0[k]) / d[k]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    if t0 >= t1:
        return None
    return p0 + t0 * d, p0 + t1 * d


def band_fit(run, snap, final):
    """(g, c, residual): distance_from_band at the final stage (d50) ~ g.p + c over the band discs,
    p their positions in snap. Exact (residual ~ 0) at the final stage."""
    band = final["band"]
    dist = final["distance_from_band"]
    sel = (band > 0) & np.isfinite(dist)
    A = np.column_stack([snap.x[sel], snap.y[sel], np.ones(sel.sum())])
    coef, *_ = np.linalg.lstsq(A, dist[sel], rcond=None)
    resid = float(np.sqrt(np.mean((A @ coef - dist[sel]) ** 2)))
    return coef[:2], float(coef[2]), resid


def specimen_segment(g, c, v, snap, half_width, box):
    """The part of the line {g.p + c = v} (g.p + c in d50) that runs through the specimen: from the
    first to the last inner disc within half_width (d50) of it; the box's chord if there are none."""
    seg = clip_line(g, c, v, box)
    if seg is None:
        return None
    inner = snap.inner
    p = np.column_stack([snap.x[inner], snap.y[inner]])
    near = np.abs(p @ g + c - v) < half_width
    if near.sum() < 2:
        return seg
    d = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
    t = (p[near] - seg[0]) @ d
    return seg[0] + t.min() * d, seg[0] + t.max() * d


def draw_bands(ax, run, snap, final, label=True, boundaries=True, color="k"):
    """Centre line (solid) and observation band boundaries (dashed) on a specimen picture, drawn
    across the specimen (where its inner discs are)."""
    bj = run.band_json
    nb = int(bj.get("bands", 8))
    w = bj["band_width_m"] / bj["d50_m"]  # band width in d50
    g, c, _ = band_fit(run, snap, final)
    r = snap["radius"]
    box = (float((snap.x - r).min()), float((snap.x + r).max()),
           float((snap.y - r).min()), float((snap.y + r).max()))
    half = nb // 2
    for j in range(-half, nb - half + 1):
        if j and not boundaries:
            continue
        seg = specimen_segment(g, c, j * w, snap, 1.0, box)
        if seg is None:
            continue
        (x0, y0), (x1, y1) = seg
        if j == 0:
            ax.plot([x0, x1], [y0, y1], color=color, lw=1.0, zorder=5)
        else:
            ax.plot([x0, x1], [y0, y1], color=color, lw=0.5, ls=(0, (4, 3)), zorder=5)
    if label:
        for k in range(1, nb + 1):
            seg = specimen_segment(g, c, (k - half - 0.5) * w, snap, 1.0, box)
            if seg is None:
                continue
            p = seg[0] if seg[0][0] > seg[1][0] else seg[1]   # the right-hand end
            q = seg[1] if p is seg[0] else seg[0]
            u = (q - p) / np.linalg.norm(q - p)
            t = p + u * 0.03 * (box[3] - box[2])
            ax.text(t[0], t[1], str(k), fontsize=5.5, ha="center", va="center", zorder=6,
                    bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8))


def save(fig, path):
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    try:  # flat-colour pictures: an adaptive 256-colour palette makes the PNG 2-4 times smaller
        from PIL import Image
        with Image.open(path) as im:
            small = im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        small.save(path, optimize=True)
    except (ImportError, AttributeError, OSError):
        pass
    print("figures: wrote", path)


# --------------------------------------------------------------------------------------------
# Fig. 6: all runs on one chart

def fig6(runs, path, labels=None):
    """The stress ratio both ways (the contact average sigma11/sigma22, and the boundary ratio: the
    platens' stress over the membranes' p0) and eps_v against eps11, one colour per run."""
    labels = labels or [r.label for r in runs]
    boundary = any("boundary_ratio" in r.history for r in runs)
    n = 3 if boundary else 2
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(6.5, 3.2 * n + 1.0))
    top, bottom = axes[0], axes[-1]
    for k, (run, lab) in enumerate(zip(runs, labels)):
        h = run.history
        e11 = 100 * h["eps11"]
        colour = "C%d" % k
        top.plot(e11, h["stress_ratio"], color=colour, label=lab)
        if boundary and "boundary_ratio" in h:
            axes[1].plot(e11, h["boundary_ratio"], color=colour, label=lab)
        bottom.plot(e11, 100 * h["epsv"], color=colour, label=lab)
    top.set_ylabel(r"$\sigma_{11}/\sigma_{22}$ (contact average)")
    top.grid(alpha=0.3)
    top.legend()
    if boundary:
        axes[1].set_ylabel(r"$\sigma_{11}^{platen}/p_0$ (boundary)")
        axes[1].grid(alpha=0.3)
    bottom.axhline(0, color="0.6", lw=0.8)
    bottom.set_xlabel(r"axial strain $\varepsilon_{11}$ (%)")
    bottom.set_ylabel(r"volumetric strain $\varepsilon_v$ (%), compression +")
    bottom.grid(alpha=0.3)
    fig.suptitle("Biaxial compression (mdem; cf. Iwashita & Oda 1998, Fig. 6)")
    fig.tight_layout()
    save(fig, path)


# --------------------------------------------------------------------------------------------
# per-run figures

def stage_label(s):
    return r"$\varepsilon_{11}$ = %.1f %%" % (100 * s.eps11)


def fig7(run, final, path, nums):
    tracer = final["tracer"] > 0
    colors = np.where(tracer, "k", GREY).astype(object)
    colors[final["membrane"] > 0] = MEMBRANE
    fig, ax = plt.subplots(figsize=specimen_figsize(final))
    draw_discs(ax, final.x, final.y, final["radius"], list(colors))
    draw_bands(ax, run, final, final, label=False, boundaries=False, color=CCW)
    specimen_axes(ax, final, "%s: tracer discs at %s (cf. Fig. 7)\nred line: detected band centre "
                  "line" % (run.label, stage_label(final)))
    fig.tight_layout()
    save(fig, path)
    nums["fig7"] = {"tracers": int(tracer.sum()), "eps11": final.eps11}


def rotation_classes(final):
    inner = final.inner
    rot = final["rotation_deg"]
    ccw = inner & (rot > 10)
    cw = inner & (rot < -10)
    return inner, ccw, cw


def fig8(run, final, path, nums):
    inner, ccw, cw = rotation_classes(final)
    colors = np.full(len(inner), GREY, dtype=object)
    colors[~inner] = MEMBRANE
    colors[ccw] = CCW
    colors[cw] = CW
    fig, ax = plt.subplots(figsize=specimen_figsize(final, extra_h=1.8))
    draw_discs(ax, final.x, final.y, final["radius"], list(colors))
    draw_bands(ax, run, final, final)
    n = int(inner.sum())
    specimen_axes(ax, final, "%s: rotation since the reference at %s (cf. Fig. 8)\n"
                  "> +10° CCW: %d (%.1f %%), < −10° CW: %d (%.1f %%) of %d discs"
                  % (run.label, stage_label(final), ccw.sum(), 100 * ccw.sum() / n,
                     cw.sum(), 100 * cw.sum() / n, n))
    ax.legend(handles=[Patch(color=CCW, label="> +10° (CCW)"), Patch(color=CW, label="< −10° (CW)"),
                       Patch(color=GREY, label="|rotation| ≤ 10°")],
              loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=3, fontsize=7, frameon=False)
    fig.tight_layout()
    save(fig, path)

    band = final["band"]
    mid = len(run.band_json.get("band_discs", [0] * 8)) // 2
    inside = inner & ((band == mid) | (band == mid + 1))
    outside = inner & ~inside
    big = ccw | cw
    nums["fig8"] = {
        "discs": n, "ccw_gt_10deg": int(ccw.sum()), "cw_lt_minus10deg": int(cw.sum()),
        "bands_inside": [mid, mid + 1], "discs_inside": int(inside.sum()),
        "share_gt_10deg_inside": float(big[inside].mean()) if inside.any() else None,
        "share_gt_10deg_outside": float(big[outside].mean()) if outside.any() else None,
        "share_gt_10deg_in_bands_1_to_8": float(big[inner & (band > 0)].mean()),
        "share_gt_10deg_outside_all_bands": float(big[inner & (band == 0)].mean())
        if (inner & (band == 0)).any() else None,
        "share_of_gt_10deg_discs_inside": float(inside[big].mean()) if big.any() else None,
        "cw_inside": int((cw & inside).sum()), "ccw_inside": int((ccw & inside).sum()),
    }


def binned_mean(x, y, edges):
    idx = np.digitize(x, edges) - 1
    ok = (idx >= 0) & (idx < len(edges) - 1) & np.isfinite(y)
    s = np.bincount(idx[ok], weights=y[ok], minlength=len(edges) - 1)
    n = np.bincount(idx[ok], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        m = s / n
    m[n < 3] = np.nan
    return 0.5 * (edges[1:] + edges[:-1]), m


def fig9(run, stages, path, nums):
    final = stages[-1]
    bj = run.band_json
    w = bj["band_width_m"] / bj["d50_m"]
    nb = int(bj.get("bands", 8))
    inner = final.inner
    d = final["distance_from_band"]
    ok = inner & np.isfinite(d)
    rot = final["rotation"]
    lim = float(min(np.ceil(np.nanmax(np.abs(d[ok]))), max(40.0, 3 * nb / 2 * w)))
    edges = np.arange(-lim, lim + 1e-9, 1.0)
    fig, (a, b) = plt.subplots(2, 1, figsize=(7.0, 7.5), sharex=True)
    for ax in (a, b):
        ax.axvspan(-w, w, color="0.92", zorder=0)
        for j in range(-nb // 2, nb // 2 + 1):
            ax.axvline(j * w, color="0.6" if j else "k", lw=0.5 if j else 0.8, ls="--" if j else "-")
        ax.axhline(0, color="0.5", lw=0.6)
        ax.grid(alpha=0.25)
    a.scatter(d[ok], rot[ok], s=1.5, c="0.35", lw=0, rasterized=True)
    xc, m = binned_mean(d[ok], rot[ok], edges)
    a.plot(xc, m, color=CCW, lw=1.6, label="mean per d50 bin")
    a.set_xlim(-lim, lim)
    q = np.nanpercentile(np.abs(rot[ok]), 99.8)
    a.set_ylim(-1.15 * q, 1.15 * q)
    a.set_ylabel("cumulative rotation (rad), CCW +")
    a.set_title("%s: rotation 0 → %.1f %% against the distance from the band centre line "
                "(cf. Fig. 9)\nshaded: bands %d–%d; dashed: observation band boundaries"
                % (run.label, 100 * final.eps11, nb // 2, nb // 2 + 1), fontsize=9)
    a.legend(fontsize=8, loc="lower left")
    cmap = plt.get_cmap("viridis")
    per_stage = []
    edges2 = np.arange(-lim, lim + 1e-9, 2.0)
    for k in range(1, len(stages)):
        s = stages[k]
        inc = s["rotation_increment"]
        xc, m = binned_mean(d[ok], inc[ok], edges2)
        b.plot(xc, m, color=cmap((k - 1) / max(1, len(stages) - 2)), lw=1.3,
               label="%.1f → %.1f %%" % (100 * stages[k - 1].eps11, 100 * s.eps11))
        mid = ok & (np.abs(d) < w)
        per_stage.append({"from_eps11": stages[k - 1].eps11, "to_eps11": s.eps11,
                          "mean_increment_rad_bands_4_5": float(np.mean(inc[mid])) if mid.any() else None,
                          "mean_increment_rad_outside": float(np.mean(inc[ok & (np.abs(d) > nb / 2 * w)]))})
    b.set_ylabel("rotation increment of the interval (rad),\nmean per 2 d50 bin")
    b.set_xlabel(r"signed distance from the band centre line along $x_1'$ ($d_{50}$)")
    b.legend(fontsize=7, ncol=2, title=r"$\varepsilon_{11}$ interval", title_fontsize=7)
    fig.tight_layout()
    save(fig, path)
    inside = ok & (np.abs(d) < w)
    lower = ok & (d < 0) & (d > -w)
    upper = ok & (d > 0) & (d < w)
    nums["fig9"] = {
        "band_width_d50": w,
        "mean_rotation_rad_bands_4_5": float(rot[inside].mean()) if inside.any() else None,
        "mean_rotation_rad_band_4": float(rot[lower].mean()) if lower.any() else None,
        "mean_rotation_rad_band_5": float(rot[upper].mean()) if upper.any() else None,
        "mean_rotation_rad_outside_bands": float(rot[ok & (np.abs(d) > nb / 2 * w)].mean()),
        "std_rotation_rad_bands_4_5": float(rot[inside].std()) if inside.any() else None,
        "std_rotation_rad_outside_bands": float(rot[ok & (np.abs(d) > nb / 2 * w)].std()),
        "per_stage": per_stage,
    }


def fig11(run, stages, path, nums):
    final = stages[-1]
    n = len(stages) - 1
    fig, axes = plt.subplots(1, n, figsize=specimen_figsize(final, height=7.6, ncols=n, extra_w=0.55,
                                                            extra_h=1.6),
                             squeeze=False, sharex=True, sharey=True)
    out = []
    for k in range(1, len(stages)):
        s, ax = stages[k], axes[0, k - 1]
        dev = s["volumetric_strain_increment"]
        inner = s.inner & np.isfinite(dev)
        comp = inner & (dev > 0.03)
        dil = inner & (dev < -0.03)
        colors = np.full(len(dev), GREY, dtype=object)
        colors[~s.inner] = MEMBRANE
        colors[comp] = COMPRESSION
        colors[dil] = DILATION
        draw_discs(ax, s.x, s.y, s["radius"], list(colors))
        draw_bands(ax, run, s, final, label=(k == len(stages) - 1))
        m = int(inner.sum())
        specimen_axes(ax, s, "(%s) %.1f → %.1f %%\ncompr. %d (%.1f %%), dil. %d (%.1f %%)"
                      % ("abcdefghij"[k - 1], 100 * stages[k - 1].eps11, 100 * s.eps11,
                         comp.sum(), 100 * comp.sum() / m, dil.sum(), 100 * dil.sum() / m))
        if k > 1:
            ax.set_ylabel("")
        band = final["band"]
        nb = int(run.band_json.get("bands", 8))
        inb = inner & ((band == nb // 2) | (band == nb // 2 + 1))
        out.append({"from_eps11": stages[k - 1].eps11, "to_eps11": s.eps11,
                    "compression_gt_3pc": int(comp.sum()), "dilation_lt_3pc": int(dil.sum()),
                    "discs": m,
                    "dilation_share_bands_4_5": float(dil[inb].mean()) if inb.any() else None,
                    "compression_share_bands_4_5": float(comp[inb].mean()) if inb.any() else None,
                    "dilation_share_elsewhere": float(dil[inner & ~inb].mean()),
                    "compression_share_elsewhere": float(comp[inner & ~inb].mean()),
                    "mean_dev_bands_4_5": float(np.mean(dev[inb])) if inb.any() else None,
                    "mean_dev_elsewhere": float(np.mean(dev[inner & ~inb]))})
    fig.legend(handles=[Patch(color=COMPRESSION, label=r"$\Delta\varepsilon_v$ > +3 % (compression)"),
                        Patch(color=DILATION, label=r"$\Delta\varepsilon_v$ < −3 % (dilation)"),
                        Patch(color=GREY, label="|Δεv| ≤ 3 %")],
               loc="upper center", bbox_to_anchor=(0.5, 0.965), ncol=3, fontsize=8, frameon=False)
    fig.suptitle("%s: local volumetric strain increments between stages (cf. Fig. 11); discs at "
                 "the end of each interval" % run.label, fontsize=10, y=0.995)
    # shared axes: the union of every stage's specimen
    lo = np.min([[(s.x - s["radius"]).min(), (s.y - s["radius"]).min()] for s in stages[1:]], axis=0)
    hi = np.max([[(s.x + s["radius"]).max(), (s.y + s["radius"]).max()] for s in stages[1:]], axis=0)
    pad = 0.01 * (hi[1] - lo[1])
    axes[0, 0].set_xlim(lo[0] - pad, hi[0] + pad)
    axes[0, 0].set_ylim(lo[1] - pad, hi[1] + pad)
    fig.tight_layout(rect=(0, 0.03, 1, 0.94), w_pad=0.3)
    save(fig, path)
    nums["fig11"] = out


def fig13(run, stages, path, nums):
    b = run.bands
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 4.2))
    rows = {}
    for k, s in enumerate(stages):
        r = run.band_rows(s.index)
        if len(r["band"]) == 0:
            continue
        col = cmap(k / max(1, len(stages) - 1))
        lab = stage_label(s)
        mean_s = 0.5 * (r["s11b"] + r["s22b"])
        axes[0].plot(r["band"], r["m13b"], "o-", color=col, ms=3.5, label=lab)
        axes[1].plot(r["band"], r["m13_norm"], "o-", color=col, ms=3.5, label=lab)
        axes[2].plot(r["band"], r["asym"] / mean_s, "o-", color=col, ms=3.5, label=lab)
        rows[s.index] = {"eps11": s.eps11, "band": r["band"].astype(int).tolist(),
                         "m13b": r["m13b"].tolist(), "m13_norm": r["m13_norm"].tolist(),
                         "asym_over_mean_stress": (r["asym"] / mean_s).tolist()}
    nb = int(b["band"].max())
    for ax in axes:
        ax.axhline(0, color="0.5", lw=0.6)
        ax.axvspan(nb / 2 - 0.5, nb / 2 + 1.5, color="0.92", zorder=0)
        ax.axvline(nb / 2 + 0.5, color="k", lw=0.6)
        ax.set_xticks(range(1, nb + 1))
        ax.set_xlabel("observation band (4|5: band centre line)")
        ax.grid(alpha=0.25)
    axes[0].set_ylabel(r"$\hat m_{1'3}$ (N/m)")
    axes[0].set_title(r"couple stress $\hat m_{1'3}$ (cf. Fig. 13)", fontsize=9)
    axes[1].set_ylabel(r"$\hat m_{1'3} / (\hat\sigma_{kk}\, d_{50})$")
    axes[1].set_title("normalised couple stress", fontsize=9)
    axes[2].set_ylabel(r"$(\hat\sigma_{1'2'} - \hat\sigma_{2'1'}) / (\hat\sigma_{kk}/2)$")
    axes[2].set_title("non-symmetry of the band stress", fontsize=9)
    axes[0].legend(fontsize=7)
    fig.suptitle("%s: observation bands across the main shear band, every stage" % run.label,
                 fontsize=10)
    fig.tight_layout()
    save(fig, path)
    nums["fig13"] = rows


def mohr(s11, s12, s21, s22, theta):
    """Traction on the plane of normal n = (cos t, sin t) (band axes): normal stress (compression +)
    and shear along n turned +90 deg, for the (possibly non-symmetric) sigma_ji, j = plane normal."""
    c2, s2 = np.cos(2 * theta), np.sin(2 * theta)
    sn = 0.5 * (s11 + s22) + 0.5 * (s11 - s22) * c2 + 0.5 * (s12 + s21) * s2
    tau = -0.5 * (s11 - s22) * s2 + 0.5 * (s12 + s21) * c2 + 0.5 * (s12 - s21)
    return sn, tau


def fig14(run, final, path, nums):
    r = run.band_rows(final.index)
    nb = int(max(r["band"]))
    mid = nb // 2
    chosen = [(3, "-"), (nb, "-"), (mid, ":"), (mid + 1, ":")]
    colors = {3: "#1b7837", nb: "#762a83", mid: "#c1272d", mid + 1: "#2166ac"}
    th = np.linspace(0, np.pi, 721)
    fig, ax = plt.subplots(figsize=(6.4, 6.6))
    out = {}
    kPa = 1e-3
    h = run.history
    i = int(np.argmin(np.abs(h["eps11"] - final.eps11)))
    g1, g2 = h["sigma11"][i], h["sigma22"][i]
    gc, gr = 0.5 * (g1 + g2), 0.5 * abs(g1 - g2)
    ax.plot(kPa * (gc + gr * np.cos(2 * th)), kPa * gr * np.sin(2 * th), color="0.6", lw=0.8,
            label="specimen (history.csv)")
    ax.plot(kPa * (gc + gr * np.cos(2 * th)), -kPa * gr * np.sin(2 * th), color="0.6", lw=0.8)
    for band, ls in chosen:
        k = int(np.flatnonzero(r["band"] == band)[0])
        s11, s12, s21, s22 = (r[c][k] for c in ("s11b", "s12b", "s21b", "s22b"))
        sn, tau = mohr(s11, s12, s21, s22, th)
        centre = 0.5 * (s11 + s22)
        radius = math.hypot(0.5 * (s11 - s22), 0.5 * (s12 + s21))
        phi = math.degrees(math.asin(min(1.0, radius / centre))) if centre > 0 else float("nan")
        ax.plot(kPa * np.r_[sn, sn[:1]], kPa * np.r_[tau, tau[:1]], ls=ls, lw=1.6 if ls == "-" else 2.0,
                color=colors[band],
                label="band %d: centre %.0f kPa, radius %.0f kPa, φ_mob %.1f°, σ1 %.1f° from vertical"
                      % (band, kPa * centre, kPa * radius, phi, r["major_from_vertical"][k] + 0.0))
        ax.plot([kPa * s11], [kPa * s12], "o", ms=6, mfc="white", mec=colors[band], mew=1.5, zorder=5)
        out[str(band)] = {"centre_pa": centre, "radius_pa": radius, "phi_mobilised_deg": phi,
                          "plane_parallel_to_band": {"sigma_n_pa": s11, "tau_pa": s12},
                          "sigma_1_pa": r["sigma_1"][k], "sigma_2_pa": r["sigma_2"][k],
                          "major_from_vertical_deg": r["major_from_vertical"][k],
                          "centre_offset_tau_pa": 0.5 * (s12 - s21)}
    ax.plot([], [], "o", ms=6, mfc="white", mec="k", label="plane parallel to the band: "
            r"$(\hat\sigma_{1'1'}, \hat\sigma_{1'2'})$")
    ax.axhline(0, color="k", lw=0.6)
    right = max(v["centre_pa"] + v["radius_pa"] for v in out.values()) * kPa
    top = max(abs(v["centre_offset_tau_pa"]) + v["radius_pa"] for v in out.values()) * kPa
    ax.set_xlim(0, 1.06 * max(right, kPa * (gc + gr)))
    ax.set_ylim(-1.1 * max(top, kPa * gr), 1.1 * max(top, kPa * gr))
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"normal stress $\sigma_n$ (kPa), compression +")
    ax.set_ylabel(r"shear stress $\tau$ (kPa), along $n$ turned +90°")
    ax.grid(alpha=0.25)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(0, -0.13), ncol=1, frameon=False)
    ax.set_title("%s: Mohr circles of the band stress at %s (cf. Fig. 14)\nsolid: bands 3, %d "
                 "(outside); dotted: bands %d, %d (inside)" % (run.label, stage_label(final), nb, mid,
                                                                mid + 1), fontsize=9)
    fig.tight_layout()
    save(fig, path)
    out["specimen"] = {"centre_pa": gc, "radius_pa": gr}
    nums["fig14"] = out


def run_figures(run, out, prefix):
    """Every per-run figure of one analysed run folder; returns the numbers and the paths."""
    stages = run.stage_snapshots()
    if len(stages) < 2:
        raise RuntimeError("%s: fewer than two stage snapshots" % run.path)
    final = stages[-1]
    nums = {"run": run.name, "alpha": run.alpha, "final_eps11": final.eps11,
            "band": {k: run.band_json.get(k) for k in ("angle_deg", "inclination_deg", "thickness_d50",
                                                       "band_width_m", "d50_m", "centre_m", "contrast")}}
    paths = []

    def p(name):
        paths.append(os.path.join(out, prefix + name + ".png"))
        return paths[-1]

    fig7(run, final, p("fig7"), nums)
    fig8(run, final, p("fig8"), nums)
    fig9(run, stages, p("fig9"), nums)
    fig11(run, stages, p("fig11"), nums)
    fig13(run, stages, p("fig13"), nums)
    fig14(run, final, p("fig14"), nums)
    npath = os.path.join(out, prefix + "numbers.json")
    with open(npath, "w") as f:
        json.dump(nums, f, indent=1)
    print("figures: wrote", npath)
    return nums, paths


def make_all(run_dirs, out, labels=None):
    os.makedirs(out, exist_ok=True)
    runs = [Run(d) for d in run_dirs]
    paths = [os.path.join(out, "fig6.png")]
    fig6(runs, paths[0], labels)
    results = {}
    names = [r.name for r in runs]
    for run in runs:
        if not (run.has("band.json") and run.has("bands.csv") and run.has("particles.pvd")):
            print("figures: %s has no analysis (band.json, bands.csv, particles.pvd): fig6 only"
                  % run.path)
            continue
        prefix = run.name + "_" if names.count(run.name) == 1 else "%s_%d_" % (run.name, names.index(run.name))
        nums, p = run_figures(run, out, prefix)
        results[run.path] = nums
        paths += p
    return results, paths


# --------------------------------------------------------------------------------------------
# self-test

def self_test(run_dirs):
    failures = []

    def check(ok, what):
        print("self-test: %s %s" % ("ok  " if ok else "FAIL", what))
        if not ok:
            failures.append(what)

    with tempfile.TemporaryDirectory(prefix="mdem-figures-") as tmp:
        results, paths = make_all(run_dirs, tmp)
        for p in paths:
            ok = os.path.exists(p) and os.path.getsize(p) > 1000
            if ok:
                img = plt.imread(p)
                ok = img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100 and float(img.std()) > 0.01
            check(ok, "%s is a non-empty image" % os.path.basename(p))
        check(len(paths) == 1 + 6 * len(results), "fig6 + 6 figures per analysed run (%d PNGs)" % len(paths))
    th = np.linspace(0, np.pi, 7)
    s11, s12, s21, s22 = 3.0, 0.7, 0.4, 1.0
    sn, tau = mohr(s11, s12, s21, s22, th)
    for t, a, b_ in zip(th, sn, tau):
        n = np.array([math.cos(t), math.sin(t)])
        m = np.array([-n[1], n[0]])
        S = np.array([[s11, s12], [s21, s22]])  # S[j, i]: plane normal j, force i
        tr = n @ S
        ok = abs(tr @ n - a) < 1e-12 and abs(tr @ m - b_) < 1e-12
        if not ok:
            break
    check(ok, "Mohr traction formula against t_i = n_j sigma_ji")
    for d in run_dirs:
        run = Run(d)
        if not run.has("band.json"):
            continue
        stages = run.stage_snapshots()
        final = stages[-1]
        bj = run.band_json
        n1 = np.array(bj["x1_normal"])
        c = np.array(bj["centre_m"])
        inner = final.inner
        dist = ((final.x - c[0]) * n1[0] + (final.y - c[1]) * n1[1]) / bj["d50_m"]
        got = final["distance_from_band"]
        check(np.allclose(got[inner], dist[inner], atol=1e-6),
              "%s: distance_from_band = (p - centre).x1_normal / d50 from band.json" % run.name)
        w = bj["band_width_m"] / bj["d50_m"]
        nb = int(bj["bands"])
        k = np.floor(dist / w) + nb // 2 + 1
        idx = np.where((k >= 1) & (k <= nb), k, 0)
        check(np.array_equal(idx[inner].astype(int), final["band"][inner].astype(int)),
              "%s: band index from the distance and the band width" % run.name)
        check([int((final["band"] == b).sum()) for b in range(1, nb + 1)] == list(bj["band_discs"]),
              "%s: discs per band = band.json band_discs" % run.name)
        _, _, res = band_fit(run, final, final)
        check(res < 1e-6, "%s: band lines at the final stage fit exactly (rms %.1e d50)" % (run.name, res))
        for s in stages:
            r = run.band_rows(s.index)
            rad = np.hypot(0.5 * (r["s11b"] - r["s22b"]), 0.5 * (r["s12b"] + r["s21b"]))
            ok = np.allclose(rad, 0.5 * (r["sigma_1"] - r["sigma_2"]), rtol=1e-6, atol=1e-6 * r["sigma_1"].max())
            ok &= np.allclose(r["s11b"] + r["s22b"], r["sxx"] + r["syy"], rtol=1e-9)
            check(ok, "%s: Mohr radius and centre in band axes = principal stresses (eps11 %.3f)"
                  % (run.name, s.eps11))
        nums = results.get(run.path, {})
        inner, ccw, cw = rotation_classes(final)
        f8 = nums.get("fig8", {})
        check(f8.get("ccw_gt_10deg") == int((final["rotation"][inner] > math.radians(10)).sum())
              and f8.get("cw_lt_minus10deg") == int((final["rotation"][inner] < -math.radians(10)).sum()),
              "%s: fig8 counts from rotation (rad)" % run.name)
        check(nums.get("fig7", {}).get("tracers", -1) > 0, "%s: tracer discs present" % run.name)
    print("self-test: %s (%d failure%s)" % ("FAILED" if failures else "passed", len(failures),
                                           "" if len(failures) == 1 else "s"))
    return 1 if failures else 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("runs", nargs="+", help="run folders")
    ap.add_argument("--out", "-o", default="figures", help="folder for the PNGs (default ./figures)")
    ap.add_argument("--labels", nargs="*", help="one fig6 label per run (default: alpha)")
    ap.add_argument("--self-test", action="store_true", help="make the figures in a temporary folder "
                    "and check them; exit 1 on a failure")
    a = ap.parse_args(argv)
    if a.labels and len(a.labels) != len(a.runs):
        ap.error("give one label per run")
    if a.self_test:
        return self_test(a.runs)
    make_all(a.runs, a.out, a.labels)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
