# The travel and window knob, read from finished runs: `make travel PROFILE=<p>`
# (studies/travel.py). Each candidate cuts every run long enough for it at travel_D and averages
# over window_D (in D); the cost is the run's drive cut there. quick's own is travel 1 D, window
# 0.4-1 D; the LIGGGHTS reference's is 1.2 D, 0.4-1.2 D.
candidates:
  - {name: t0.6_w0.3, travel_D: 0.6, window_D: [0.3, 0.6]}   # what would bring make figure3 near 60 min
  - {name: t0.8_w0.4, travel_D: 0.8, window_D: [0.4, 0.8]}
  - {name: t0.8_w0.3, travel_D: 0.8, window_D: [0.3, 0.8]}
  - {name: t1.0_w0.4, travel_D: 1.0, window_D: [0.4, 1.0]}   # quick's own (a control there); on the reference, 1 D
