#!/usr/bin/python3
"""One run of a study: start it, continue it, or start it afresh, then become `mdem run`.

    run_mdem.py --mdem BIN --out DIR --threads N --log LOG -- SCENE [--set KEY=VALUE]...

What the folder DIR holds decides:
  - DIR/checkpoint.state, and DIR/scene.toml is the effective scene of SCENE and the overrides
    (run.threads aside): the run was interrupted in its compression:
        mdem run --resume DIR --threads N
  - DIR missing or empty:                         mdem run SCENE --set ... --out DIR --threads N
  - anything else (a complete run whose scene changed, a run stopped before its first
    checkpoint, a checkpoint of another scene):   the same with --force (a fresh run)
A complete run with the same scene is never started here: Snakemake sees its summary.json.

The decision goes to LOG (appended, one line), then this process execs mdem with its output
appended to LOG, so a signal to the job (Ctrl-C, SIGTERM from Snakemake or Slurm) reaches mdem
once, as mdem wants it: it writes its checkpoint and exits with 130 / 143. mdem keeps LOG locked
(flock) while it runs: a second job on the same folder (e.g. a new Snakemake while an orphaned
mdem still runs) is refused instead of writing into it at the same time.
"""
import argparse
import fcntl
import os
import sys
import time
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mdemflow import Mdem, StudyError, without_threads  # noqa: E402


def decide(mdem, out, scene, sets):
    """(mode, reason): mode 'resume', 'fresh' or 'force'."""
    if not os.path.isdir(out) or not os.listdir(out):
        return "fresh", "no run in %s yet" % out
    if os.path.exists(os.path.join(out, "checkpoint.state")):
        try:
            with open(os.path.join(out, "scene.toml"), "rb") as f:
                there = without_threads(tomllib.load(f))
        except (OSError, tomllib.TOMLDecodeError) as e:
            return "force", "a checkpoint, but no readable scene.toml (%s)" % e
        wanted = without_threads(mdem.check(scene, sets))
        if there == wanted:
            return "resume", "interrupted in its compression (checkpoint.state)"
        changed = sorted("%s.%s" % (t, k) for t in set(there) | set(wanted)
                         for k in set(there.get(t, {})) | set(wanted.get(t, {}))
                         if there.get(t, {}).get(k) != wanted.get(t, {}).get(k))
        return "force", "the checkpoint is of another scene (changed: %s)" % ", ".join(changed)
    if os.path.exists(os.path.join(out, "final.state")):
        return "force", "a complete run of another scene (or a forced rerun)"
    return "force", "a run that stopped before its first checkpoint"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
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

    os.makedirs(os.path.dirname(os.path.abspath(a.log)), exist_ok=True)
    log = os.open(a.log, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        fcntl.flock(log, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        sys.exit("run_mdem: %s is locked: another mdem is still writing %s (an orphan of a killed "
                 "Snakemake?); let it end, or stop it, then run again" % (a.log, a.out))
    try:
        mode, reason = decide(Mdem(a.mdem), a.out, a.scene, values)
    except StudyError as e:
        sys.exit("run_mdem: %s" % e)
    if mode == "resume":
        cmd = [a.mdem, "run", "--resume", a.out, "--threads", str(a.threads), "--quiet"]
    else:
        cmd = [a.mdem, "run", a.scene] + sets + ["--out", a.out, "--threads", str(a.threads), "--quiet"]
        if mode == "force":
            cmd.append("--force")
    line = "run_mdem: %s: %s: %s\n  %s\n" % (time.strftime("%Y-%m-%d %H:%M:%S"), mode, reason, " ".join(cmd))
    os.write(log, line.encode())
    os.write(2, line.encode())
    # mdem inherits the locked log as its stdout and stderr
    os.set_inheritable(log, True)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.execv(a.mdem, cmd)


if __name__ == "__main__":
    main()
