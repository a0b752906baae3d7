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

# E by velocity, by the stiffness rule (studies.stiffness on configs/studies/convergence-stiffness-held.yaml,
# kept in reference/stiffness_quick-held/stiffness.md): at each velocity the softest measured E whose
# drag is within 10 % (|change| + SE) of ten times stiffer grains, paired on the same bed; an E rigid
# at one velocity is taken as rigid at the lower ones (the impacts soften with speed), and where no
# E below Table 1's passes, Table 1's 1e10 Pa. Measured: 1e7 at 0.3 m/s (+4.0 +- 4.4 % to 1e8), 1e9
# at 2 m/s (+1.9 +- 4.1 % to 1e10), 6.25e9 at 3 m/s against 1e10 (+2.9 +- 6.3 %); at 5 m/s none below
# 1e10 passes (6.25e9: +3.8 +- 7.8 %). The bed is the profile's, prepared at 1e8 (the bands are
# drag-stage knobs, as the study measured them). The band starts sit between the sweep's velocities.
# Travel: at 1 D the windows at 2-5 m/s fail the steadiness test in most of the study's runs: 2 D
# there, window 0.6-2 D (a run at 5 m/s costs as much per D as one at 1 m/s / 5).
by_velocity:
  - {from_v: 0.05, overrides: {material.young: 1.0e+7}}                                             # 0.1, 0.3 m/s
  - {from_v: 0.5, overrides: {material.young: 1.0e+9}}                                              # 1 m/s
  - {from_v: 1.5, overrides: {material.young: 1.0e+9, drag.travel_D: 2.0, drag.window_D: [0.6, 2.0]}}   # 2 m/s
  - {from_v: 2.5, overrides: {material.young: 6.25e+9, drag.travel_D: 2.0, drag.window_D: [0.6, 2.0]}}  # 3 m/s
  - {from_v: 4.0, overrides: {material.young: 1.0e+10, drag.travel_D: 2.0, drag.window_D: [0.6, 2.0]}}  # 5 m/s
