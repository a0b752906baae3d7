# The convergence study: from a base profile, one knob at a time.
# `make convergence PROFILE=<base>` (studies/convergence.py). Each variant is the base profile with
# `overrides` (dotted config keys, validated like a profile) and optionally its bed tiled
# `tiles: [nx, ny]` times in x and y (a periodic bed repeated: the footprint knob at equal height;
# measured against independent builds before it is trusted). Every variant's bed is compressed at
# 1 kPa under its own config (own E, own law), shared by the variants whose bed keys agree.
# A run is the sphere as one YADE sphere body (exact for the sphere, 2-3x cheaper than the mesh;
# the single contact matches it in the bed: docs/intruder-contact.md) at each velocity and each
# realisation (the bed shifted periodically by (sx, sy) d_p).
velocities: [3.0, 1.0]   # the cheaper first: a study stopped early has the 3 m/s points
realisations:
  shifts_x_dp: [0.0, 7.0, 3.5, 10.5]
  shifts_y_dp: [0.0]
variants:
  - {name: base,     knob: base,      value: "profile"}
  # quick runs at dt 0.2 sqrt(m/k); 0.1 is paper.yaml's fraction (the dt knob's other side)
  - {name: dt0.1,    knob: dt,        value: "0.1 sqrt(m/k)",   overrides: {drag.dt_fraction: 0.1}}
  - {name: E1e9,     knob: stiffness, value: "E = 1e9 Pa",       overrides: {material.young: 1.0e+9}}
  - {name: tile2x2,  knob: footprint, value: "2x2 tiles",        tiles: [2, 2]}
  - {name: tall30,   knob: height,    value: "Lz = 30 d_p",      overrides: {bed.size_dp: [20, 14, 30]}}
  - {name: lid,      knob: boundary,  value: "lid at 1 kPa",     overrides: {drag.boundary: lid}}
  # solid fraction: the compaction friction sets phi (0.1: 0.596; 0.2: 0.5815, bed kept in
  # reference/beds/f22da5c270; 0.3: 0.566, outside 0.59 +- 0.01 and refused)
  - {name: phi0.58,  knob: solid fraction, value: "phi 0.5815 (prep friction 0.2)", overrides: {bed.prep_friction: 0.2}}
  # near Table 1's phi itself: prep friction 0.14 (interpolated between 0.1 -> 0.596 and 0.2 -> 0.5815)
  # gave phi_interior 0.5886 (bed e2ef6d8918, kept)
  - {name: phi0.59,  knob: solid fraction, value: "phi 0.5886 (prep friction 0.14)", overrides: {bed.prep_friction: 0.14}}
  # the start: the paper's impulsive constant velocity against the speed ramped from rest over 0.2 D
  # (inside the transient: quick's window opens at 0.4 D); paired on the same bed and starts
  - {name: ramp0.2,  knob: start,     value: "ramped over 0.2 D", overrides: {drag.ramp_D: 0.2}}
  # YADE on the reference's own base bed (15 x 12.5 x 30 d_p at Table 1's E, built once for both in
  # results/beds/): the reference's scene but 16x smaller and without the dashpots (CohFrictMat):
  # ties the YADE pipeline to the LIGGGHTS reference (configs/studies/paperbox.yaml)
  - {name: paper_base, knob: reference box, value: "E 1e10, dt 1e-7, 15x12.5x30 d_p",
     overrides: {material.young: 1.0e+10, drag.dt: 1.0e-7, bed.size_dp: [15, 12.5, 30], drag.settle_damping: 0.0,
                 drag.travel_D: 1.2, drag.window_D: [0.4, 1.2]}}
