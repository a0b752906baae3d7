# Default profile: a smaller version for a laptop. A first guess that the measured
# front has not replaced (docs/convergence.md: no measured YADE scene is within 10 % of the
# reference); `make figure3` on it takes 105 min from a clean clone on two cores (measured in
# session 8), not the hour aimed at. Only the keys that differ from paper.
profile: quick
inherits: paper

material:
  young: 1.0e+8             # 100x softer: dt 10x larger (error measured by benchmark)

bed:
  size_dp: [20, 14, 20]    # about 6,300 spheres; 5.5 d_p of free bed above and below the intruder

intruder:
  mesh_dp: 0.2             # 4x fewer facets
  grid:
    sphere: true
    df: [2.6]
    rr: [0.10, 0.20]
    seeds: [1]

drag:
  velocities: [0.1, 0.3, 1.0, 2.0, 3.0, 5.0]
  dt: auto
  travel_D: 1.0
  window_D: [0.4, 1.0]
  threads: 1
