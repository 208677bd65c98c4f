#!/usr/bin/env python3
"""LAMMPS against mdem on the same packing, interleaved A B A B: the cost of one cycle of each.

A is the LAMMPS peer's timed run (bench/lammps/bench_2d.in, from shared/peers/lammps; its
RESULTS.md says what it measured), B is mdem's BM_system_step with the held frame
(bench/bench_cycle.cpp), both on the 15840-disc periodic packing
($MDEM_PACKING, else bench/data/packing.data):

  A  mpirun --allow-run-as-root --bind-to core -np 2 lmp -in bench/lammps/bench_2d.in
         -var model b2 -var mode static -var nsteps 5000 -var nwarm 1000 -var data PACKING
     per cycle = "Loop time of X on 2 procs for N steps" / N, of the timed run only
  B  mdem_bench --benchmark_filter=^BM_system_step/alpha:5/fast:1/threads:2/frame:1/
         --benchmark_repetitions=R --benchmark_format=json        (MDEM_PACKING=PACKING)
     per cycle = the median real_time of its R repetitions (each 1000 cycles, fixed in
     bench_cycle.cpp), so that one B lasts a few seconds against A's ten or so

Model b2 (rolling, stiff rolling spring: the closest to mdem's law) goes with mdem alpha:5;
a and c (no rolling) with alpha:0; b (rolling, k_roll 700 N/m) with alpha:5.

  bench/lammps_ab.py [--reps 4] [--models b2 [a]] [--quiet 0.15]
                     [--out build/bench-results/lammps-ab-DATE.json]   (then bench/record.py it)
  bench/lammps_ab.py --nsteps 300 --reps 1 --out /tmp/ab.json        # smoke test, ~10 s

Prints, per model, the per-cycle time of each code (median, min, max over the repetitions), the
ratio LAMMPS/mdem of the medians and the spread of the per-pair ratios (min, median, max), and
writes every raw number (loop times, LAMMPS section times, each mdem repetition, the CPU other
processes used during each run) to --out. Standard library only.

Same setup (checked from the LAMMPS log where it can be): the packing file, 15840 discs,
k_n 1e8 N/m, k_s 1e7 N/m, mu 0.49, 5 % of critical damping on the normal and shear dashpots
(Tsuji alpha = 0.1 and x_gt = sqrt(k_t/k_n)), rho 2600 kg/m^3 per metre of disc, I = m r^2/2,
dt 1e-5 s, skin 1e-3 m with a rebuild when a disc moved half of it, 2 cores (model c, the
legacy pair style, has 5 % only for a 5-5 mm pair: its gammas are per unit mass).
Not the same, and immaterial for the cost of a cycle (RESULTS.md, "Using this for mdem"):
- rolling: b2's k_roll 1e7 N/m is k_r = k_roll R_eff^2 = 62.5 N m/rad for a 5-5 mm pair (mdem
  700; matching it would take 1.12e8 N/m), its dashpot 142.9 N s/m ~ 8.9e-4 N m s/rad (mdem
  1e-2), its limit mu_r R_eff F_n with mu_r 0.3 caps spring plus dashpot (mdem: alpha (r_i+r_j)/2
  k_n delta, alpha 5, on the spring), so a few contacts in 1e4 slip in LAMMPS, none in mdem;
- boundaries: LAMMPS is periodic (all discs move, ghost atoms are exchanged); mdem has no
  images and puts the 728 discs within 2 r_max + skin of the edges back in place after every
  step, inside the timed region (36.8k candidate pairs against LAMMPS's 37.3k);
- warm-up: LAMMPS 1000 steps (velocities zeroed), mdem 10 cycles; both start without history.
"""
import argparse
import datetime
import json
import os
import re
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LAMMPS_INPUT = os.path.join(HERE, "lammps", "bench_2d.in")
DEFAULT_PACKING = os.path.join(HERE, "data", "packing.data")  # bench/data/README.md

