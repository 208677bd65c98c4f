#!/usr/bin/env bash
# The speed-against-error study of docs/accuracy.md, and the sensitivity runs of
# docs/reproduction.md, at full scale (alpha = 5 unless named), into RUNS_DIR/sens:
#   scripts/accuracy_study.sh [RUNS_DIR]      default RUNS_DIR: runs (needs runs/alpha5 and runs/alpha1,
#                                             e.g. from scripts/reproduce.sh)
# Runs JOBS (default 2) at a time on one thread each; every run shares the reference-assembly
# cache RUNS_DIR/.mdem-cache (the seeds and the settings that shape the assembly prepare their own).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-runs}
jobs=${JOBS:-2}
mkdir -p "$runs/sens"
variants=(
  "alpha5_seed2 biaxial_alpha5 specimen.seed=2"
  "alpha5_seed3 biaxial_alpha5 specimen.seed=3"
  "alpha5_cycles1e5 biaxial_alpha5 loading.cycles=100000"
  "alpha5_cycles3e4 biaxial_alpha5 loading.cycles=30000"
  "alpha5_dt1.4e-5 biaxial_alpha5 time.dt=1.4e-5"
  "alpha5_Rstar biaxial_alpha5 contact.rolling_lever=effective_radius"
  "alpha1_Rstar biaxial_alpha1 contact.rolling_lever=effective_radius"
  "alpha5_kr_half biaxial_alpha5 contact.kr=350 contact.eta_r=0.005"
  "alpha5_klink3e7 biaxial_alpha5 membrane.k_link=3e7"
  "alpha5_mass4 biaxial_alpha5 specimen.density=10400 membrane.density=10400 time.dt=2e-5 loading.cycles=150000"
  "alpha5_mass16 biaxial_alpha5 specimen.density=41600 membrane.density=41600 time.dt=4e-5 loading.cycles=75000"
)
for v in "${variants[@]}"; do
  read -r name scene sets <<<"$v"
  args=()
  for s in $sets; do args+=(--set "$s"); done
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 5; done
  echo "study: $name"
  build/app/mdem run "scenes/$scene.toml" --out "$runs/sens/$name" --set "run.cache=\"$runs/.mdem-cache\"" \
    "${args[@]}" --threads 1 --force --quiet > "$runs/sens/$name.log" 2>&1 &
done
wait
/usr/bin/python3 viz/scripts/accuracy.py --reference "$runs/alpha5" \
  --seeds "$runs/sens/alpha5_seed2" "$runs/sens/alpha5_seed3" \
  --variant "loading.cycles 1e5 (--preset fast)=$runs/sens/alpha5_cycles1e5" \
  --variant "loading.cycles 3e4=$runs/sens/alpha5_cycles3e4" \
  --variant "time.dt 1.4e-5 (1.4x, 0.95 of the limit)=$runs/sens/alpha5_dt1.4e-5" \
  --variant "mass x4, dt x2, cycles 1.5e5=$runs/sens/alpha5_mass4" \
  --variant "mass x16, dt x4, cycles 7.5e4=$runs/sens/alpha5_mass16" \
  --png docs/figures/accuracy_pareto.png
/usr/bin/python3 viz/scripts/compare_runs.py "$runs/alpha5" "$runs"/sens/alpha5_* "$runs/alpha1" "$runs/sens/alpha1_Rstar"
