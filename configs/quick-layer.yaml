# quick-held with the pressure held locally by a granular top layer: each top-layer sphere free in
# every direction, loaded by its share of bed.pressure x Lx Ly, the layer's spheres touching each
# other and the bed. Pistons (quick-pistons: each sphere free along z alone, not touching its
# neighbours) sink one by one into the layer below where the intruder is far and let the tiled bed
# compact (docs/pressure-held.md); a layer whose spheres hold each other up does not. The layer's
# inertia is quick-held's lid's (0.1 of the free bed's mass, shared: about its own spheres').
# Only the keys that differ from quick-held.
profile: quick-layer
inherits: quick-held

drag:
  boundary: layer
