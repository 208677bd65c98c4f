# A sweep: one run per point of the grid (every combination of the values, times the seeds),
# a table of every run's summary.json with the swept keys as columns, and a chart.
#   snakemake -j 2 sweep --config sweep=workflow/config/sweep.yaml
# Runs go to RUNS/sweeps/NAME/KEY=VALUE,.../ (their logs beside them, POINT.log); runs that
# share a reference assembly (here: the same seed) share one `mdem prepare` job.
name: alpha_small                 # RUNS/sweeps/alpha_small (default: this file's name)
scene: scenes/small_biaxial.toml  # the base scene
set:                              # fixed overrides of every point (KEY: VALUE, as mdem --set)
  loading.cycles: 20000
grid:                             # swept keys -> lists of values
  contact.alpha: [0, 1, 2, 5]
seeds: [1, 2, 3]                  # specimen.seed values (shorthand for grid: specimen.seed)
chart:
  measure: peak_stress_ratio      # a summary.json value (summary.csv column)
  against: contact.alpha          # a swept key (the x axis); one line per other key, mean of the seeds
