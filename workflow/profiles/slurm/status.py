#!/usr/bin/python3
"""Snakemake's --cluster-status for Slurm: `status.py JOBID` prints running, success or failed.

sacct first (the accounting database, also for ended jobs), then scontrol (a job so new that
sacct has no record of it yet); a job neither knows is still "running" (just submitted), except
that both failing outright is an error Snakemake reports.
"""
import subprocess
import sys

RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED",
           "RESIZING", "SUSPENDED", "STAGE_OUT", "SIGNALING", "RESV_DEL_HOLD", "STOPPED"}


def state(cmd):
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return p.stdout if p.returncode == 0 else None


def main():
    jobid = sys.argv[1]
    out = state(["sacct", "-j", jobid, "-X", "-n", "-P", "-o", "State"])
    if out is not None and out.strip():
        s = out.strip().splitlines()[0].split()[0]  # "CANCELLED by 0" -> CANCELLED
    else:
        sc = state(["scontrol", "show", "job", jobid, "-o"])
        if out is None and sc is None:
            sys.exit("status.py: neither sacct nor scontrol answers for job %s" % jobid)
        s = next((f.split("=", 1)[1] for f in (sc or "").split() if f.startswith("JobState=")), "PENDING")
    print("success" if s == "COMPLETED" else "running" if s in RUNNING else "failed")


if __name__ == "__main__":
    main()
