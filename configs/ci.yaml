# Test profile: a small bed and short runs, minutes at most.
profile: ci
inherits: quick

bed:
  size_dp: [14, 11, 13]
  phi_tolerance: 0.02
  max_prep_steps: 400000

intruder:
  mesh_dp: 0.2             # the tests' calibration (quick's former mesh; quick now meshes at
                           # Table 1's 0.1 d_p): the machinery the tests check does not depend on it
  grid:
    sphere: true
    df: [2.6]
    rr: [0.20]
    seeds: [1]

drag:
  dt_fraction: 0.1         # the tests' calibration (quick's former dt; quick now runs at 0.2)
  velocities: [1.0, 3.0]
  travel_D: 0.6
  window_D: [0.3, 0.6]
  record_interval_D: 0.02
  threads: 2               # the tests run one YADE at a time

validation:
  velocities: [1.0, 3.0]

inbed:
  velocities: [1.0]        # the test's check; 0.1 m/s costs ~8 min a facet-sphere run here (docs/intruder-contact.md)
  shifts_x_dp: [0.0, 7.0, 3.5, 10.5]   # x-major order: the first 4 realisations (the study's) are 0, 7 x 0, 5.5
  study_velocities: []   # the raw-facet control costs ~7 min a run here: measured by the study (docs/intruder-contact.md)
  mesh_dp: []
