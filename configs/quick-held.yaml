# quick with the bed held at its pressure during the drag: the top layer is a lid loaded at
# bed.pressure (1 kPa), free along z, the bottom layer fixed. With the paper's fixed layers the
# dense bed cannot dilate and the drag becomes the box's (docs/record/convergence.md); held at its
# pressure it may dilate. The lid's inertia is about its own spheres' (0.1 of the free bed's mass:
# the top layer of quick's bed weighs 0.11 of it): a lid with the bed's mass resists the dilation
# by its inertia (at 3 m/s it carried 2.4 p Lx Ly in the window and doubled F_d; 0.1 and 0.01
# agree within the spread, docs/record/convergence.md). Only the keys that differ from quick.
profile: quick-held
inherits: quick

intruder:
  grid:                    # quick's two roughnesses at a second D_f (Table 1's 2.2): does D_f matter at R_r 0.2?
    df: [2.2, 2.6]

drag:
  boundary: lid
  lid_mass: 0.1
  shifts_x_dp: [0.0, 10.0]   # two realisations (the bed shifted 10 d_p in x): Figure 3's error bars are the spread between them
