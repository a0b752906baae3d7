# The paper box: the paper's scene for the sphere, the number every cheaper scene is
# measured against. `make paperbox` (studies/paperbox.py); results under
# results/<profile>/paperbox/<name>/, kept in the repository under reference/<name>/ with `--keep`.
#
# Box: the paper's 60 x 50 x 30 d_p as a base bed of 15 x 12.5 x 30 d_p, compressed at 1 kPa under
# Table 1's E (bed.py: soft compaction, then the stiffening stage to 1e10), tiled 4 x 4 in x and y.
# A periodic bed repeated is in the same equilibrium as its base (same contacts, same stress); what
# it lacks is structure on scales above the base (15 d_p = 3 D). The base is sized so a build takes
# well under an hour on 2 cores (the target: "a paper-size bed in under an hour").
# Law: LIGGGHTS `matched_damped`: the linear springs the YADE runs use (derived.matched) plus Table 1's
# normal and tangential dashpots for e = 0.9 and the EPSD rolling dashpot: the paper's Eq. 1 term by
# term, and the law the YADE cross-check already ties to YADE (docs/validation.md, comparison B).
# dt = 1e-7 s (Table 1). Travel 1.2 D, window 0.4-1.2 D (as quick's 1 D, a little longer): the paper's 3 D would
# cost 2.5x; each run's window trend is tested and reported.
name: paper_sphere
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
tiles: [4, 4]
law: matched_damped
velocities: [3.0, 1.0]         # the cheaper first: a stopped study has the 3 m/s point
realisations:
  shifts_x_dp: [0.0, 7.5]      # within one base period (15 d_p): a shift of 15 is the same bed
ranks: 2                       # MPI processes per LIGGGHTS run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build
restart_every_D: 0.1           # LIGGGHTS restart files every 0.1 D of travel: a run cut off part-way resumes
