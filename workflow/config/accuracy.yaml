# The speed-against-error study of docs/accuracy.md (snakemake accuracy, scripts/accuracy_study.sh):
# full-scale runs RUNS/sens/NAME, each a paper scene with the overrides named, all sharing the
# reference-assembly cache (the seeds and the values that shape the assembly prepare their own).
reference: alpha5               # the paper run (RUNS/alpha5) the errors are measured against
runs:
  alpha5_seed2:      {scene: scenes/biaxial_alpha5.toml, set: {specimen.seed: 2}}
  alpha5_seed3:      {scene: scenes/biaxial_alpha5.toml, set: {specimen.seed: 3}}
  alpha5_cycles1e5:  {scene: scenes/biaxial_alpha5.toml, set: {loading.cycles: 100000}}
  alpha5_cycles3e4:  {scene: scenes/biaxial_alpha5.toml, set: {loading.cycles: 30000}}
  alpha5_dt1.4e-5:   {scene: scenes/biaxial_alpha5.toml, set: {time.dt: 1.4e-5}}
  alpha5_mass4:      {scene: scenes/biaxial_alpha5.toml,
                      set: {specimen.density: 10400, membrane.density: 10400, time.dt: 2e-5, loading.cycles: 150000}}
  alpha5_mass16:     {scene: scenes/biaxial_alpha5.toml,
                      set: {specimen.density: 41600, membrane.density: 41600, time.dt: 4e-5, loading.cycles: 75000}}
  alpha5_steps:      {scene: scenes/biaxial_alpha5.toml, set: {loading.mode: step_relax, loading.cycles: 100000}}
seeds: [alpha5_seed2, alpha5_seed3]     # the noise floor (accuracy.py --seeds)
chart:                                  # accuracy.py --variant LABEL=RUN
  "loading.cycles 1e5 (--preset fast)": alpha5_cycles1e5
  "loading.cycles 3e4": alpha5_cycles3e4
  "time.dt 1.4e-5 (1.4x, 0.95 of the limit)": alpha5_dt1.4e-5
  "mass x4, dt x2, cycles 1.5e5": alpha5_mass4
  "mass x16, dt x4, cycles 7.5e4": alpha5_mass16
  "step_relax, 100 steps at the 1e5 speed": alpha5_steps
# compare_runs.py: every run of the study, measured as reproduction.md measures (RUNS/sens/table.md)
table: [alpha5, sens/alpha5_seed2, sens/alpha5_seed3, sens/alpha5_cycles1e5, sens/alpha5_cycles3e4,
        sens/alpha5_dt1.4e-5, sens/alpha5_mass4, sens/alpha5_mass16, sens/alpha5_steps]
