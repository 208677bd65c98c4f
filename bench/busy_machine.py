#!/usr/bin/env python3
"""1 thread against 2 (and against the adapted count) with other busy processes beside the run.

On a 2-core machine one other busy process makes two OpenMP threads that meet at barriers slower
than one: a thread waits at each barrier for the other, which shares its core with the other
process. This runs one cycle benchmark (default BM_biaxial_cycle; BM_system_step with --filter)
at 1 thread, 2 threads and threads:0 (SystemParams::adapt_threads: the count the system picks
cycle by cycle) with N spinning processes (`yes > /dev/null`, not pinned) beside it, N = 0 and
--busy (default 1), alternating, --rounds times; every repetition's time is kept.

  bench/busy_machine.py [--bench build/bench/mdem_bench] [--busy 1] [--rounds 3] [--reps 3]
                        [--filter '^BM_biaxial_cycle/threads:(1|2|0)/'] [--env NAME=VALUE ...]
                        [--out build/bench-results/busy-DATE.json]

--env adds a variant run with that environment (e.g. OMP_WAIT_POLICY=passive, GOMP_SPINCOUNT=10000:
libgomp reads them when the program starts). Prints per variant, load and thread setting the median
time per cycle with its min-max, and the ratio of 2 threads (and adapted) to 1 thread. Hold the
machine for it (nothing else running); bench/record.py turns --out into a table of
bench/results/history.md. Standard library only.
"""
import argparse
import json
import os
import re
import signal
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
UNIT_S = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def run_bench(bench, flt, reps, env):
    out = subprocess.run([bench, "--benchmark_filter=" + flt, "--benchmark_repetitions=%d" % reps,
                          "--benchmark_format=json"], capture_output=True, text=True, env=env, check=True)
    d = json.loads(out.stdout)
    times = {}
    for b in d["benchmarks"]:
        if b.get("run_type") == "aggregate" or b.get("error_occurred"):
            continue
        m = re.search(r"/threads:(\d+)", b["run_name"])
        times.setdefault(int(m[1]), []).append(b["real_time"] * UNIT_S[b["time_unit"]])
    return times, d.get("context", {})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", default=os.path.join(ROOT, "build", "bench", "mdem_bench"))
    ap.add_argument("--filter", default="^BM_biaxial_cycle/threads:(1|2|0)/")
    ap.add_argument("--busy", type=int, default=1, help="spinning processes beside the run")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--env", action="append", default=[], help="NAME=VALUE: a variant with this environment")
    ap.add_argument("--out", help="JSON file for every repetition")
    a = ap.parse_args()
    # a SIGTERM too ends the spinners (the finally below)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))

    variants = [("default", {})] + [(e, dict([e.split("=", 1)])) for e in a.env]
    results = []  # (variant, busy, threads, seconds)
    context = {}
    for r in range(a.rounds):
        for name, extra in variants:
            for busy in (0, a.busy):
                spinners = [subprocess.Popen(["yes"], stdout=subprocess.DEVNULL) for _ in range(busy)]
                try:
                    env = dict(os.environ, **extra)
                    times, context = run_bench(a.bench, a.filter, a.reps, env)
                finally:
                    for p in spinners:
                        p.kill()
                        p.wait()
                for t, v in times.items():
                    results.extend((name, busy, t, s) for s in v)
                print("round %d %-28s busy %d: %s" % (r + 1, name, busy, "  ".join(
                    "%s %.3f ms" % ("adapted" if t == 0 else "%d thr" % t, 1e3 * statistics.median(v))
                    for t, v in sorted(times.items()))), file=sys.stderr)

    def label(t):
        return "adapted" if t == 0 else "%d thread%s" % (t, "s" if t > 1 else "")

    print("| variant | busy processes | threads | ms per cycle: median (min-max) | / 1 thread |")
    print("|---|---|---|---|---|")
    for name, _ in variants:
        for busy in (0, a.busy):
            med = {}
            for t in sorted({t for (n, b, t, _) in results if n == name and b == busy}, key=lambda t: (t == 0, t)):
                v = [s for (n, b, tt, s) in results if n == name and b == busy and tt == t]
                med[t] = statistics.median(v)
                ratio = med[t] / med[1] if 1 in med else float("nan")
                print("| %s | %d | %s | %.3f (%.3f-%.3f) | %.2f |" % (name, busy, label(t), 1e3 * med[t],
                                                                   1e3 * min(v), 1e3 * max(v), ratio))
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"context": context, "filter": a.filter, "busy": a.busy,
                       "runs": [{"variant": n, "busy": b, "threads": t, "seconds": s} for (n, b, t, s) in results]},
                      f, indent=1)


if __name__ == "__main__":
    main()
