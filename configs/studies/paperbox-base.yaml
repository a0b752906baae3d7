# The paper box's base bed alone (15 x 12.5 x 30 d_p, untiled), the same law, solver and dt: the
# footprint effect at Table 1's stiffness (against configs/studies/paperbox.yaml, 4 x 4 tiles), and
# the LIGGGHTS side of the YADE tie (the convergence study's paper_base variant runs YADE on this bed).
# `python -m studies.paperbox --study configs/studies/paperbox-base.yaml`
name: paper_sphere_base
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
tiles: [1, 1]
law: matched_damped
velocities: [3.0, 1.0]
realisations:
  shifts_x_dp: [0.0, 7.5]      # within one base period (15 d_p): a shift of 15 is the same bed
ranks: 1                       # one process: the base bed is 1/16 of the paper box
bed_threads: 2                 # YADE threads of the base bed's build
