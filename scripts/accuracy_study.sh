#!/usr/bin/env bash
# The speed-against-error study of docs/accuracy.md at full scale (alpha = 5), into RUNS_DIR/sens: the
# workflow's `accuracy` target (workflow/Snakefile; the variants: workflow/config/accuracy.yaml).
#   scripts/accuracy_study.sh [RUNS_DIR]      default RUNS_DIR: runs (makes RUNS_DIR/alpha5,
#                                             as scripts/reproduce.sh does, if missing)
# Runs JOBS (default 2) at a time on one thread each; every run shares the reference-assembly
# cache RUNS_DIR/.mdem-cache (the seeds and the settings that shape the assembly prepare their
# own, one job each). Complete runs are kept; run it again after an interruption.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-runs}
snakemake accuracy --cores "${JOBS:-2}" \
  --config runs="$runs" figures="${FIGURES_DIR:-docs/figures}"
cat "$runs/sens/accuracy.md" "$runs/sens/table.md"
