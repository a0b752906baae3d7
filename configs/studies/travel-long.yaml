# The paper box's long run (configs/studies/paperbox-long.yaml) read window by window: the first
# candidate is the 1.2 D runs' own, the others its continuation in steps of 0.6 D and the whole
# travel after the peak. `python -m studies.travel --runs reference/paper_sphere_norolldamp_long
# --study configs/studies/travel-long.yaml --out DIR`
candidates:
  - {name: t1.2_w0.4, travel_D: 1.2, window_D: [0.4, 1.2]}   # the 1.2 D runs' window
  - {name: t1.8_w1.2, travel_D: 1.8, window_D: [1.2, 1.8]}
  - {name: t2.4_w1.8, travel_D: 2.4, window_D: [1.8, 2.4]}
  - {name: t3.0_w2.4, travel_D: 3.0, window_D: [2.4, 3.0]}
  - {name: t3.0_w1.2, travel_D: 3.0, window_D: [1.2, 3.0]}
