# mdem studies (workflow/Snakefile). Override a value with --config KEY=VALUE, or give a file of
# your own with --configfile FILE (its values replace these).
mdem: build/app/mdem            # the mdem binary (scripts/setup.sh builds it)
python: /usr/bin/python3        # Debian's python3, with python3-matplotlib (figures, charts)
runs: runs                      # run folders: RUNS/alpha0, RUNS/sens/NAME, RUNS/sweeps/NAME/POINT
cache: ""                       # the reference assemblies, shared by every study (run.cache); "": RUNS/.mdem-cache
figures: runs/figures           # the paper's figures and the accuracy chart (reproduce.sh: docs/figures)
threads:
  prepare: 2                    # mdem prepare --threads (one job prepares, the runs wait for it)
  run: 1                        # mdem run --threads: on 2 cores two 1-thread runs side by side beat
                                # one 2-thread run after another (results do not depend on it)

# snakemake paper: the reference assembly once, alpha = 0, 1, 5 from it, figures and table.
# NAME: {scene: FILE, set: {KEY: VALUE}}; the run folder is RUNS/NAME. A --configfile of your
# own replaces entries key by key (give them in the same form, a mapping).
paper:
  alpha0: {scene: scenes/biaxial_alpha0.toml}
  alpha1: {scene: scenes/biaxial_alpha1.toml}
  alpha5: {scene: scenes/biaxial_alpha5.toml}
paper_set: {}                   # overrides for the three, e.g. {loading.cycles: 100000} (--preset fast)

# snakemake accuracy: the variants of docs/accuracy.md (needs the paper's alpha5 and alpha1)
accuracy: workflow/config/accuracy.yaml

# snakemake sweep --config sweep=FILE: the grid of FILE (see workflow/config/sweep.yaml)
sweep: ""
