#!/usr/bin/env python3
"""Appends one compact Markdown table of a measurement to bench/results/history.md.

  bench/record.py RESULTS.json [MORE.json ...] --title "what was measured" [--label NAME ...]
                  [--commit SHA] [--machine TEXT] [--filter REGEX] [--history FILE] [--dry-run]

RESULTS.json is one of
  - Google Benchmark JSON (mdem_bench --benchmark_out=X.json --benchmark_out_format=json), with
    repetitions (every repetition, or only the aggregates, --benchmark_report_aggregates_only);
  - bench/lammps_ab.py --out X.json (LAMMPS against mdem, A B A B);
  - bench/busy_machine.py --out X.json (1 against 2 threads with busy processes beside the run).
Several files measured the same day go into one table, a column `run` telling them apart (--label,
one per file in order; default: the file name); files given the same label are pooled (rounds of
one A/B comparison). Each row: the benchmark, the median of its repetitions, the
spread (min-max), the number of repetitions and, where the benchmark reports one, the time per pair
or per disc. Above the table: the date of the measurement, the machine (`lscpu`'s family and model,
the SIMD width the kernels run at; from the file's context where it has them, else this machine's
or --machine), the compiler, and the commit (--commit; default `git describe --always --dirty` of
this tree: record right after measuring).

The raw JSON need not be kept: this table is the record (docs/performance.md quotes it).
Standard library only.
"""
import argparse
import datetime
import json
import os
import re
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
HISTORY = os.path.join(HERE, "results", "history.md")
UNIT_S = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def this_machine():
    """'GenuineIntel family 6 model 167 (Intel(R) Xeon(R) Processor), 2 CPUs, AVX-512' from /proc/cpuinfo."""
    info, cpus = {}, 0
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                k, _, v = line.partition(":")
                k, v = k.strip(), v.strip()
                if k == "processor":
                    cpus += 1
                if k in ("vendor_id", "cpu family", "model", "model name", "flags") and k not in info:
                    info[k] = v
    except OSError:
        return "unknown machine"
    flags = info.get("flags", "").split()
    simd = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE"
    return "%s family %s model %s (%s), %d CPUs, %s" % (info.get("vendor_id", "?"), info.get("cpu family", "?"),
                                                       info.get("model", "?"), info.get("model name", "?"), cpus, simd)


def git_commit():
    try:
        return subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def short_name(name):
    name = re.sub(r"/iterations:\d+", "", name)
    name = re.sub(r"/(real_time|manual_time)$", "", name)
    return name


def fmt_time(seconds):
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if seconds >= scale or unit == "ns":
            v = seconds / scale
            return ("%.3g" % v if v < 100 else "%.0f" % v) + " " + unit
    return str(seconds)


def fmt_spread(lo, hi):
    return "%s–%s" % (fmt_time(lo).split()[0], fmt_time(hi)) if lo != hi else fmt_time(lo)


def rows_google(d, flt):
    """[(name, median s, min s, max s, reps, per-item text)] of a Google Benchmark file."""
    runs, aggs, per = {}, {}, {}
    for b in d["benchmarks"]:
        if b.get("error_occurred"):
            continue
        name = short_name(b.get("run_name", b["name"]))
        if flt and not re.search(flt, name):
            continue
        t = b["real_time"] * UNIT_S[b.get("time_unit", "ns")]
        if b.get("run_type") == "aggregate":
            aggs.setdefault(name, {})[b["aggregate_name"]] = t
            if b["aggregate_name"] == "median":
                per[name] = b  # its counters are the medians
        else:
            runs.setdefault(name, []).append(t)
            per.setdefault(name, b)
    out = []
    for name in dict.fromkeys(list(runs) + list(aggs)):
        v, a = runs.get(name, []), aggs.get(name, {})
        med = a.get("median", statistics.median(v) if v else None)
        if med is None:
            continue
        lo = a.get("min", min(v) if v else med)
        hi = a.get("max", max(v) if v else med)
        reps = len(v) if v else (per[name].get("repetitions") or 1)
        b = per.get(name, {})
        item = ""
        for key, what in (("s/pair", "pair"), ("s/disc", "disc"), ("s/membrane disc", "membrane disc")):
            if key in b:
                item = "%s/%s" % (fmt_time(b[key]), what)
                break
        out.append((name, med, lo, hi, reps, item))
    return out


def rows_lammps(d):
    out = []
    for model, s in d["summary"].items():
        for code in ("lammps", "mdem"):
            x = s[code + "_us"]
            out.append(("%s %s" % ("LAMMPS model" if code == "lammps" else "mdem for model", model),
                        1e-6 * x["median"], 1e-6 * x["min"], 1e-6 * x["max"], d["args"].get("reps", 0),
                        "LAMMPS/mdem %.2f (pairs %.2f–%.2f)" % (s["ratio_of_medians"], s["pair_ratios"]["min"],
                                                                s["pair_ratios"]["max"]) if code == "mdem" else ""))
    return out


def rows_busy(d):
    groups = {}
    for r in d["runs"]:
        groups.setdefault((r["variant"], r["busy"], r["threads"]), []).append(r["seconds"])
    one = {(v, b): statistics.median(s) for (v, b, t), s in groups.items() if t == 1}
    out = []
    for (v, b, t), s in sorted(groups.items(), key=lambda x: (x[0][0], x[0][1], x[0][2] == 0, x[0][2])):
        name = "%s, %d busy, %s" % (d["filter"].strip("^$"), b, "adapted" if t == 0 else "%d thr" % t)
        if v != "default":
            name += ", " + v
        med = statistics.median(s)
        out.append((name, med, min(s), max(s), len(s), "%.2f× 1 thread" % (med / one[(v, b)]) if (v, b) in one else ""))
    return out


