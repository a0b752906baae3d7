# The law knob on the paper box's base bed (LIGGGHTS, 3 m/s): see configs/studies/paperbox-base.yaml.
# norolldamp: the dashpots of e = 0.9, without the EPSD rolling dashpot.
name: paper_sphere_base_norolldamp
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 1.2
  drag.window_D: [0.4, 1.2]
  validation.rolling_damping: 0.0   # no EPSD rolling dashpot (the dashpots of e = 0.9 kept)
tiles: [1, 1]
law: matched_damped
velocities: [3.0]
realisations:
  shifts_x_dp: [0.0]
ranks: 1                       # one process: the base bed is 1/16 of the paper box
bed_threads: 2                 # YADE threads of the base bed's build
