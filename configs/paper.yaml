# The paper's own study: Table 1 exactly, plus the few values the paper does not
# state (marked "project choice"). Every smaller profile inherits from this file
# and overrides only what it changes. Units: SI (m, s, kg, Pa, N).
profile: paper

material:
  young: 1.0e+10            # Table 1, E (Pa)
  density: 2460.0          # Table 1, rho (kg/m^3)
  friction: 0.5            # Table 1, mu_s
  rolling_friction: 0.01   # Table 1, mu_r
  restitution: 0.9         # Table 1, e (only laws with a dashpot can carry it)
  ks_over_kn: 0.2857142857 # project choice: kt = 2/7 kn (LAMMPS/LIGGGHTS default ratio)
  rolling_stiffness: epsd  # project choice: kr = 2.25 kn mu_r^2 R*^2 (EPSD, Ai et al. 2011)
  poisson: 0.3             # project choice: not in Table 1 (the Hertz-Mindlin laws need one)

gravity: 9.81              # Table 1, g (m/s^2), along -z

bed:
  d_p: 0.004               # Table 1, mean particle diameter (m)
  psd_halfwidth: 0.05      # Section 2.1, d_p +- 5 % (uniform)
  size_dp: [60, 50, 30]    # Section 2.1, final bed Lx x Ly x Lz in d_p
  phi: 0.59                # Table 1, solid fraction of the free interior
  phi_tolerance: 0.01      # project choice: accepted |phi - target|
  pressure: 1000.0         # Section 2.1, compression stress along z (Pa)
  pressure_tolerance: 0.05 # project choice: relative |sigma_zz - p| / p at steady state
  fixed_layer_dp: 2.0      # Section 2.1 "two layers", thickness in d_p, top and bottom
  margin_dp: 2.0           # project choice: bed must exceed D by this on each side
  seed: 1                  # project choice: seed of the pour
  prep_friction: 0.1       # project choice: friction while compacting (reaches phi 0.59)
  prep_young: 1.0e+8        # project choice: soft stiffness of the compaction stage (Pa)
  unbalanced_max: 0.02     # project choice: steady state when YADE unbalancedForce < this
  kinetic_max: 1.0e-4      # project choice: ... and kinetic energy < this * N m g d_p
  prep_dt_fraction: 0.2    # project choice: preparation dt = this * sqrt(m_min / kn)
  prep_damping: 0.4        # project choice: Cundall damping of the preparation only
  overlap_max: 0.01        # project choice: refuse a bed with an overlap above this * d_p
  max_prep_steps: 3000000  # project choice: refuse to go on after this many steps

intruder:
  diameter_dp: 5.0         # Table 1, D = 5 d_p (equal-volume sphere)
  mesh_dp: 0.1             # Table 1, mesh edge 0.1 d_p
  harmonic_degree: 30      # project choice (shapes.md): N
  grid:                    # shapes.md study grid
    sphere: true
    df: [2.2, 2.4, 2.6]
    rr: [0.05, 0.10, 0.20]
    seeds: [1]

drag:
  velocities: [0.01, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 2.0, 3.0, 5.0, 7.0, 10.0]  # Table 1 (m/s)
  dt: 1.0e-7               # Section 2.2 (s); "auto" = dt_fraction * sqrt(m_min / kn_max)
  dt_fraction: 0.1         # used only when dt is "auto"
  law: cohfrict            # cohfrict: CohFrictMat rolling law, no dashpot | mindlin: Hertz-Mindlin with e (docs/contact-law.md)
  intruder_contact: single # single (one contact per sphere, true surface) | facets (raw YADE facets)
  travel_D: 3.0            # project choice: travel in units of D
  tiles: [1, 1]            # project choice: the drag runs on the built bed itself ([nx, ny]: on it repeated nx x ny, a larger footprint of the same packing)
  window_D: [1.0, 3.0]     # project choice: steady-state window, displacement in units of D
  record_interval_D: 0.01  # project choice: averaging interval of force.csv rows, in D
  threads: auto            # YADE OpenMP threads per run: the cores the run was given (SLURM_CPUS_PER_TASK, else the machine's)
  settle_steps: 2000       # project choice: let the cavity relax before driving
  ramp_D: 0.0              # Section 2.1, constant velocity: an impulsive start (> 0: accelerate from rest, linearly in time, over this travel in D)
  settle_damping: 0.5      # project choice: Cundall damping of the settle phase (0 while driven)
  skin_dp: 0.05            # project choice: intruder-contact neighbour skin (cost only, not physics)
  boundary: fixed          # Section 2.1: top and bottom layers fixed ("lid": the top layer held at bed.pressure instead; "pistons": each top-layer sphere held at its share; "layer": each a free sphere at its share; "free": no top layer)
  lid_mass: 1.0            # project choice, boundary lid, pistons or layer only: the top layer's inertia in units of the free bed's mass
  verlet_dist_dp: 0.05     # project choice: collider Verlet distance (cost only; YADE default 0.2375 = half r_min): docs/benchmarks.md
  start_x_dp: 5.0          # project choice: initial x of the intruder centroid
  start_dz_dp: 0.0         # Section 2.1, "embedded at the mid-height of the bed": centroid height above it (d_p)
  vtk_at_D: []             # displacements (in D) at which to write VTK; empty = none
  checkpoint_s: 1800       # project choice: a checkpoint every 30 min of wall time (cost: one scene save); a killed run resumes
  shifts_x_dp: [0.0]       # Section 2.1: one bed for every intruder (realisations: the bed shifted periodically in x ...
  shifts_y_dp: [0.0]       #   ... and y, in d_p; each shift a run; the paper has one)

validation:                # the sphere case in LIGGGHTS and YADE (docs/validation.md)
  velocities: [0.1, 1.0, 3.0]   # at least these (m/s)
  shifts_dp: [0.0, 4.0, 9.0]    # project choice: realisations (bed shifted along x), the window mean is chaotic
  law_young: 1.0e+10       # Table 1, E of the paper's-law LIGGGHTS runs (Pa)
  law_dt: 1.0e-7           # Section 2.2, dt of the paper's-law LIGGGHTS runs (s)
  characteristic_velocity: 1.0  # project choice: LIGGGHTS hooke derives kn from it (not in the paper)
  rolling_damping: 0.3     # project choice: epsd rolling dashpot ratio (Eq. 1 has beta_r, no value)
  threads: 1               # YADE threads per validation run

inbed:                     # in the bed: facet sphere (single contact) vs one YADE sphere body (docs/intruder-contact.md)
  velocities: [0.1, 1.0]   # (m/s)
  shifts_x_dp: [0.0, 7.0]  # project choice: realisations are the bed shifted in x and y (periodic);
  shifts_y_dp: [0.0, 5.5]  #   the window mean is chaotic, so it is compared over realisations
  twin_dx_dp: 1.0e-3       # project choice: the twin (sphere body started 4 um further) measures the chaos itself
  study_velocities: [1.0]  # project choice: raw facets (the control: can the check see a 2-9x over-count?) and the mesh study
  mesh_dp: [0.1, 0.05]     # the mesh study (Table 1's 0.1 d_p and half of it)
  study_realisations: 4    # project choice: the control and the mesh study on the first 4 (cost)
  threads: 1               # YADE threads per contact-check run
