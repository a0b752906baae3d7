# YADE in the paper's scene: the sphere at 10 m/s (the cheapest point: steps go as 1/v) on the
# kept paper bed, the facet intruder through the single contact, with the law LIGGGHTS' `matched`
# is term by term (docs/validation.md); its partner is configs/studies/paperbox-matched.yaml, the
# same box, bed, start and law in LIGGGHTS. Measured: 4,119 s on 2 idle cores (1.58 us per
# particle-step over the drive; reference/paper_sphere_yade_matched/, docs/benchmarks.md).
# `make paperbox PAPERBOX_ARGS="--study configs/studies/paperbox-yade-matched.yaml --keep"`
name: paper_sphere_yade_matched
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # as the LIGGGHTS partner (no Cundall damping there)
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
tiles: [4, 4]
solver: yade
law: matched
velocities: [10.0]
realisations:
  shifts_x_dp: [0.0]
threads: 2                     # YADE threads per run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build
