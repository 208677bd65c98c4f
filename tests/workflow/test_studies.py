#!/usr/bin/python3
"""The studies workflow (workflow/Snakefile) end to end, on a small sweep (tests/workflow/sweep_ci.yaml:
2 alpha x 2 seeds of a 2000-disc specimen):

  1. bad sweep configs (unknown key, wrong type, empty list) are refused with exit 2, naming the
     key, and nothing is made; `snakemake paper -n` plans one prepare, three runs, the figures
     and the table;
  2. the sweep is started, stopped with SIGINT on Snakemake's process group (a terminal's
     Ctrl-C) once a run is complete and another is in its compression, then started again with
     the same command: no complete run is redone (same files, one attempt in its log), every
     interrupted run is continued (`mdem run --resume`: "resume:" in its log, resumed_after_cycle
     in summary.json), summary.csv has the four points, the two seeds had one prepare job each
     and every run took its assembly from the cache;
  3. a resumed run's history.csv and final.state are byte-identical to `mdem run` of the same
     scene and overrides run straight through in a folder of its own (its own preparation);
  4. nothing to do when started again; a changed fixed value reruns the four runs and no
     preparation; another seed runs that seed's two points and its preparation only (dry runs);
  5. `snakemake paper` on the 500-disc scene (workflow/config/paper_small.yaml): one preparation,
     the three runs from its assembly, every figure and the table of the three.

    tests/workflow/test_studies.py BUILD/app/mdem      (from anywhere; ctest: workflow.studies)
Exit 77 (ctest: skipped) when snakemake is not installed.
"""
import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SWEEP = os.path.join(ROOT, "tests", "workflow", "sweep_ci.yaml")
failures = []