def load(paths, flt):
    """The rows of one run: a file, or several pooled (the same benchmarks measured in rounds)."""
    if len(paths) > 1:
        docs = []
        for path in paths:
            with open(path) as f:
                docs.append(json.load(f))
        if not all("benchmarks" in d for d in docs):
            raise SystemExit("only Google Benchmark files can share a label (pooled rounds)")
        merged = dict(docs[0])
        merged["benchmarks"] = [b for d in docs for b in d["benchmarks"] if b.get("run_type") != "aggregate"]
        if merged["benchmarks"]:  # every repetition kept: pooled as they are
            return rows_google(merged, flt), docs[0].get("context", {}).get("date", "")[:10], docs[0].get("context", {})
        # aggregate-only files: the median of the rounds' medians, the least min, the largest max
        pooled = {}
        for d in docs:
            for name, med, lo, hi, reps, item in rows_google(d, flt):
                p = pooled.setdefault(name, [[], lo, hi, 0, item])
                p[0].append(med)
                p[1], p[2], p[3] = min(p[1], lo), max(p[2], hi), p[3] + reps
        rows = [(n, statistics.median(v[0]), v[1], v[2], v[3], v[4]) for n, v in pooled.items()]
        return rows, docs[0].get("context", {}).get("date", "")[:10], docs[0].get("context", {})
    path = paths[0]
    with open(path) as f:
        d = json.load(f)
    if "benchmarks" in d:
        c = d.get("context", {})
        return rows_google(d, flt), c.get("date", "")[:10], c
    if "pairs" in d and "summary" in d:
        return rows_lammps(d), d.get("date", "")[:10], {}
    if "runs" in d and "filter" in d:
        return rows_busy(d), d.get("context", {}).get("date", "")[:10], d.get("context", {})
    raise SystemExit("%s: not a Google Benchmark, lammps_ab.py or busy_machine.py file" % path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--title", required=True)
    ap.add_argument("--label", action="append", default=[], help="one per file: the run column")
    ap.add_argument("--commit", action="append", default=[],
                    help="the commit measured; one per run (label) in order, or one for all")
    ap.add_argument("--machine", default=None)
    ap.add_argument("--filter", default=None, help="only benchmarks whose name matches")
    ap.add_argument("--history", default=HISTORY)
    ap.add_argument("--dry-run", action="store_true", help="print the table, do not append it")
    a = ap.parse_args()
    labels = a.label + [os.path.splitext(os.path.basename(f))[0] for f in a.files[len(a.label):]]
    runs = {}  # label -> files (one label for several files pools them)
    for f, lab in zip(a.files, labels):
        runs.setdefault(lab, []).append(f)
    tables, dates, contexts = [], [], []
    for lab, files in runs.items():
        rows, date, ctx = load(files, a.filter)
        tables.append((lab, rows))
        dates.append(date)
        contexts.append(ctx)
    date = min(x for x in dates if x) if any(dates) else datetime.date.today().isoformat()
    ctx = next((c for c in contexts if c), {})
    machine = a.machine or ctx.get("mdem_cpu") or this_machine()
    simd = ctx.get("mdem_simd_target")
    commits = a.commit or [git_commit()]
    if len(commits) not in (1, len(tables)):
        raise SystemExit("--commit: give one, or one per run (%d)" % len(tables))
    commits = commits * len(tables) if len(commits) == 1 else commits
    lines = ["", "## %s: %s" % (date, a.title), ""]
    lines.append("Machine: %s%s." % (machine, "; the kernels run at %s" % simd if simd else ""))
    multi = len(tables) > 1
    for (lab, _), c, commit, files in zip(tables, contexts, commits, runs.values()):
        lines.append("%sCommit `%s`, %s%s." % ("`%s`: " % lab if multi else "", commit,
                                              c.get("mdem_compiler", "compiler not recorded"),
                                              ", %d files pooled" % len(files) if len(files) > 1 else ""))
        if multi:
            lines[-1] = "- " + lines[-1]
    lines.append("")
    lines.append("| %sbenchmark | median | min–max | reps | per item |" % ("run | " if multi else ""))
    lines.append("|%s---|---|---|---|---|" % ("---|" if multi else ""))
    for lab, rows in tables:
        for name, med, lo, hi, reps, item in rows:
            lines.append("| %s%s | %s | %s | %s | %s |" % (lab + " | " if multi else "", name, fmt_time(med),
                                                         fmt_spread(lo, hi), reps, item))
    text = "\n".join(lines) + "\n"
    if a.dry_run:
        sys.stdout.write(text)
        return
    new = not os.path.exists(a.history)
    with open(a.history, "a") as f:
        if new:
            f.write("# Benchmark history\n\nOne table per measurement, appended by `bench/record.py` (see README.md). "
                    "Times are wall-clock per iteration (a cycle, a pass); medians of the repetitions with their "
                    "spread. Compare rows of one table only: the machines differ and drift.\n")
        f.write(text)
    print("appended %d rows to %s" % (sum(len(r) for _, r in tables), a.history))


if __name__ == "__main__":
    main()
