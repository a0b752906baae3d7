# Default profile: a smaller version for a laptop. Its E and box are a first guess that the
# measured front has not replaced (docs/record/convergence.md: no measured YADE scene is within 10 % of
# the reference); its mesh is Table 1's 0.1 d_p, chosen by `make mesh` (0.2 d_p inflated the
# roughest shape's drag and saved no time); its dt is 0.2 sqrt(m_min/kn_max)
# (paired run by run against 0.1 on one bed: within the realisation spread, docs/record/convergence.md),
# which brought `make figure3` from a fresh clone to 56 min (measured). Only the keys that differ
# from paper.
profile: quick
inherits: paper

material:
  young: 1.0e+8             # 100x softer: dt 10x larger (error measured by benchmark)

bed:
  size_dp: [20, 14, 20]    # about 6,300 spheres; 5.5 d_p of free bed above and below the intruder

intruder:
  grid:
    sphere: true
    df: [2.6]
    rr: [0.10, 0.20]
    seeds: [1]

drag:
  velocities: [0.1, 0.3, 1.0, 2.0, 3.0, 5.0]
  dt: auto
  dt_fraction: 0.2         # 2x paper.yaml's 0.1 sqrt(m_min/kn_max): half the steps; its error is measured
                           # run by run against the kept dt 0.1 sweep (docs/record/convergence.md)
  travel_D: 1.0
  window_D: [0.4, 1.0]
  threads: 1
