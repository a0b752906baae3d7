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