def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def job_counts(text):
    """Snakemake's "Job stats" table -> {rule: count}."""
    counts = {}
    m = re.search(r"Job stats:\n.*?\n-+.*?\n(.*?)\ntotal", text, re.S)
    for line in (m.group(1).splitlines() if m else []):
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    return counts


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    mdem = os.path.abspath(sys.argv[1])
    snakemake = shutil.which("snakemake")
    if snakemake is None:
        print("SKIPPED: snakemake is not installed (apt-get install snakemake; scripts/setup.sh does it)")
        return 77
    tmp = tempfile.mkdtemp(prefix="mdem-workflow-")
    runs = os.path.join(tmp, "runs")
    config = ["mdem=" + mdem, "runs=" + runs]
    env = dict(os.environ, OMP_WAIT_POLICY="passive")

    def command(args, extra):
        """snakemake ARGS --cores 2 --config (the test's runs folder, cache, mdem) EXTRA"""
        return [snakemake] + list(args) + ["--cores", "2", "--config"] + config + list(extra)

    def smk(*args, config=()):
        p = subprocess.run(command(args, config), cwd=ROOT, env=env, capture_output=True, text=True)
        return p.returncode, p.stdout + p.stderr

    t0 = time.time()
    # 1. refused before anything runs, naming the key
    bad = {
        "unknown key": ("grid: {contact.alpah: [0, 5]}", "contact.alpah"),
        "wrong type": ("grid: {contact.alpha: [0, five]}", "contact.alpha: expected a number"),
        "empty list": ("grid: {contact.alpha: [0]}\nseeds: []", "seeds: empty list"),
    }
    for what, (grid, message) in bad.items():
        path = os.path.join(tmp, "bad.yaml")
        with open(path, "w") as f:
            f.write("name: bad\nscene: scenes/small_biaxial.toml\n%s\n" % grid)
        code, out = smk("sweep", config=["sweep=" + path])
        check(code == 2 and message in out, "%s refused with exit 2 naming it (%r): %s"
              % (what, message, out.strip().splitlines()[-1] if out.strip() else "no output"))
    check(not os.path.exists(runs), "nothing made by the refused configs")
    code, out = smk("paper", "-n")
    want = {"prepare": 1, "run": 3, "paper_figures": 1, "paper_table": 1, "paper": 1}
    check(code == 0 and job_counts(out) == want, "snakemake paper -n plans %s (got %s)" % (want, job_counts(out)))

    # 2. the sweep, stopped by SIGINT in the middle, then resumed with the same command
    sweep = ["sweep=" + SWEEP]
    folder = os.path.join(runs, "sweeps", "ci")
    first_log = os.path.join(tmp, "first.log")
    with open(first_log, "w") as log:
        p = subprocess.Popen(command(["sweep"], sweep), cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True)

    def points():
        return sorted(d for d in (os.listdir(folder) if os.path.isdir(folder) else [])
                      if os.path.isdir(os.path.join(folder, d)))

    def state():
        done = [d for d in points() if os.path.exists(os.path.join(folder, d, "summary.json"))]
        mid = [d for d in points() if d not in done and os.path.exists(os.path.join(folder, d, "checkpoint.state"))]
        return done, mid

    def rows(d):  # history rows so far (200 at the end: 20000 cycles, a row every 100)
        try:
            with open(os.path.join(folder, d, "history.csv")) as f:
                return sum(1 for line in f if line[:1].isdigit())
        except OSError:
            return 0

    # stop once a run is complete and another is early in its compression (a checkpoint, and
    # fewer than half its history rows): Ctrl-C then falls well inside that run
    deadline = time.time() + 600
    while p.poll() is None and time.time() < deadline:
        done, mid = state()
        if done and any(rows(d) < 100 for d in mid):
            os.killpg(p.pid, signal.SIGINT)
            break
        time.sleep(0.02)
    else:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    code = p.wait()
    done, mid = state()
    print("stopped: exit %d after %.1f s; complete: %s; interrupted: %s" % (code, time.time() - t0, done, mid))
    if not check(code != 0 and done and mid, "the sweep was stopped with a complete run and an interrupted one"):
        print(open(first_log).read())
        return 1
    for d in mid:
        with open(os.path.join(folder, d + ".log")) as f:
            check("interrupted by SIGINT" in f.read(), "%s: mdem wrote its checkpoint on SIGINT" % d)
    kept = {}
    files = ("summary.json", "history.csv", "final.state", "log.txt")
    for d in done:
        kept[d] = [os.stat(os.path.join(folder, d, f)).st_mtime_ns for f in files]
    assemblies = os.path.join(runs, "assemblies")
    prepared = [f for f in os.listdir(assemblies) if f.endswith(".done")] if os.path.isdir(assemblies) else []

    code, out = smk("sweep", config=sweep)
    print("resumed: exit %d" % code)
    if not check(code == 0, "the same command completes the sweep"):
        print(out)
        return 1
    counts = job_counts(out)
    check(counts.get("run", 0) >= 4 - len(done) and counts.get("prepare", 0) == 2 - len(prepared),
          "the second start runs the %d unfinished runs (and asks again of a complete run whose end Snakemake had "
          "not noted) and the %d preparations not done (%s)" % (4 - len(done), 2 - len(prepared), counts))
    for d in done:
        same = [os.stat(os.path.join(folder, d, f)).st_mtime_ns for f in files]
        with open(os.path.join(folder, d + ".log")) as f:
            modes = re.findall(r"^run_mdem: [-\d]+ [:\d]+: (\w+):", f.read(), re.M)
        check(same == kept[d] and modes in (["fresh"], ["done"]),
              "%s: complete before, not redone (%s untouched; the job's last attempt: %s)"
              % (d, ", ".join(files), modes[0] if modes else "-"))
    for d in mid:
        with open(os.path.join(folder, d + ".log")) as f:
            text = f.read()
        with open(os.path.join(folder, d, "summary.json")) as f:
            resumed = json.load(f)["resumed_after_cycle"]
        modes = re.findall(r"^run_mdem: [-\d]+ [:\d]+: (\w+):", text, re.M)
        with open(os.path.join(folder, d, "log.txt")) as f:
            whole = f.read()
        check(modes == ["resume"] and "resume: from the checkpoint after compression cycle" in text
              and whole.count("compress: H0 =") == 1 and "resume: from the checkpoint" in whole and 0 < resumed < 20000,
              "%s: continued from its checkpoint (job log: %s; log.txt: one start, then resume: from the checkpoint "
              "after compression cycle %d)" % (d, ", ".join(modes), resumed))
        check(not os.path.exists(os.path.join(folder, d, "checkpoint.state")), "%s: complete, no checkpoint left" % d)
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    grid = sorted((float(r["contact.alpha"]), int(r["specimen.seed"])) for r in rows)
    check(grid == [(0.0, 1), (0.0, 2), (5.0, 1), (5.0, 2)] and all(r["peak_stress_ratio"] for r in rows),
          "summary.csv: the four points with their swept keys and measures (%s)" % grid)
    with open(os.path.join(folder, "peak_stress_ratio_vs_contact.alpha.png"), "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", "the chart is a PNG")
    refs = {}
    for d in points():
        with open(os.path.join(folder, d, "reference.json")) as f:
            r = json.load(f)
        refs.setdefault(r["cache_file"], []).append(d)
        check(r["from_cache"], "%s: reference assembly from the cache (%s)" % (d, r["cache_file"]))
    prepares = [f for f in os.listdir(os.path.join(runs, "assemblies")) if f.endswith(".log")]
    check(len(refs) == 2 and len(prepares) == 2 and all(len(v) == 2 for v in refs.values()),
          "two assemblies (one per seed), one prepare job each, two runs on each")

    # 3. byte-identical to mdem run straight through
    d = mid[0]
    import yaml
    with open(SWEEP) as f:
        cfg = yaml.safe_load(f)
    sets = [a for k, v in cfg["set"].items() for a in ("--set", "%s=%s" % (k, v))]
    sets += [a for kv in d.split(",") for a in ("--set", kv)]
    direct = os.path.join(tmp, "direct")
    subprocess.run([mdem, "run", cfg["scene"]] + sets + ["--out", direct, "--threads", "1", "--quiet"], env=env,
                   check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    for f in ("history.csv", "final.state"):
        with open(os.path.join(folder, d, f), "rb") as a, open(os.path.join(direct, f), "rb") as b:
            check(a.read() == b.read(), "%s: %s byte-identical to mdem run %s %s" % (d, f, cfg["scene"], " ".join(sets)))
    with open(os.path.join(direct, "reference.json")) as f:
        check(not json.load(f)["from_cache"], "the straight run prepared its own assembly")

    # 4. what a change reruns (dry runs)
    code, out = smk("sweep", "-n", config=sweep)
    check(code == 0 and "Nothing to be done" in out, "started again: nothing to be done")
    text = open(SWEEP).read()
    for what, new, want in (("a changed fixed value (loading.cycles)", text.replace("output.checkpoint_every: 1000",
                                                                                     "output.checkpoint_every: 1000\n  loading.cycles: 19000"),
                             {"run": 4, "sweep_table": 1, "sweep_chart": 1, "sweep": 1}),
                            ("another seed", text.replace("seeds: [1, 2]", "seeds: [1, 3]"),
                             {"prepare": 1, "run": 2, "sweep_table": 1, "sweep_chart": 1, "sweep": 1})):
        path = os.path.join(tmp, "changed.yaml")
        with open(path, "w") as f:
            f.write(new)
        code, out = smk("sweep", "-n", config=["sweep=" + path])
        check(code == 0 and job_counts(out) == want, "%s reruns %s (got %s)" % (what, want, job_counts(out)))

    # 5. the paper's rules, on the small scene
    figures = os.path.join(tmp, "figures")
    code, out = smk("paper", "--configfile", os.path.join(ROOT, "workflow", "config", "paper_small.yaml"),
                    config=["figures=" + figures])
    counts = job_counts(out)
    check(code == 0 and counts == {"prepare": 1, "run": 3, "paper_figures": 1, "paper_table": 1, "paper": 1},
          "paper on the small scene: %s (exit %d)" % (counts, code))
    pngs = sorted(f for f in os.listdir(figures) if f.endswith(".png")) if os.path.isdir(figures) else []
    check(len(pngs) == 19 and all(os.path.getsize(os.path.join(figures, f)) > 1000 for f in pngs),
          "19 figures (fig6 and six of each run): %s" % " ".join(pngs))
    with open(os.path.join(runs, "paper_table.md")) as f:
        table = [line.split("|")[1].strip() for line in f if line.startswith("| alpha")]
    check(table == ["alpha0", "alpha1", "alpha5"], "paper_table.md: a row per run (%s)" % table)
    caches = set()
    for name in ("alpha0", "alpha1", "alpha5"):
        with open(os.path.join(runs, name, "reference.json")) as f:
            r = json.load(f)
        caches.add((r["cache_file"], r["from_cache"]))
    check(len(caches) == 1 and caches.pop()[1], "the three runs from one cached assembly")

    print("workflow test: %.1f s, %s" % (time.time() - t0, "FAILED: %d" % len(failures) if failures else "passed"))
    if not failures:
        shutil.rmtree(tmp)
    else:
        print("left for inspection: " + tmp)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
