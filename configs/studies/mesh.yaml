# The mesh knob: the intruder meshed at each edge length, the single-surface contact,
# on the profile's own bed. `make mesh PROFILE=<p>` (studies/mesh.py). Each run is the profile
# with intruder.mesh_dp and the keys below; the bed is the profile's (the mesh is not a bed key).
# Each run is read three ways: the loading ramp (x <= 0.1 D), the early window 0.1-0.2 D (before
# the histories part chaotically: two starts 4 um apart agree within 1 % there on ci) and the
# profile's window; each against the finest mesh, paired on the same realisation.
shapes: [sphere, df2.6_rr0.2_s1]     # the sphere (the mesh only approximates it) and the roughest shape of Figure 3
meshes_dp: [0.2, 0.1, 0.05]          # quick's, Table 1's and half of it (0.025: a 327,680-face STL, 3 min of shapegen a shape)
velocities: [3.0]                    # 1 m/s is the next point (3x the steps)
shifts_x_dp: [0.0, 7.0, 3.5, 10.5]    # realisations: the bed shifted periodically in x (the convergence study's)
record_interval_D: 0.005             # rows fine enough to see a spike