# LAMMPS model -> mdem rolling coefficient alpha of the matching BM_system_step
MODEL_ALPHA = {"b2": 5, "b": 5, "a": 0, "c": 0}
# mdem's Table 1 (bench/packing.cpp: table1_law, table1_system), checked against the LAMMPS log;
# mdem_bench reports the values it runs in its context ("mdem_table1"), which take precedence
TABLE1 = {"kn": 1.0e8, "ks": 1.0e7, "mu": 0.49, "damping_ratio": 0.05, "density": 2600.0,
          "dt": 1.0e-5, "skin": 1.0e-3}


def cpu_busy():
    """Busy CPU time of the whole machine so far, s (from /proc/stat)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (sum(v[:8]) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def wait_quiet(limit, max_wait=300.0):
    """Waits until the machine's other work is below `limit` cores (run_quiet.py's rule)."""
    t0 = time.time()
    while True:
        b0 = cpu_busy()
        time.sleep(1.0)
        load = cpu_busy() - b0
        if load < limit or time.time() - t0 > max_wait:
            return load
        time.sleep(2.0)


def timed_run(cmd, env=None, cwd=None):
    """Runs cmd; returns (stdout, wall s, cores of other work meanwhile)."""
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    b0, t0 = cpu_busy(), time.time()
    proc = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True)
    wall, b1 = time.time() - t0, cpu_busy()
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    own = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"exit status {proc.returncode}: {' '.join(cmd)}")
    return proc.stdout, wall, max(0.0, (b1 - b0) - own) / max(wall, 1e-9)


LOOP_RE = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
SECTION_RE = re.compile(r"^(Pair|Neigh|Comm|Output|Modify|Other)\s*\|(.*)$")


def parse_lammps_log(text):
    """The timed run's loop time and breakdown, the version and the effective setup."""
    lines = text.splitlines()
    out = {"version": lines[0].strip() if lines else "?"}
    begin = next((k for k, l in enumerate(lines) if l.startswith("TIMED_RUN_BEGIN")), None)
    if begin is None:
        raise SystemExit("LAMMPS log: no TIMED_RUN_BEGIN line")
    sections = {}
    for l in lines[begin:]:
        m = LOOP_RE.match(l)
        if m and "loop_s" not in out:
            out.update(loop_s=float(m[1]), procs=int(m[2]), steps=int(m[3]), atoms=int(m[4]))
            continue
        if "loop_s" in out:
            s = SECTION_RE.match(l)
            if s and s[1] not in sections:
                cols = [c.strip() for c in s[2].split("|")]
                sections[s[1]] = float(cols[1])  # avg time over the ranks, s
            elif l.startswith("Neighbor list builds"):
                out["neighbor_builds"] = int(l.split("=")[1])
                break
    if "loop_s" not in out:
        raise SystemExit("LAMMPS log: no 'Loop time of' line after TIMED_RUN_BEGIN")
    out["sections_s"] = sections
    # the commands as LAMMPS echoed them with every variable substituted
    for key in ("pair_style", "pair_coeff", "timestep", "neighbor", "neigh_modify", "read_data",
                "set"):
        done = [l.strip() for l in lines[:begin] if l.startswith(key + " ") and "${" not in l]
        out.setdefault("setup", {})[key] = done
    state = [l for l in lines if l.startswith("STATE:")]
    out["state"] = state[0] if state else None
    return out


