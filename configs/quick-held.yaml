# quick with the bed held at its pressure during the drag: the top layer is a lid loaded at
# bed.pressure (1 kPa), free along z, the bottom layer fixed. With the paper's fixed layers the
# dense bed cannot dilate and the drag becomes the box's (docs/convergence.md); held at its
# pressure it may dilate. Only the key that differs from quick.
profile: quick-held
inherits: quick

drag:
  boundary: lid
