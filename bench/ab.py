#!/usr/bin/env python3
"""Two (or more) mdem_bench binaries side by side: each benchmark alternately on each, in rounds,
each run only when the machine is otherwise quiet (bench/run_quiet.py's rule).

The VM drifts by up to 40 % within minutes, and other people's jobs come and go: so, per
benchmark and round, A then B (then C ...), each with --reps repetitions, each retried (up to
--tries) while other processes used more than --quiet cores during it; every repetition of the
least disturbed try is kept with its `other_cpu`. The binaries' order rotates from round to round.
Prints, per benchmark, each binary's median with its min-max over all rounds, the ratio of the
medians to the first binary and, in brackets, the median of the per-round ratios (each round's
runs are close in time, so the machine's drift cancels in them); --out PREFIX writes
PREFIX-<label>.json (Google Benchmark JSON, every repetition) for bench/record.py:

  bench/ab.py OLD/mdem_bench NEW/mdem_bench --filter '^BM_biaxial_cycle' [--rounds 3] [--reps 3]
              [--label old --label new] [--out build/bench-results/ab-DATE]
  bench/record.py build/bench-results/ab-DATE-old.json build/bench-results/ab-DATE-new.json \\
              --label old --label new --commit OLD --commit NEW --title "..."

Only benchmarks both binaries have are run. Standard library only.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_quiet import run_one, wait_quiet  # noqa: E402

UNIT_S = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def names(exe, flt):
    return subprocess.run([exe, "--benchmark_list_tests=true", f"--benchmark_filter={flt}"],
                          capture_output=True, text=True, check=True).stdout.split()


def iterations(data):
    return [b for b in data["benchmarks"] if b.get("run_type") != "aggregate"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("exes", nargs="+")
    ap.add_argument("--filter", default=".")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--label", action="append", default=[])
    ap.add_argument("--quiet", type=float, default=0.10, help="cores of other work allowed during a run")
    ap.add_argument("--tries", type=int, default=4)
    ap.add_argument("--max-wait", type=float, default=600.0, help="s to wait for quiet before a run")
    ap.add_argument("--out", help="PREFIX: writes PREFIX-<label>.json")
    a = ap.parse_args()
    labels = a.label + [os.path.basename(os.path.dirname(os.path.abspath(e))) or e for e in a.exes[len(a.label):]]
    common = [n for n in names(a.exes[0], a.filter) if all(n in names(e, a.filter) for e in a.exes[1:])]
    kept = {lab: None for lab in labels}
    times = {}  # (name, label) -> [s]
    per_round = {}  # (name, label, round) -> median s of that round's repetitions
    for r in range(a.rounds):
        for name in common:
            # the order rotates from round to round, so that no binary always runs first
            pairs = list(zip(a.exes, labels))
            for exe, lab in pairs[r % len(pairs):] + pairs[:r % len(pairs)]:
                best = None
                for attempt in range(1, a.tries + 1):
                    wait_quiet(a.quiet, a.max_wait)
                    # keep every repetition: no --benchmark_report_aggregates_only
                    data, other, wall = run_one(exe, name, a.reps, ["--benchmark_report_aggregates_only=false"])
                    if best is None or other < best[1]:
                        best = (data, other)
                    if other < a.quiet:
                        break
                data, other = best
                its = iterations(data)
                failed = [b for b in its if b.get("error_occurred")]
                if failed:
                    sys.exit("ab.py: %s on %s: %s" % (name, exe, failed[0].get("error_message", "failed")))
                for b in its:
                    b["other_cpu"] = round(other, 3)
                    b["ab_round"] = r
                times.setdefault((name, lab), []).extend(b["real_time"] * UNIT_S[b["time_unit"]] for b in its)
                per_round[(name, lab, r)] = statistics.median(b["real_time"] * UNIT_S[b["time_unit"]] for b in its)
                if kept[lab] is None:
                    kept[lab] = data
                    kept[lab]["benchmarks"] = its
                else:
                    kept[lab]["benchmarks"].extend(its)
                print("round %d %-60s %-10s %.4g ms (other %.2f cores)" % (
                    r + 1, name[:60], lab, 1e3 * statistics.median(b["real_time"] * UNIT_S[b["time_unit"]] for b in its),
                    other), file=sys.stderr, flush=True)
    # ratio columns: the ratio of the medians, and in brackets the median of the rounds' own
    # ratios (each round's binaries ran minutes apart at most: the machine's drift cancels)
    print("| benchmark | " + " | ".join(labels) + " | " + " | ".join("%s/%s" % (l, labels[0]) for l in labels[1:]) + " |")
    print("|---|" + "---|" * (2 * len(labels) - 1))
    for name in common:
        meds = [statistics.median(times[(name, l)]) for l in labels]
        cells = ["%.4g ms (%.4g–%.4g)" % (1e3 * m, 1e3 * min(times[(name, l)]), 1e3 * max(times[(name, l)]))
                 for m, l in zip(meds, labels)]
        paired = [statistics.median(per_round[(name, l, r)] / per_round[(name, labels[0], r)] for r in range(a.rounds))
                  for l in labels[1:]]
        print("| %s | %s | %s |" % (name, " | ".join(cells),
                                    " | ".join("%.3f (%.3f)" % (m / meds[0], q) for m, q in zip(meds[1:], paired))))
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        for lab, data in kept.items():
            with open("%s-%s.json" % (a.out, lab), "w") as f:
                json.dump(data, f, indent=1)


if __name__ == "__main__":
    main()
