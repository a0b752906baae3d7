# The paper's scene for the roughest shape of the grid (D_f 2.6, R_r 0.2, meshed at Table 1's
# 0.1 d_p as the YADE runs), beside the sphere's (configs/studies/paperbox-norolldamp.yaml): the
# same box, base bed, tiles, law and start, so the two pair run by run. `python -m studies.paperbox
# --study configs/studies/paperbox-norolldamp-rough.yaml [--keep]`
name: paper_df2.6_rr0.2_norolldamp
profile: paper
shape: df2.6_rr0.2_s1
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
  validation.rolling_damping: 0.0   # no EPSD rolling dashpot, as the sphere's
tiles: [4, 4]
law: matched_damped
velocities: [10.0, 5.0, 3.0, 1.0]   # the cheaper first (steps go as 1/v)
realisations:
  shifts_x_dp: [0.0, 7.5]       # the second: the bed shifted half a base period (15 d_p), other grains on the path
  velocities: [3.0, 5.0, 10.0]  # ... at 3, 5 and 10 m/s only (a realisation's spread where it is affordable)
ranks: 2                       # MPI processes per LIGGGHTS run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build
restart_every_D: 0.1           # LIGGGHTS restart files every 0.1 D of travel: a run cut off part-way resumes
