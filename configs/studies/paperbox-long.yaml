# Does the paper's box settle? The sphere at 10 m/s (the cheapest point: steps go as 1/v) driven
# 3 D instead of 1.2 D, on the same base bed, tiles, law and start as configs/studies/
# paperbox-norolldamp.yaml, whose 10 m/s run (0.4-1.2 D: 6,341 +- 316 N, trend -28 %) its first
# 1.2 D repeat. Its later windows (configs/studies/travel-long.yaml, `python -m studies.travel
# --runs reference/paper_sphere_norolldamp_long --study configs/studies/travel-long.yaml --out DIR`)
# say whether the drag's fall after its early peak levels off. Priced from the 10 m/s runs' 0.23 us
# per particle-step (2 ranks): 62,000 steps x 101,042 spheres ~ 24 min.
# `python -m studies.paperbox --study configs/studies/paperbox-long.yaml --keep`
name: paper_sphere_norolldamp_long
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 3.0
  drag.window_D: [0.4, 3.0]
  validation.rolling_damping: 0.0   # no EPSD rolling dashpot, as the 1.2 D runs
tiles: [4, 4]
law: matched_damped
velocities: [10.0]
realisations:
  shifts_x_dp: [0.0]
ranks: 2                       # MPI processes per LIGGGHTS run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build
restart_every_D: 0.1           # LIGGGHTS restart files every 0.1 D of travel: a run cut off part-way resumes
