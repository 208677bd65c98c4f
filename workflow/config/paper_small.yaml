# The paper's study on the 500-disc scene, to try the paper's rules in half a minute:
#   snakemake -j 2 paper --configfile workflow/config/paper_small.yaml --config runs=runs/small figures=runs/small/figures
paper:
  alpha0: {scene: scenes/small_biaxial.toml, set: {contact.alpha: 0}}
  alpha1: {scene: scenes/small_biaxial.toml, set: {contact.alpha: 1}}
  alpha5: {scene: scenes/small_biaxial.toml, set: {contact.alpha: 5}}
