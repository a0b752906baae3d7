# The stiffness a velocity needs, in the pressure-held scene: `make convergence PROFILE=quick-held
# CONV_ARGS="--study configs/studies/convergence-stiffness-held.yaml --seed-from reference/convergence_quick-held
# --kept reference/stiffness_quick-held"`, then `python -m studies.stiffness` for the rule.
# Rigid-grain limits scale with speed (overlap from impact ~ v sqrt(rho/E), from confinement ~ p/E),
# so a slow run may be as rigid at a softer E, at sqrt(10) its time step per decade. Each E is run
# at every velocity where it is a candidate or the stiffer partner of one (--variants/--velocities
# pick them); base and E1e9 share their names with the held convergence study, whose kept runs of
# the same config are copied in, not rerun. The sphere as one YADE sphere body, as there. A bed
# built at 1e7 (bed.prep_young 1e7) came out at phi 0.602, outside 0.59 +- 0.01: not a variant.
against: []
velocities: [5.0, 3.0, 2.0, 1.0, 0.3, 0.1]   # the cheaper first: a study stopped early has the fast points
realisations:
  shifts_x_dp: [0.0, 7.0, 3.5, 10.5]
  shifts_y_dp: [0.0]
variants:
  - {name: base,   knob: stiffness, value: "E = 1e8 Pa (profile)"}
  # each E on the base's own bed (bed_of), paired run by run against the E beside it: what a
  # profile's per-velocity stiffness does (its bed is prepared at the profile's E; at 1 kPa the
  # overlaps are 1e-4 d_p, so the bed re-settles at another E by less than that)
  - {name: E1e7_on_base,  knob: stiffness, value: "E = 1e7 Pa, base bed",  bed_of: base, overrides: {material.young: 1.0e+7}}
  - {name: E1e9_on_base,  knob: stiffness, value: "E = 1e9 Pa, base bed",  bed_of: base, overrides: {material.young: 1.0e+9}}
  - {name: E1e10_on_base, knob: stiffness, value: "E = 1e10 Pa (Table 1), base bed", bed_of: base, overrides: {material.young: 1.0e+10}}
  # the rule's check (E = E_ref (v / v_ref)^2 from the rigid pair at 2 m/s, 1e9 within 10 % of 1e10):
  # its E at 3 and 5 m/s against Table 1's, both rigid by the rule, so they should agree
  - {name: E2.25e9_on_base, knob: stiffness, value: "E = 2.25e9 Pa (the rule at 3 m/s), base bed", bed_of: base, overrides: {material.young: 2.25e+9}}
  - {name: E6.25e9_on_base, knob: stiffness, value: "E = 6.25e9 Pa (the rule at 5 m/s), base bed", bed_of: base, overrides: {material.young: 6.25e+9}}
  # E = 1e9 on a bed built at 1e9 (the held convergence study's variant, kept): unpaired, the bed's
  # own build in the change
  - {name: E1e9,   knob: stiffness, value: "E = 1e9 Pa, own bed", overrides: {material.young: 1.0e+9}}
