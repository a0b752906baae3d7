# The box knobs of the scene held at its pressure by pistons (configs/quick-pistons.yaml): does the
# drag still depend on the footprint and the height once the pressure is held locally?
# `make convergence PROFILE=quick-pistons CONV_ARGS="--study configs/studies/convergence-pistons.yaml"`.
# The sphere as one YADE sphere body, four realisations (the bed shifted periodically in x).
against: []
velocities: [3.0, 1.0, 5.0, 0.3]   # the cheaper first: a study stopped early has the fast points
realisations:
  shifts_x_dp: [0.0, 7.0, 3.5, 10.5]
  shifts_y_dp: [0.0]
variants:
  - {name: base,     knob: base,      value: "profile"}
  - {name: tile2x2,  knob: footprint, value: "2x2 tiles",   tiles: [2, 2]}
  - {name: tall30,   knob: height,    value: "Lz = 30 d_p", overrides: {bed.size_dp: [20, 14, 30]}}
  - {name: E1e9,     knob: stiffness, value: "E = 1e9 Pa",  overrides: {material.young: 1.0e+9}}
