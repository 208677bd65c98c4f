#!/usr/bin/python3
"""One run (or, with --prepare, one preparation) of a study: start it, continue it, start it
afresh, or see it is complete; then become `mdem run` (`mdem prepare`).

    run_mdem.py [--prepare] --mdem BIN --out DIR --threads N --log LOG -- SCENE [--set KEY=VALUE]...

What the folder DIR holds decides (the scene compared is the effective scene of SCENE and the
overrides, `mdem check`, run.threads aside: results do not depend on it):
  - DIR/summary.json and the same scene in DIR/scene.toml ([run] aside: threads, kernel and
    cache do not change the results): the run is complete (mdem writes summary.json last);
    nothing is run. Snakemake asks again when it was stopped before it noted the job's end
    (RUN.done), or of a run made before the workflow (scripts/reproduce.sh, mdem run).
  - DIR/checkpoint.state and the same scene: the run was interrupted (in its preparation or its
    compression):
        mdem run --resume DIR --threads N      (mdem prepare --resume DIR --threads N)
  - DIR missing or empty:                         mdem run SCENE --set ... --out DIR --threads N
  - anything else (a run of another scene, a run stopped before its first checkpoint):
                                                  the same with --force (a fresh run)

The decision goes to LOG ("run_mdem: TIME: MODE: why" and the command; Snakemake starts the
job's log anew for each attempt, mdem's own DIR/log.txt keeps the whole run, a resume appends
to it), then this process execs mdem with its output appended to LOG, so a signal to the job
(Ctrl-C, SIGTERM from Snakemake or Slurm) reaches mdem once, as mdem wants it: it writes its
checkpoint and exits with 130 / 143. mdem keeps .NAME.lock beside DIR locked (flock) while it
runs: a second job on the same folder (a new Snakemake while an orphaned mdem still runs) is
refused instead of writing into it at the same time.
"""
import argparse
import fcntl
import os
import sys
import time
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdemflow import Mdem, StudyError, without_threads  # noqa: E402


def changed_keys(there, wanted):
    return sorted("%s.%s" % (t, k) for t in set(there) | set(wanted)
                  for k in set(there.get(t, {})) | set(wanted.get(t, {}))
                  if there.get(t, {}).get(k) != wanted.get(t, {}).get(k))


def decide(mdem, out, scene, sets):
    """(mode, why): mode 'done', 'resume', 'fresh' or 'force'."""
    if not os.path.isdir(out) or not os.listdir(out):
        return "fresh", "no run in %s yet" % out
    try:
        with open(os.path.join(out, "scene.toml"), "rb") as f:
            there = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        return "force", "no readable scene.toml there (%s)" % e
    wanted = mdem.check(scene, sets)
    checkpoint = os.path.join(out, "checkpoint.state")
    if os.path.exists(os.path.join(out, "summary.json")):
        # complete: the [run] table (threads, kernel, cache) does not change a run's results, so a
        # run made before (scripts/reproduce.sh, mdem run) with the same scene is taken as it is
        changed = changed_keys(*(dict(s, run={}) for s in (there, wanted)))
        if changed:
            return "force", "a complete run of another scene (changed: %s)" % ", ".join(changed)
        if os.path.exists(checkpoint):  # stopped between summary.json and the checkpoint's removal
            os.remove(checkpoint)
            return "done", "complete (summary.json); removed the checkpoint it had no time to remove"
        return "done", "complete (summary.json): nothing to run"
    # mdem run --resume refuses any change but run.threads
    changed = changed_keys(without_threads(there), without_threads(wanted))
    if changed:
        return "force", "the run there is of another scene (changed: %s)" % ", ".join(changed)
    if os.path.exists(checkpoint):
        return "resume", "interrupted (checkpoint.state)"
    return "force", "a run that stopped before its first checkpoint"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--prepare", action="store_true", help="a preparation (mdem prepare) instead of a run")
    ap.add_argument("--mdem", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", type=int, required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("scene")
    ap.add_argument("sets", nargs=argparse.REMAINDER, help="--set KEY=VALUE ...")
    a = ap.parse_args()
    sets = a.sets[1:] if a.sets[:1] == ["--"] else a.sets
    if len(sets) % 2 or any(s != "--set" for s in sets[::2]):
        ap.error("after the scene: only --set KEY=VALUE pairs")
    values = sets[1::2]

    out = os.path.abspath(a.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    lock_path = os.path.join(os.path.dirname(out), "." + os.path.basename(out) + ".lock")
    lock = os.open(lock_path, os.O_WRONLY | os.O_CREAT, 0o644)
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        sys.exit("run_mdem: %s is locked: another mdem is still writing %s (an orphan of a killed "
                 "Snakemake?); let it end, or stop it, then run again" % (lock_path, a.out))
    os.makedirs(os.path.dirname(os.path.abspath(a.log)), exist_ok=True)
    log = os.open(a.log, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        mode, why = decide(Mdem(a.mdem), a.out, a.scene, values)
    except StudyError as e:
        sys.exit("run_mdem: %s" % e)
    command = "prepare" if a.prepare else "run"
    if mode == "done":
        cmd = []
    elif mode == "resume":
        cmd = [a.mdem, command, "--resume", a.out, "--threads", str(a.threads), "--quiet"]
    else:
        cmd = [a.mdem, command, a.scene] + sets + ["--out", a.out, "--threads", str(a.threads), "--quiet"]
        if mode == "force":
            cmd.append("--force")
    line = "run_mdem: %s: %s: %s\n" % (time.strftime("%Y-%m-%d %H:%M:%S"), mode, why)
    if cmd:
        line += "  " + " ".join(cmd) + "\n"
    os.write(log, line.encode())
    os.write(2, line.encode())
    if not cmd:
        return
    # mdem inherits the lock, and the log as its stdout and stderr
    os.set_inheritable(lock, True)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.execv(a.mdem, cmd)


if __name__ == "__main__":
    main()
