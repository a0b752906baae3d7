# YADE in the paper's scene: the sphere at 10 m/s (the cheapest point: steps go as 1/v) on the
# kept paper bed, the facet intruder through the single contact, with the law LIGGGHTS' `matched`
# is term by term (docs/validation.md); its partner is configs/studies/reference-matched.yaml, the
# same box, bed, start and law in LIGGGHTS. Priced from the paper bed's measured 1.05 us per
# particle-step at 2 threads (docs/benchmarks.md): 24,000 steps x 101,042 spheres ~ 45 min.
# `make reference REF_ARGS="--study configs/studies/reference-yade-matched.yaml --keep"`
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
