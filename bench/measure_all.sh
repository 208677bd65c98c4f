#!/usr/bin/env bash
# The measurements behind docs/performance.md, one after the other (never two at once: the
# machine has 2 cores), recorded as one table in bench/results/history.md (bench/record.py); the
# JSON stays in $OUT (default build/bench-results/TAG), outside the tree. Also docs/figures/scaling.png.
#   bench/measure_all.sh [TAG]       TAG default: <short commit>-<date>
# Needs: a Release build in build/ (scripts/setup.sh), the LAMMPS peer's packing
# (bench/data/packing.data, or $MDEM_PACKING), Debian lammps (for the A/B step), a
# cached reference assembly for BM_biaxial_* (any earlier `build/app/mdem run`). About 25 min.
set -euo pipefail
cd "$(dirname "$0")/.."
tag=${1:-$(git rev-parse --short HEAD)-$(date +%F)}
out=${OUT:-build/bench-results/$tag}
mkdir -p "$out"
bench=build/bench/mdem_bench
reps=${REPS:-5}
files=() labels=()
run() {  # run NAME FILTER: one family, repetitions, JSON with every repetition kept
  echo "== $1" >&2
  "$bench" --benchmark_filter="$2" --benchmark_repetitions="$reps" \
    --benchmark_out="$out/$1.json" --benchmark_out_format=json \
    --benchmark_display_aggregates_only=true | grep -E "_median|_min|_max" || true
  files+=("$out/$1.json") labels+=(--label "$1")
}
# every kernel family, 1 and 2 threads (the packing of the LAMMPS peer)
run suite '^BM_(cell_list|candidate_pairs|contact_list_rebuild|pair_forces/|gather_forces|gather_floor|leapfrog|system_step/)'
# the biaxial test itself: walls, membranes, the reference assembly
run biaxial '^BM_(biaxial_cycle|boundaries)'
# the N sweep and its log-log plot
run scaling '^BM_system_step_scaled'
/usr/bin/python3 bench/plot_scaling.py "$out/scaling.json" --out docs/figures/scaling.png
# 1 against 2 threads with a spinning process beside the run
/usr/bin/python3 bench/busy_machine.py --rounds 3 --out "$out/busy.json" > "$out/busy.md"
files+=("$out/busy.json") labels+=(--label busy)
# LAMMPS against mdem, A B A B
if command -v lmp > /dev/null; then
  /usr/bin/python3 bench/lammps_ab.py --reps 4 --models b2 a --quiet 0.15 --out "$out/lammps-ab.json"
  files+=("$out/lammps-ab.json") labels+=(--label lammps-ab)
else
  echo "lammps not installed (apt-get install -y lammps): A/B skipped" >&2
fi
/usr/bin/python3 bench/record.py "${files[@]}" "${labels[@]}" --title "bench/measure_all.sh $tag"
