# The workflow test's sweep (tests/workflow/test_studies.py): 2 alpha x 2 seeds of a
# 2000-disc specimen (the paper's frame scaled by sqrt(2000/15840), same solid fraction), the
# small scene's 20000 compression cycles, a checkpoint every 1000 of them.
name: ci
scene: scenes/small_biaxial.toml
set:
  specimen.count: 2000
  specimen.width: 0.30203      # 0.85 m sqrt(2000/15840)
  specimen.height: 0.65736     # 1.85 m sqrt(2000/15840)
  output.checkpoint_every: 1000
grid:
  contact.alpha: [0, 5]
seeds: [1, 2]
chart:
  measure: peak_stress_ratio
  against: contact.alpha
