#!/usr/bin/env bash
# The paper's three biaxial tests (alpha = 0, 1, 5) at full scale from one reference assembly,
# analysed, with every figure written into docs/figures/ (or FIGURES_DIR): the workflow's
# `paper` target (workflow/Snakefile, README "Studies"), with these folders.
#   scripts/reproduce.sh [RUNS_DIR]        default RUNS_DIR: runs
# The reference assembly is prepared once (about half a minute) and cached in RUNS_DIR/.mdem-cache; the
# three compressions then run side by side, one thread each (THREADS=N for N each), as many at
# a time as there are cores. Complete runs of the same scene are kept (remove a run folder to
# redo it); an interrupted run is continued from its checkpoint: run the script again.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-runs}
figures=${FIGURES_DIR:-docs/figures}
scripts/setup.sh
# the figures: Debian's numpy (python3-vtk9 comes with libvtk9-dev, matplotlib with setup.sh)
for p in python3-numpy python3-vtk9; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    if [ "$(id -u)" -ne 0 ]; then sudo=sudo; else sudo=; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$p" >/dev/null
  fi
done
snakemake paper --cores "$(nproc)" --set-threads run="${THREADS:-1}" \
  --config runs="$runs" figures="$figures"
echo "reproduce: runs in $runs, figures in $figures, the findings in $runs/paper_table.md"
