# quick-held with the pressure held locally: each top-layer sphere a piston free along z alone,
# loaded by its share of bed.pressure x Lx Ly, the whole top layer's inertia as quick-held's lid's
# (0.1 of the free bed's mass, shared). A rigid lid must rise as a whole, so over a larger footprint
# it rises less for the same local dilation (quick-held's footprint knob: +169 +- 40 % at 1 m/s,
# docs/pressure-held.md); pistons hold the pressure where the intruder dilates the bed. Neighbouring
# pistons do not touch each other (the masks keep top-layer pairs out). Only the keys that differ
# from quick-held.
profile: quick-pistons
inherits: quick-held

drag:
  boundary: pistons
