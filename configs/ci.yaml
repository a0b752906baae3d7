# Test profile: a small bed and short runs, minutes at most.
profile: ci
inherits: quick

bed:
  size_dp: [14, 11, 13]
  phi_tolerance: 0.02
  max_prep_steps: 400000

intruder:
  grid:
    sphere: true
    df: [2.6]
    rr: [0.20]
    seeds: [1]

drag:
  velocities: [1.0, 3.0]
  travel_D: 0.6
  window_D: [0.3, 0.6]
  record_interval_D: 0.02
  threads: 2               # the tests run one YADE at a time

validation:
  velocities: [1.0, 3.0]
