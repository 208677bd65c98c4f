#!/usr/bin/env python3
"""Log-log plot of the cost of one cycle against the number of discs, from a Google Benchmark
JSON file of BM_system_step_scaled (bench/bench_scaling.cpp).

  bench/plot_scaling.py build/bench-results/scaling-DATE.json [--out scaling-DATE.png] [--family NAME]

One series per thread count: the median time per cycle (the median aggregate if the file was
written with repetitions, else the median of the runs), min-max bars when the file has the min
and max aggregates (bench_common.hpp's spread_statistics) or several runs, a dashed line of
slope 1 through the series' smallest N, and the least-squares slope of log t against log N,
which is also printed with a table of N, time per cycle and ns per disc-cycle. The PNG goes
beside the JSON file unless --out says otherwise. Needs matplotlib (Debian:
apt-get install -y python3-matplotlib; under another python3 the script re-runs itself with
/usr/bin/python3 if that one has it).
"""
import argparse
import json
import math
import os
import re
import statistics
import sys

try:
    import matplotlib
except ImportError:
    if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") and \
            os.path.exists("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    raise SystemExit("matplotlib is missing: apt-get install -y python3-matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UNIT_S = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def points(data, family):
    """{threads: [(N, median s, min s, max s, pairs)]} sorted by N."""
    runs, aggs = {}, {}
    for b in data["benchmarks"]:
        name = b.get("run_name", b["name"])
        if not name.startswith(family + "/") or b.get("error_occurred"):
            continue
        m = re.search(r"/threads:(\d+)", name)
        if not m:
            continue
        t = b["real_time"] * UNIT_S[b.get("time_unit", "ns")]
        key = (int(m[1]), name)
        if b.get("run_type") == "aggregate":
            aggs.setdefault(key, {})[b["aggregate_name"]] = (t, b)
        else:
            runs.setdefault(key, []).append((t, b))
    out = {}
    for key in sorted(set(runs) | set(aggs)):
        threads = key[0]
        agg, rs = aggs.get(key, {}), runs.get(key, [])
        if "median" in agg:
            med, b = agg["median"]
            lo = agg["min"][0] if "min" in agg else (min(t for t, _ in rs) if rs else med)
            hi = agg["max"][0] if "max" in agg else (max(t for t, _ in rs) if rs else med)
        elif rs:
            ts = [t for t, _ in rs]
            med, lo, hi, b = statistics.median(ts), min(ts), max(ts), rs[0][1]
        else:
            continue
        if "discs" not in b:
            raise SystemExit(f"{key[1]}: no 'discs' counter (not a {family} entry?)")
        out.setdefault(threads, []).append((b["discs"], med, lo, hi, b.get("pairs")))
    for v in out.values():
        v.sort()
    return out


def fitted_slope(pts):
    xs = [math.log(p[0]) for p in pts]
    ys = [math.log(p[1]) for p in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("json")
    ap.add_argument("--out", default=None, help="PNG (default: the JSON path with .png)")
    ap.add_argument("--family", default="BM_system_step_scaled")
    args = ap.parse_args()
    with open(args.json) as f:
        data = json.load(f)
    series = points(data, args.family)
    if not series:
        raise SystemExit(f"{args.json}: no {args.family} entries")
    out = args.out or os.path.splitext(args.json)[0] + ".png"

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    print(f"{'threads':>7s} {'N':>9s} {'pairs':>9s} {'ms/cycle':>10s} {'min':>9s} {'max':>9s} "
          f"{'ns/disc-cycle':>14s}")
    for k, (threads, pts) in enumerate(sorted(series.items())):
        colour = f"C{k}"
        n = [p[0] for p in pts]
        med = [p[1] for p in pts]
        err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
        slope = fitted_slope(pts) if len(pts) > 1 else float("nan")
        ax.errorbar(n, med, yerr=err, fmt="o-", color=colour, capsize=3,
                    label=f"{threads} thread{'s' if threads > 1 else ''} (fitted slope {slope:.3f})")
        n0, t0 = pts[0][0], pts[0][1]
        ax.plot([n0, n[-1]], [t0, t0 * n[-1] / n0], "--", color=colour, alpha=0.6, lw=1,
                label=f"slope 1 through N = {n0:.0f} ({threads} thr.)")
        for p in pts:
            pairs = f"{p[4]:9.0f}" if p[4] is not None else f"{'':9s}"
            print(f"{threads:7d} {p[0]:9.0f} {pairs} {1e3 * p[1]:10.3f} {1e3 * p[2]:9.3f} "
                  f"{1e3 * p[3]:9.3f} {1e9 * p[1] / p[0]:14.1f}")
        print(f"{threads:7d} fitted slope of log t against log N: {slope:.3f} "
              f"(1 = linear; {len(pts)} points)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("discs N")
    ax.set_ylabel("wall time per cycle [s]")
    ctx = data.get("context", {})
    ax.set_title(f"{args.family}: one full cycle against N\n"
                 f"{ctx.get('mdem_compiler', '')} {ctx.get('date', '')[:10]}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
