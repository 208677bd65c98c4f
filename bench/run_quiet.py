#!/usr/bin/env python3
"""Runs the mdem benchmarks one at a time, each only when the machine is quiet, and merges the
results into one Google Benchmark JSON file.

The development machine is shared (2 cores): a compile or a simulation started by someone else
turns a 2-thread OpenMP benchmark into a measurement of the scheduler. So, per benchmark:
wait until the other processes use less than --quiet of a core, run it with repetitions, measure
the CPU time the rest of the machine used meanwhile (from /proc/stat, minus the benchmark's own
rusage; steal time counts as disturbance), and retry up to --tries times if that exceeded
--quiet; the least disturbed run is kept. Each benchmark entry gets "other_cpu" (cores' worth of
other work during its run, 0 = undisturbed) and "tries".

  bench/run_quiet.py BUILD/bench/mdem_bench OUT.json [--filter REGEX] [--repetitions 5]
  bench/run_quiet.py BUILD/bench/mdem_bench OUT.json --redo   # re-run the disturbed entries of OUT
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time


def cpu_busy():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + v[4]  # idle + iowait
    return sum(v[:8]) - idle, os.sysconf("SC_CLK_TCK")


def other_load(seconds=1.0):
    b0, hz = cpu_busy()
    time.sleep(seconds)
    b1, _ = cpu_busy()
    return (b1 - b0) / hz / seconds  # cores busy (this script's own sleep costs nothing)


def wait_quiet(limit, max_wait):
    t0 = time.time()
    while True:
        load = other_load(1.0)
        if load < limit or time.time() - t0 > max_wait:
            return load
        time.sleep(2.0)


def run_one(exe, name, reps, extra):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        out = tmp.name
    cmd = [exe, f"--benchmark_filter=^{re.escape(name)}$", f"--benchmark_repetitions={reps}",
           "--benchmark_report_aggregates_only=true", f"--benchmark_out={out}",
           "--benchmark_out_format=json"] + extra
    b0, hz = cpu_busy()
    t0 = time.time()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.time() - t0
    b1, _ = cpu_busy()
    own = ru.ru_utime + ru.ru_stime
    other = max(0.0, (b1 - b0) / hz - own) / max(wall, 1e-9)
    with open(out) as f:
        data = json.load(f)
    os.unlink(out)
    if status != 0:
        sys.stderr.write(proc.stderr.read().decode())
        raise SystemExit(f"{name}: exit status {status}")
    return data, other, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("out")
    ap.add_argument("--filter", default=".")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--quiet", type=float, default=0.10, help="cores of other work allowed")
    ap.add_argument("--tries", type=int, default=4)
    ap.add_argument("--max-wait", type=float, default=300.0, help="s to wait for quiet")
    ap.add_argument("--redo", action="store_true",
                    help="re-run the entries of OUT disturbed by more than --quiet; keep the better")
    ap.add_argument("--force", action="store_true",
                    help="with --redo: re-run every entry the filter selects and keep the new run")
    args, extra = ap.parse_known_args()
    names = subprocess.run([args.exe, "--benchmark_list_tests=true", f"--benchmark_filter={args.filter}"],
                           capture_output=True, text=True, check=True).stdout.split()
    merged = None
    previous = {}
    if args.redo:
        merged = json.load(open(args.out))
        for b in merged["benchmarks"]:
            previous.setdefault(b["run_name"], b.get("other_cpu", 99.0))
        if not args.force:
            names = [n for n in names if previous.get(n, 99.0) >= args.quiet]
    for name in names:
        best = None
        for attempt in range(1, args.tries + 1):
            pre = wait_quiet(args.quiet, args.max_wait)
            data, other, wall = run_one(args.exe, name, args.repetitions, extra)
            print(f"{name}: try {attempt}, other load before {pre:.2f}, during {other:.2f} cores, "
                  f"{wall:.1f} s", flush=True)
            if best is None or other < best[1]:
                best = (data, other, attempt)
            if other < args.quiet:
                break
        data, other, attempt = best
        for b in data["benchmarks"]:
            b["other_cpu"] = round(other, 3)
            b["tries"] = attempt
        if name in previous:
            if other >= previous[name] and not args.force:
                continue
            old = merged["benchmarks"]
            at = next(k for k, b in enumerate(old) if b["run_name"] == name)
            rest = [b for b in old if b["run_name"] != name]
            merged["benchmarks"] = rest[:at] + data["benchmarks"] + rest[at:]
            with open(args.out, "w") as f:
                json.dump(merged, f, indent=1)
            continue
        if merged is None:
            merged = data
            merged["context"]["mdem_runner"] = ("bench/run_quiet.py: one benchmark at a time, "
                                                f"quiet < {args.quiet} cores, up to {args.tries} tries")
        else:
            merged["benchmarks"].extend(data["benchmarks"])
    with open(args.out, "w") as f:
        json.dump(merged, f, indent=1)


if __name__ == "__main__":
    main()
