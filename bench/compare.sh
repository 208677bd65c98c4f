#!/bin/bash
# Compare two Google Benchmark JSON files (e.g. build/bench-results/*.json) with Google Benchmark's own
# compare.py (Debian libbenchmark-tools: /usr/share/benchmark/compare.py).
#
#   bench/compare.sh OLD.json NEW.json             # the medians only, for the common names
#   bench/compare.sh OLD.json NEW.json --all       # every row compare.py prints (mean, median,
#                                                  # stddev, cv, min, max, the U test)
#   bench/compare.sh OLD.json NEW.json 'BM_system_step/'   # rows matching an extended regex
#
# compare.py pairs the benchmarks by name (names only in one file are left out) and prints, per
# benchmark, (new - old)/old of the time and CPU time and both values; -0.30 = 30 % faster. With
# the repetitions themselves in both files (written without --benchmark_report_aggregates_only;
# --benchmark_display_aggregates_only=true keeps them in the file but off the screen) it also
# prints a Mann-Whitney U test per benchmark; files written with the aggregates only are compared
# aggregate against aggregate. Compare files from the same machine and build type; the machine is
# noisy (results/README.md, "Machines").
# compare.py needs numpy and scipy: Debian's /usr/bin/python3 has them (python3-scipy), the
# pyenv python3 on the PATH does not. $PYTHON and $GBENCH_COMPARE override the choices.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
old=$1 new=$2
shift 2
all=0 pattern=''
for a in "$@"; do
  if [[ $a == --all ]]; then all=1; else pattern=$a; fi
done

compare=${GBENCH_COMPARE:-/usr/share/benchmark/compare.py}
if [[ ! -f $compare ]]; then
  compare=$(dpkg -L libbenchmark-tools 2>/dev/null | grep '/compare\.py$' | head -n 1 || true)
fi
[[ -n $compare && -f $compare ]] || { echo "compare.py not found: apt-get install -y libbenchmark-tools" >&2; exit 1; }

python=${PYTHON:-}
if [[ -z $python ]]; then
  for p in /usr/bin/python3 python3; do
    if "$p" -c 'import numpy, scipy' 2>/dev/null; then python=$p; break; fi
  done
fi
[[ -n $python ]] || { echo "no python3 with numpy and scipy: apt-get install -y python3-scipy" >&2; exit 1; }

colour=(--no-color)
[[ -t 1 ]] && colour=()
out=$("$python" "$compare" "${colour[@]}" benchmarks "$old" "$new")
# the two header lines, then the rows asked for
head -n 3 <<<"$out"
tail -n +4 <<<"$out" | { if [[ $all == 1 ]]; then cat; else grep -E '_median|_pvalue|^OVERALL' || true; fi; } \
  | { if [[ -n $pattern ]]; then grep -E -- "$pattern" || true; else cat; fi; }