def check_setup(lmp, model, packing, table1):
    """Differences between the LAMMPS run and mdem's Table 1 (empty: none found)."""
    problems = []
    setup = lmp["setup"]
    coeff = setup["pair_coeff"][-1].split() if setup["pair_coeff"] else []

    def after(word, k):
        return float(coeff[coeff.index(word) + k]) if word in coeff else None

    if model == "c":  # pair_style gran/hooke/history kn kt gamma_n gamma_t mu 1
        style = setup["pair_style"][-1].split() if setup["pair_style"] else []
        num = [float(w) for w in style[2:7]] if len(style) >= 7 else [None] * 5
        got = {"kn": num[0], "ks": num[1], "mu": num[4]}
    else:  # pair_coeff * * hooke kn e tangential linear_history kt x_gt mu ...
        got = {"kn": after("hooke", 1), "ks": after("linear_history", 1),
               "mu": after("linear_history", 3)}
    if model != "c":
        # damping tsuji: eta_n = alpha(e) sqrt(m_eff k_n) = 2 zeta sqrt(m_eff k_n), so zeta =
        # alpha(e)/2; eta_t = x_gt eta_n is zeta of critical for k_t when x_gt = sqrt(k_t/k_n)
        e, x_gt = after("hooke", 2), after("linear_history", 2)
        if e is not None and "tsuji" in coeff:
            alpha = sum(c * e ** k for k, c in enumerate(
                (1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218)))
            got["damping_ratio"] = alpha / 2
        else:
            problems.append("damping: not 'damping tsuji' with hooke, cannot check")
        if x_gt is not None and got["kn"] and got["ks"] and \
                abs(x_gt - (got["ks"] / got["kn"]) ** 0.5) > 1e-6:
            problems.append(f"shear damping: x_gt {x_gt}, sqrt(k_t/k_n) "
                            f"{(got['ks'] / got['kn']) ** 0.5:.7f}: not the normal ratio")
    for k, v in got.items():
        tol = 1e-6 if k == "damping_ratio" else 1e-9  # the Tsuji fit is given to 5 digits
        if v is None or abs(v - table1[k]) > tol * table1[k]:
            problems.append(f"{k}: LAMMPS {v}, mdem {table1[k]}")
    ts = setup["timestep"][-1].split() if setup["timestep"] else []
    if not ts or abs(float(ts[1]) - table1["dt"]) > 1e-15:
        problems.append(f"dt: LAMMPS {ts[1:] or '?'}, mdem {table1['dt']}")
    nb = setup["neighbor"][-1].split() if setup["neighbor"] else []
    if not nb or abs(float(nb[1]) - table1["skin"]) > 1e-15:
        problems.append(f"skin: LAMMPS {nb[1:] or '?'}, mdem {table1['skin']}")
    dens = [l.split()[-1] for l in setup["set"] if "density/disc" in l]
    if not dens or float(dens[-1]) != table1["density"]:
        problems.append(f"density: LAMMPS {dens or '?'}, mdem {table1['density']} kg/m^3")
    rd = setup["read_data"][-1].split() if setup["read_data"] else []
    if not rd or os.path.realpath(rd[1]) != os.path.realpath(packing):
        problems.append(f"packing: LAMMPS read {rd[1:] or '?'}, mdem {packing}")
    return problems


def run_lammps(args, model, packing, workdir, tag):
    log = os.path.join(workdir, f"lammps-{model}-{tag}.log")
    cmd = [args.lmp, "-in", LAMMPS_INPUT, "-var", "model", model, "-var", "mode", "static",
           "-var", "nsteps", str(args.nsteps), "-var", "nwarm", str(args.nwarm),
           "-var", "data", packing, "-var", "tag", tag, "-log", log, "-screen", "none"]
    if args.np > 1:
        cmd = args.mpirun.split() + ["--allow-run-as-root", "--bind-to", "core",
                                      "-np", str(args.np)] + cmd
    if args.quiet:
        wait_quiet(args.quiet)
    _, wall, other = timed_run(cmd, cwd=workdir)
    with open(log) as f:
        res = parse_lammps_log(f.read())
    if res["procs"] != args.np or res["steps"] != args.nsteps:
        raise SystemExit(f"LAMMPS ran {res['steps']} steps on {res['procs']} procs, "
                         f"asked {args.nsteps} on {args.np}")
    res.update(per_cycle_us=1e6 * res["loop_s"] / res["steps"], wall_s=wall, other_cpu=other,
               command=cmd, log=log)
    return res


