# The paper box and its law without the EPSD rolling dashpot (validation.rolling_damping = 0): the
# paper gives no value for Eq. 1's beta_r, and on the base bed it multiplies F_d by 7.5 at 3 m/s
# (configs/studies/paperbox-base-norolldamp.yaml). The YADE law (CohFrictMat) has no rolling dashpot.
name: paper_sphere_norolldamp
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
  validation.rolling_damping: 0.0   # no EPSD rolling dashpot (Eq. 1's beta_r has no value in the paper)
tiles: [4, 4]
law: matched_damped
velocities: [3.0, 1.0, 10.0, 5.0]   # 3 and 1 kept; then the cheaper first (steps go as 1/v)
realisations:
  shifts_x_dp: [0.0, 7.5]       # the second: the bed shifted half a base period (15 d_p), other grains on the path
  velocities: [3.0, 10.0, 5.0, 1.0]  # ... at 3, 10, 5 and 1 m/s only (a realisation's spread where it is affordable)
ranks: 2                       # MPI processes per LIGGGHTS run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build
restart_every_D: 0.1           # LIGGGHTS restart files every 0.1 D of travel: a run cut off part-way resumes
