#!/usr/bin/python3
"""The table and the chart of a sweep (workflow/rules/sweep.smk), from the run folders' own files.

    /usr/bin/python3 viz/scripts/sweep.py table --out summary.csv --keys contact.alpha specimen.seed -- RUN...
    /usr/bin/python3 viz/scripts/sweep.py chart summary.csv --measure peak_stress_ratio \
        --against contact.alpha --keys contact.alpha specimen.seed --out chart.png

table: one row per run folder: `run` (the folder), the swept keys (their values in the run's
effective scene, summary.json's "scene"), then every number, string and flag of summary.json
("band.inclination_deg", "reference.solid_fraction", ...; lists and the scene left out).
chart: MEASURE (a column of the table) against the swept key AGAINST: one line per combination
of the other swept keys but specimen.seed, through the mean of the seeds, each run a dot.
A measure or key that is not a column is refused with the columns there are (exit 2).
"""
import argparse
import csv
import difflib
import json
import os
import sys

SEED = "specimen.seed"


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        name = prefix + k
        if isinstance(v, dict):
            if name != "scene":
                out.update(flatten(v, name + "."))
        elif not isinstance(v, list):
            out[name] = v
    return out


def scene_value(summary, key):
    v = summary.get("scene", {})
    for part in key.split("."):
        if not isinstance(v, dict) or part not in v:
            raise SystemExit("sweep.py: %s is not a key of the run's scene (summary.json \"scene\")" % key)
        v = v[part]
    return json.dumps(v) if isinstance(v, list) else v


def table(a):
    rows = []
    for run in a.runs:
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
        row = {"run": run}
        row.update({k: scene_value(s, k) for k in a.keys})
        row.update(flatten(s))
        rows.append(row)
    columns = ["run"] + list(a.keys)
    for row in rows:
        columns += [c for c in row if c not in columns]
    tmp = a.out + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("true" if v is True else "false" if v is False else v) for k, v in row.items()})
    os.replace(tmp, a.out)
    print("sweep.py: %d runs, %d columns -> %s" % (len(rows), len(columns), a.out))
    return 0


def number(s):
    try:
        return float(s)
    except ValueError:
        return None


def chart(a):
    with open(a.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    columns = list(rows[0]) if rows else []
    for what, col in (("--measure", a.measure), ("--against", a.against)):
        if col not in columns:
            close = difflib.get_close_matches(col, columns, n=3)
            sys.stderr.write("sweep.py: %s %s: not a column of %s%s\n  columns: %s\n" % (
                what, col, a.csv, " (did you mean %s?)" % " or ".join(close) if close else "", " ".join(columns)))
            return 2
    if a.against not in a.keys:
        sys.stderr.write("sweep.py: --against %s: not a swept key (%s)\n" % (a.against, " ".join(a.keys)))
        return 2
    bad = [r["run"] for r in rows if number(r[a.measure]) is None]
    if bad:
        sys.stderr.write("sweep.py: --measure %s: not a number in %s\n" % (a.measure, ", ".join(bad)))
        return 2
    xs = [r[a.against] for r in rows]
    numeric = all(number(x) is not None for x in xs)
    order = sorted(set(xs), key=(lambda x: float(x)) if numeric else (lambda x: x))
    pos = {x: (float(x) if numeric else i) for i, x in enumerate(order)}
    others = [k for k in a.keys if k not in (a.against, SEED)]

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.2))
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in others), []).append(r)
    for g, members in sorted(groups.items()):
        label = ", ".join("%s = %s" % kv for kv in zip(others, g)) or None
        xy = [(pos[r[a.against]], float(r[a.measure])) for r in members]
        dots = ax.scatter([x for x, _ in xy], [y for _, y in xy], s=14, alpha=0.6)
        mx = sorted({x for x, _ in xy})
        my = [sum(y for x2, y in xy if x2 == x) / sum(1 for x2, _ in xy if x2 == x) for x in mx]
        ax.plot(mx, my, "-o", color=dots.get_facecolor()[0][:3], label=label)
    if not numeric:
        ax.set_xticks(range(len(order)), order)
    ax.set_xlabel(a.against)
    ax.set_ylabel(a.measure)
    seeds = len({r.get(SEED) for r in rows}) if SEED in a.keys else 1
    ax.set_title("%s against %s: %d runs%s" % (a.measure, a.against, len(rows),
                                               ", line: mean of %d seeds" % seeds if seeds > 1 else ""),
                 fontsize=9)
    if others:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    tmp = a.out + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, a.out)
    print("sweep.py: %s against %s, %d runs -> %s" % (a.measure, a.against, len(rows), a.out))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("table", help="summary.csv of run folders")
    t.add_argument("--out", required=True)
    t.add_argument("--keys", nargs="*", default=[], help="the swept keys (columns after run)")
    t.add_argument("runs", nargs="+")
    c = sub.add_parser("chart", help="a measure against a swept key")
    c.add_argument("csv")
    c.add_argument("--measure", required=True)
    c.add_argument("--against", required=True)
    c.add_argument("--keys", nargs="+", required=True, help="the swept keys")
    c.add_argument("--out", required=True)
    a = ap.parse_args()
    return table(a) if a.cmd == "table" else chart(a)


if __name__ == "__main__":
    sys.exit(main())
