#!/usr/bin/env bash
# The paper's three biaxial tests (alpha = 0, 1, 5) at full scale from one reference assembly,
# analysed, with every figure written into docs/figures/ (or FIGURES_DIR).
#   scripts/reproduce.sh [RUNS_DIR]        default RUNS_DIR: runs
# The reference assembly is prepared once (about 2 min) and cached in RUNS_DIR/.mdem-cache; the
# three compressions then run one after the other with all cores (or, with PARALLEL=1, side by
# side on one thread each, which is faster on 2 cores because the loops are small for 2 threads).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-runs}
figures=${FIGURES_DIR:-docs/figures}
scripts/setup.sh
# the figures: Debian's matplotlib and numpy (python3-vtk9 comes with libvtk9-dev)
for p in python3-matplotlib python3-numpy python3-vtk9; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    if [ "$(id -u)" -ne 0 ]; then sudo=sudo; else sudo=; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$p" >/dev/null
  fi
done
mkdir -p "$runs" "$figures"
# the reference assembly first (alpha = 5 prepares and caches it; the others reuse it)
build/app/mdem run scenes/biaxial_alpha5.toml --out "$runs/alpha5" --force
if [ "${PARALLEL:-0}" = 1 ]; then
  build/app/mdem run scenes/biaxial_alpha0.toml --out "$runs/alpha0" --force --threads 1 --quiet &
  build/app/mdem run scenes/biaxial_alpha1.toml --out "$runs/alpha1" --force --threads 1 --quiet &
  wait
else
  build/app/mdem run scenes/biaxial_alpha0.toml --out "$runs/alpha0" --force
  build/app/mdem run scenes/biaxial_alpha1.toml --out "$runs/alpha1" --force
fi
/usr/bin/python3 viz/scripts/figures.py "$runs/alpha0" "$runs/alpha1" "$runs/alpha5" --out "$figures"
echo "reproduce: runs in $runs, figures in $figures"
