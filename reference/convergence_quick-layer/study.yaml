# The box knobs of the scene held at its pressure by a granular top layer (configs/quick-layer.yaml):
# does the drag still depend on the footprint and the height once the pressure is held locally by
# a layer that holds together? `make convergence PROFILE=quick-layer CONV_ARGS="--study
# configs/studies/convergence-layer.yaml"`. The sphere as one YADE sphere body, four realisations
# (the bed shifted periodically in x), the two velocities where the rigid lid and the pistons
# failed (the footprint at 1 m/s, the height at 3 m/s) first. Then why the height matters: the
# 30 d_p bed with the intruder 5 d_p lower (as far from the floor as in the base, 10 d_p more bed
# above it) or 5 d_p higher (as far from the top layer as in the base, 10 d_p more below it), and
# the base with the top layer as heavy in inertia as those 10 d_p of bed (its weight and load
# unchanged); a bed of 40 d_p (is the height converged at the paper's 30?); and a footprint of 3x3
# tiles.
against: []
velocities: [1.0, 3.0, 5.0, 0.3]
realisations:
  shifts_x_dp: [0.0, 7.0, 3.5, 10.5]
  shifts_y_dp: [0.0]
variants:
  - {name: base,     knob: base,      value: "profile"}
  - {name: tile2x2,  knob: footprint, value: "2x2 tiles",   tiles: [2, 2]}
  - {name: tall30,   knob: height,    value: "Lz = 30 d_p", overrides: {bed.size_dp: [20, 14, 30]}}
  - {name: E1e9,     knob: stiffness, value: "E = 1e9 Pa",  overrides: {material.young: 1.0e+9}}
  - {name: deep,     knob: depth,     value: "Lz = 30 d_p, 10 d_p more bed above", overrides: {bed.size_dp: [20, 14, 30], drag.start_dz_dp: -5.0}}
  - {name: shallow,  knob: depth,     value: "Lz = 30 d_p, 10 d_p more bed below", overrides: {bed.size_dp: [20, 14, 30], drag.start_dz_dp: 5.0}}
  - {name: heavy,    knob: top inertia, value: "top layer of 0.725 x the free bed's mass", overrides: {drag.lid_mass: 0.725}}
  - {name: tile3x3,  knob: footprint, value: "3x3 tiles",   tiles: [3, 3]}
  - {name: tall40,   knob: height,    value: "Lz = 40 d_p", overrides: {bed.size_dp: [20, 14, 40]}}
