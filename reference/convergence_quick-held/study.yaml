# The convergence study of the pressure-held scene: `make convergence PROFILE=quick-held
# CONV_ARGS="--study configs/studies/convergence-held.yaml"`. Base: quick with the top layer a lid
# held at 1 kPa, its inertia about its own spheres' (configs/quick-held.yaml). One knob at a time,
# the sphere as one YADE sphere body, four realisations (the bed shifted periodically in x), as
# configs/studies/convergence.yaml.
# no kept paper-box run is of this scene (the LIGGGHTS paper boxes hold the paper's fixed layers)
against: []
velocities: [3.0, 1.0, 5.0, 0.3]   # the cheaper first: a study stopped early has the fast points
realisations:
  shifts_x_dp: [0.0, 7.0, 3.5, 10.5]
  shifts_y_dp: [0.0]
variants:
  - {name: base,     knob: base,      value: "profile"}
  # how the pressure is held: the lid's inertia (the base: 0.1 of the free bed's mass, about its own
  # spheres'), ten times lighter, the bed's own mass (the fixed-layer study's `lid` variant), and no
  # lid at all (a free surface under gravity: the limit without the 1 kPa)
  - {name: lid0.01,  knob: pressure hold, value: "lid mass 0.01 x bed", overrides: {drag.lid_mass: 0.01}}
  - {name: lid1,     knob: pressure hold, value: "lid mass 1 x bed", overrides: {drag.lid_mass: 1.0}}
  - {name: free,     knob: pressure hold, value: "free surface (gravity only)", overrides: {drag.boundary: free}}
  - {name: E1e9,     knob: stiffness, value: "E = 1e9 Pa",       overrides: {material.young: 1.0e+9}}
  - {name: tile2x2,  knob: footprint, value: "2x2 tiles",        tiles: [2, 2]}
  # is 2x2 the footprint's limit? (the rigid lid rises as a whole: its rise goes as 1/area)
  - {name: tile3x3,  knob: footprint, value: "3x3 tiles",        tiles: [3, 3]}
  - {name: tall30,   knob: height,    value: "Lz = 30 d_p",      overrides: {bed.size_dp: [20, 14, 30]}}
  - {name: dt0.1,    knob: dt,        value: "0.1 sqrt(m/k)",   overrides: {drag.dt_fraction: 0.1}}
  # the starting solid fraction: a bed held at its pressure should forget it (prep friction 0.14:
  # phi 0.5886, bed e2ef6d8918 kept, against the base's 0.5963)
  - {name: phi0.59,  knob: solid fraction, value: "phi 0.5886 (prep friction 0.14)", overrides: {bed.prep_friction: 0.14}}
  # travel and window: is the base's window (0.4-1 D) steady?
  - {name: travel2,  knob: travel,    value: "travel 2 D, window 0.4-2 D", overrides: {drag.travel_D: 2.0, drag.window_D: [0.4, 2.0]}}
