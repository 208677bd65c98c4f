#!/usr/bin/python3
"""The Slurm profile (workflow/profiles/slurm) as far as a machine without Slurm allows: a 2-run
sweep of the 500-disc scene submitted through stand-ins for sbatch, sacct and scancel (each job
script runs here, in the background, as a node would run it), then checks what was submitted:
one sbatch per job (a preparation, two runs, the table, the chart), --cpus-per-task from the
profile's set-threads, the job scripts (each a Snakemake call of one target), the states that
status.py read from sacct, and the sweep's table.

    tests/workflow/test_slurm_profile.py BUILD/app/mdem [--keep DIR]
Exit 77 (skipped) when snakemake is not installed.
"""
import csv
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SBATCH = r"""#!/bin/bash
# stand-in for sbatch --parsable ... JOBSCRIPT: runs JOBSCRIPT in the background, prints its id
fake=%(fake)s
id=$(( $(cat $fake/next 2>/dev/null || echo 1000) + 1 )); echo $id > $fake/next
out=slurm-$id.out
for a in "$@"; do case $a in --output=*) out=${a#--output=};; esac; done
echo "$id $*" >> $fake/sbatch.log
cp "${@: -1}" $fake/jobscripts/$id.sh
( setsid bash "${@: -1}" > "$out" 2>&1; echo $? > $fake/jobs/$id.rc ) &
echo $! > $fake/jobs/$id.pid
echo $id
"""
SACCT = r"""#!/bin/bash
# stand-in for sacct -j ID -X -n -P -o State
fake=%(fake)s
while [ $# -gt 0 ]; do [ "$1" = -j ] && id=$2; shift; done
echo "sacct $id" >> $fake/sacct.log
if [ ! -f $fake/jobs/$id.rc ]; then echo RUNNING
elif [ "$(cat $fake/jobs/$id.rc)" = 0 ]; then echo COMPLETED; else echo FAILED; fi
"""
SCANCEL = r"""#!/bin/bash
fake=%(fake)s
for id in "$@"; do kill -TERM -- -$(cat $fake/jobs/$id.pid) 2>/dev/null; done
"""


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    mdem = os.path.abspath(args[0])
    snakemake = shutil.which("snakemake")
    if snakemake is None:
        print("SKIPPED: snakemake is not installed (apt-get install snakemake; scripts/setup.sh does it)")
        return 77
    tmp = args[2] if args[1:2] == ["--keep"] else tempfile.mkdtemp(prefix="mdem-slurm-")
    fake = os.path.join(tmp, "fake")
    for d in ("bin", "jobs", "jobscripts"):
        os.makedirs(os.path.join(fake, d), exist_ok=True)
    for name, text in (("sbatch", SBATCH), ("sacct", SACCT), ("scancel", SCANCEL)):
        path = os.path.join(fake, "bin", name)
        with open(path, "w") as f:
            f.write(text % {"fake": fake})
        os.chmod(path, 0o755)
    sweep = os.path.join(tmp, "sweep.yaml")
    with open(sweep, "w") as f:
        f.write("name: slurm\nscene: scenes/small_biaxial.toml\nset: {loading.cycles: 4000}\n"
                "grid: {contact.alpha: [0, 5]}\n")
    runs = os.path.join(tmp, "runs")
    env = dict(os.environ, PATH=os.path.join(fake, "bin") + ":" + os.environ["PATH"], OMP_WAIT_POLICY="passive")
    cmd = [snakemake, "--profile", "workflow/profiles/slurm", "sweep", "--config", "sweep=" + sweep,
           "runs=" + runs, "mdem=" + mdem]
    p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    failures = []

    def check(ok, what):
        print(("ok:   " if ok else "FAIL: ") + what, flush=True)
        if not ok:
            failures.append(what)

    def explain():
        print(p.stdout[-3000:] + p.stderr[-3000:])
        print("left for inspection: " + tmp)

    check(p.returncode == 0, "snakemake --profile workflow/profiles/slurm sweep: exit %d" % p.returncode)
    if not os.path.exists(os.path.join(fake, "sbatch.log")):  # nothing submitted: say why, not a traceback
        check(False, "snakemake submitted no job")
        explain()
        return 1
    with open(os.path.join(fake, "sbatch.log")) as f:
        subs = [line.split() for line in f]
    rules = sorted(re.search(r"--job-name=mdem-(\w+)", " ".join(s)).group(1) for s in subs)
    check(rules == ["prepare", "run", "run", "sweep_chart", "sweep_table"],
          "one sbatch per job: %s" % ", ".join(rules))
    for s in subs:
        line = " ".join(s)
        rule = re.search(r"--job-name=mdem-(\w+)", line).group(1)
        cpus = re.search(r"--cpus-per-task=(\d+)", line).group(1)
        check(cpus == ("2" if rule in ("run", "prepare") else "1") and "--mem=2000" in line and "--time=120" in line,
              "%s: sbatch %s" % (rule, " ".join(a for a in s[1:] if a.startswith("--"))))
    scripts = sorted(glob.glob(os.path.join(fake, "jobscripts", "*.sh")))
    texts = [open(x).read() for x in scripts]
    check(len(texts) == 5 and all("-m snakemake" in t and "--allowed-rules" in t for t in texts),
          "each job script runs Snakemake on its one target (%d scripts)" % len(texts))
    with open(os.path.join(fake, "sacct.log")) as f:
        asked = {line.split()[1] for line in f}
    check(asked == {s[0] for s in subs}, "status.py asked sacct of every job (%d)" % len(asked))
    with open(os.path.join(runs, "sweeps", "slurm", "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    check(sorted(r["contact.alpha"] for r in rows) == ["0.0", "5.0"] and all(r["threads"] == "2" for r in rows),
          "summary.csv: both runs, each on the 2 threads of its job")
    logs = glob.glob(os.path.join(runs, "sweeps", "slurm", "*.log.slurm"))
    check(len(logs) == 4, "Slurm's output beside each job's log (%d *.log.slurm)" % len(logs))
    if failures:
        explain()
    else:
        print("the job script of a run:\n" + next(t for t in texts if "run_mdem" in t or "rule run" in t
                                                   or "allowed-rules 'run'" in t))
        if args[1:2] != ["--keep"]:
            shutil.rmtree(tmp)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
