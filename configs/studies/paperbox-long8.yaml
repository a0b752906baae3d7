# Where does the paper's box settle? The sphere at 10 m/s (the cheapest point: steps go as 1/v)
# driven 8 D on the same base bed, tiles, law and start as configs/studies/paperbox-long.yaml
# (3 D, whose window means fall from 6,341 N at 0.4-1.2 D to 4,332 N at 2.4-3.0 D while the top
# layer's load falls): 8 D is as far as the intruder goes in the paper's 60 d_p (12 D) box before
# it meets its own wake. studies/steadystart.py reads where its steady state starts, by the rule
# written there. Priced from the 3 D run (1,339 s on 2 ranks, 0.214 us per particle-step):
# 162,000 steps x 101,042 spheres ~ 58 min on the whole machine (one rank beside a YADE run read
# 7 steps/s, 6 h: the machine is given to it instead).
# `python -m studies.paperbox --study configs/studies/paperbox-long8.yaml --keep`
name: paper_sphere_norolldamp_8D
profile: paper
overrides:
  bed.size_dp: [15, 12.5, 30]
  drag.settle_damping: 0.0     # LIGGGHTS has no Cundall damping: the settle phase is undamped
  drag.travel_D: 8.0
  drag.window_D: [0.4, 8.0]
  validation.rolling_damping: 0.0   # no EPSD rolling dashpot, as the 1.2 D and 3 D runs
tiles: [4, 4]
law: matched_damped
velocities: [10.0]
realisations:
  shifts_x_dp: [0.0]
ranks: 2                       # MPI processes per LIGGGHTS run (the whole machine)
bed_threads: 2                 # YADE threads of the base bed's build (the base bed is kept: copied, not built)
restart_every_D: 0.1           # LIGGGHTS restart files every 0.1 D of travel: a run cut off part-way resumes
