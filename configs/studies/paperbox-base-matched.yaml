# The law knob on the paper box's base bed (LIGGGHTS, 3 m/s): see configs/studies/paperbox-base.yaml.
# matched: the same springs without any dashpot (CohFrictMat term by term, as the YADE runs).
name: paper_sphere_base_matched
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
tiles: [1, 1]
law: matched
velocities: [3.0]
realisations:
  shifts_x_dp: [0.0]
ranks: 1                       # one process: the base bed is 1/16 of the paper box
bed_threads: 2                 # YADE threads of the base bed's build