def mdem_name(alpha, threads):
    return f"BM_system_step/alpha:{alpha}/fast:1/threads:{threads}/frame:1"


def run_mdem(args, model, packing):
    name = mdem_name(MODEL_ALPHA[model], args.threads)
    cmd = [args.mdem, f"--benchmark_filter=^{name}/", "--benchmark_format=json",
           f"--benchmark_repetitions={args.mdem_repetitions}"]
    env = dict(os.environ, MDEM_PACKING=packing)
    if args.quiet:
        wait_quiet(args.quiet)
    text, wall, other = timed_run(cmd, env=env)
    data = json.loads(text)
    runs = [b for b in data["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
    if not runs:
        raise SystemExit(f"mdem_bench ran no benchmark matching {name}")
    for b in runs:
        if b.get("error_occurred"):
            raise SystemExit(f"{b['name']}: {b.get('error_message')}")
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    times = [b["real_time"] * scale[b["time_unit"]] for b in runs]
    ctx = data["context"]
    if os.path.realpath(ctx.get("mdem_packing", "")) != os.path.realpath(packing):
        raise SystemExit(f"mdem read {ctx.get('mdem_packing')}, not {packing}")
    last = runs[-1]
    return {"benchmark": runs[0]["name"], "per_cycle_us": statistics.median(times),
            "repetitions_us": times, "iterations": runs[0]["iterations"],
            "discs": int(ctx.get("mdem_discs", 0)),
            "counters": {k: last[k] for k in ("pairs", "touching", "held", "rebuilds/cycle")
                         if k in last},
            "wall_s": wall, "other_cpu": other, "command": cmd,
            "context": {k: v for k, v in ctx.items() if k.startswith("mdem_") or k in
                        ("date", "host_name", "num_cpus", "load_avg", "library_build_type")}}


def spread(v):
    return statistics.median(v), min(v), max(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=4, help="A B pairs per model (default 4)")
    ap.add_argument("--models", nargs="+", default=["b2"], choices=sorted(MODEL_ALPHA),
                    help="LAMMPS models (default b2; add a for the comparison without rolling)")
    ap.add_argument("--nsteps", type=int, default=5000, help="LAMMPS timed steps (5000)")
    ap.add_argument("--nwarm", type=int, default=1000, help="LAMMPS warm-up steps (1000)")
    ap.add_argument("--np", type=int, default=2, help="LAMMPS MPI ranks (2; 1 runs lmp alone)")
    ap.add_argument("--threads", type=int, default=None, help="mdem threads (default --np)")
    ap.add_argument("--mdem-repetitions", type=int, default=5,
                    help="repetitions of the mdem benchmark per B (5; each 1000 cycles)")
    ap.add_argument("--mdem", default=os.path.join(ROOT, "build", "bench", "mdem_bench"))
    ap.add_argument("--lmp", default="lmp")
    ap.add_argument("--mpirun", default="mpirun")
    ap.add_argument("--packing", default=os.environ.get("MDEM_PACKING") or DEFAULT_PACKING)
    ap.add_argument("--out", default=None,
                    help="JSON of all raw numbers (default build/bench-results/lammps-ab-DATE.json; "
                         "bench/record.py turns it into a table of bench/results/history.md)")
    ap.add_argument("--quiet", type=float, default=0.0,
                    help="before each run, wait (up to 300 s) until other work uses less than "
                         "this many cores, e.g. 0.15 (default 0: do not wait)")
    ap.add_argument("--logdir", default=None,
                    help="keep the LAMMPS logs here (default: a scratch folder, removed)")
    args = ap.parse_args()
    args.threads = args.threads or args.np
    date = datetime.date.today().isoformat()
    args.out = args.out or os.path.join(ROOT, "build", "bench-results", f"lammps-ab-{date}.json")
    for path, what in ((args.packing, "packing"), (args.mdem, "mdem_bench"),
                       (LAMMPS_INPUT, "LAMMPS input")):
        if not os.path.exists(path):
            raise SystemExit(f"{what} not found: {path}")
    if not shutil.which(args.lmp):
        raise SystemExit(f"{args.lmp} not found (Debian: apt-get install -y lammps)")

    workdir = args.logdir or tempfile.mkdtemp(prefix="lammps-ab-")
    os.makedirs(os.path.join(workdir, "logs"), exist_ok=True)  # bench_2d.in dumps contacts there
    record = {"date": datetime.datetime.now().isoformat(timespec="seconds"),
              "host": socket.gethostname(), "packing": os.path.realpath(args.packing),
              "lammps_input": LAMMPS_INPUT, "args": vars(args), "pairs": []}
    try:
        for rep in range(args.reps):
            for model in args.models:
                tag = f"r{rep + 1}"
                a = run_lammps(args, model, args.packing, workdir, tag)
                b = run_mdem(args, model, args.packing)
                if a["atoms"] != b["discs"]:
                    raise SystemExit(f"LAMMPS has {a['atoms']} atoms, mdem {b['discs']} discs")
                table1 = dict(TABLE1)
                for item in b["context"].get("mdem_table1", "").split():
                    key, _, value = item.partition("=")
                    table1[key] = float(value)
                a["setup_differences"] = check_setup(a, model, args.packing, table1)
                for p in a["setup_differences"]:
                    print(f"warning: {model}: {p}", file=sys.stderr)
                ratio = a["per_cycle_us"] / b["per_cycle_us"]
                record["pairs"].append({"rep": rep + 1, "model": model, "lammps": a, "mdem": b,
                                        "ratio": ratio})
                noisy = max(a["other_cpu"], b["other_cpu"])
                print(f"rep {rep + 1} {model:>2}: LAMMPS {a['per_cycle_us']:8.1f} us/cycle, "
                      f"mdem {b['per_cycle_us']:7.1f} us/cycle, ratio {ratio:5.2f}"
                      + (f"  (other work {noisy:.2f} cores: disturbed)" if noisy > 0.1 else ""),
                      flush=True)
    finally:
        if not args.logdir:
            shutil.rmtree(workdir, ignore_errors=True)

    print(f"\nper cycle [us], {args.reps} interleaved pairs; LAMMPS {args.nsteps} steps on "
          f"{args.np} ranks, mdem {args.mdem_repetitions} x 1000 cycles on {args.threads} threads")
    print(f"{'':34s} {'median':>9s} {'min':>9s} {'max':>9s}")
    summary = {}
    for model in args.models:
        pairs = [p for p in record["pairs"] if p["model"] == model]
        la = spread([p["lammps"]["per_cycle_us"] for p in pairs])
        md = spread([p["mdem"]["per_cycle_us"] for p in pairs])
        rr = spread([p["ratio"] for p in pairs])
        ratio_of_medians = la[0] / md[0]
        summary[model] = {"lammps_us": dict(zip(("median", "min", "max"), la)),
                          "mdem_us": dict(zip(("median", "min", "max"), md)),
                          "ratio_of_medians": ratio_of_medians,
                          "pair_ratios": dict(zip(("median", "min", "max"), rr)),
                          "mdem_benchmark": pairs[0]["mdem"]["benchmark"]}
        print(f"{'LAMMPS ' + model:34s} {la[0]:9.1f} {la[1]:9.1f} {la[2]:9.1f}")
        label = f"mdem alpha:{MODEL_ALPHA[model]} threads:{args.threads}"
        print(f"{label:34s} {md[0]:9.1f} {md[1]:9.1f} {md[2]:9.1f}")
        print(f"{'ratio LAMMPS/mdem':34s} {ratio_of_medians:9.2f} {rr[1]:9.2f} {rr[2]:9.2f}"
              f"   (ratio of the medians; min, max of the per-pair ratios;"
              f" their median {rr[0]:.2f})")
    record["summary"] = summary
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(record, f, indent=1)
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
