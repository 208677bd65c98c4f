#!/usr/bin/env bash
# The measurements behind docs/performance.md, one after the other (never two at once: the
# machine has 2 cores). Writes bench/results/*-TAG.json and docs/figures/scaling.png.
#   bench/measure_all.sh [TAG]       TAG default: perf-<short commit>-<date>
# Needs: a Release build in build/ (scripts/setup.sh), the LAMMPS peer's packing
# (bench/data/packing.data, or $MDEM_PACKING), Debian lammps (for the A/B step), a
# cached reference assembly for BM_biaxial_cycle (any earlier `build/app/mdem run`). About 20 min.
set -euo pipefail
cd "$(dirname "$0")/.."
tag=${1:-perf-$(git rev-parse --short HEAD)-$(date +%F)}
out=bench/results
bench=build/bench/mdem_bench
reps=${REPS:-5}
run() {  # run NAME FILTER: one family, repetitions, JSON with every repetition kept
  echo "== $1" >&2
  "$bench" --benchmark_filter="$2" --benchmark_repetitions="$reps" \
    --benchmark_out="$out/$1-$tag.json" --benchmark_out_format=json \
    --benchmark_display_aggregates_only=true | grep -E "_median|_min|_max" || true
}
# every kernel family, 1 and 2 threads (the packing of the LAMMPS peer)
run suite '^BM_(cell_list|candidate_pairs|contact_list_rebuild|pair_forces/|gather_forces|gather_floor|leapfrog|system_step/)'
# the biaxial test itself: walls, membranes, the reference assembly
run biaxial '^BM_(biaxial_cycle|boundaries)'
# the N sweep and its log-log plot
run scaling '^BM_system_step_scaled'
/usr/bin/python3 bench/plot_scaling.py "$out/scaling-$tag.json" --out docs/figures/scaling.png
# LAMMPS against mdem, A B A B
if command -v lmp > /dev/null; then
  /usr/bin/python3 bench/lammps_ab.py --reps 4 --models b2 a --quiet 0.15 --out "$out/lammps-ab-$tag.json"
else
  echo "lammps not installed (apt-get install -y lammps): A/B skipped" >&2
fi
