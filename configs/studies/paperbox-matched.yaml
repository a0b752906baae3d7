# LIGGGHTS' side of the YADE tie in the paper's scene (configs/studies/paperbox-yade-matched.yaml):
# the sphere at 10 m/s, the same box, bed, start and overrides, the law without any dashpot
# (`matched`: CohFrictMat's springs, as the YADE run). About 20 min on 2 ranks.
# `make paperbox PAPERBOX_ARGS="--study configs/studies/paperbox-matched.yaml --keep"`
name: paper_sphere_matched
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
tiles: [4, 4]
law: matched
velocities: [10.0]
realisations:
  shifts_x_dp: [0.0]
ranks: 2                       # MPI processes per LIGGGHTS run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build
restart_every_D: 0.1           # LIGGGHTS restart files every 0.1 D of travel: a run cut off part-way resumes
