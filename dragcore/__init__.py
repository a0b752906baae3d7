"""The project's solver-neutral conventions: stdlib and numpy only.

Imported by the YADE scenes (Debian's python3 and numpy 1.24, through one sys.path entry: the
repository root), by the LIGGGHTS runner and by the analysis (the venv, installed from
pyproject.toml). Imports run one way: dragcore <- yade_scripts, liggghts, shapegen, analysis;
dragcore imports none of them (tests/test_boundary.py).

  bedfile           the bed file (positions, radii, fixed flag) and its tiling
  intruder_contact  STL reading, sphere removal, the single-surface contact kernel
  surface_kernel    that contact's step and grid search compiled (surface_kernel.c, ctypes)
  steady            force.csv columns, the steady-window mean and its errors
  names             shape, velocity and realisation names, run ids
  files             atomic and write-if-changed files
  gitinfo           the project's commit
  progress          progress lines with an ETA
"""
