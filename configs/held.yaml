# The converged pressure-held scene: quick-held (the top layer a lid at 1 kPa, its inertia about
# its own spheres') at the paper's 30 d_p height, on a 2 x 2 footprint of it (40 x 28 x 30 d_p):
# the scene in which the studies found the drag to be the intruder's (docs/pressure-held.md: the
# footprint from 1 to 2 x 2 tiles moved F_d at 1 m/s, from 2 x 2 to 3 x 3 by +7 +- 12 %; the height
# acts through the overburden at the intruder's depth, which is physics). The bed is built (or
# copied: reference/beds/11130d5f5c) at 20 x 14 x 30 d_p and the runs drive through it tiled 2 x 2.
# Only the keys that differ from quick-held.
profile: held
inherits: quick-held

bed:
  size_dp: [20, 14, 30]    # the built bed (one tile): 9,442 spheres
drag:
  tiles: [2, 2]            # the runs' bed: 40 x 28 x 30 d_p, 37,768 spheres

# E by velocity: the softest E that is rigid at a velocity (its drag within 10 % of ten times
# stiffer grains, paired: studies.stiffness on configs/studies/convergence-stiffness-held.yaml) was
# measured at 2 m/s, E_ref = 1e9 Pa (+1.9 +- 4.1 % to 1e10, four pairs); the impact overlap goes as
# v sqrt(rho / E), so E = E_ref (v / 2 m/s)^2 keeps it at that rigid pair's, and every pair that
# failed the rule lies above it (1 m/s at 1e8, 3 m/s at 1e9, 5 m/s at 1e9). Below 1 m/s the
# profile's 1e8 (the bed's own E). The band starts sit between the sweep's velocities.
# Travel: at 1 D the windows at 2-5 m/s fail the steadiness test in most runs (quick-held, 1e8 to
# 1e10): 2 D there, window 0.6-2 D (a run at 5 m/s costs as much per D as one at 1 m/s / 5).
by_velocity:
  - {from_v: 0.5, overrides: {material.young: 2.5e+8}}                                              # 1 m/s
  - {from_v: 1.5, overrides: {material.young: 1.0e+9, drag.travel_D: 2.0, drag.window_D: [0.6, 2.0]}}   # 2 m/s
  - {from_v: 2.5, overrides: {material.young: 2.25e+9, drag.travel_D: 2.0, drag.window_D: [0.6, 2.0]}}  # 3 m/s
  - {from_v: 4.0, overrides: {material.young: 6.25e+9, drag.travel_D: 2.0, drag.window_D: [0.6, 2.0]}}  # 5 m/s
