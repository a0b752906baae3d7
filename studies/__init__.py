"""The studies: what the scene's numbers are worth (the cross-check, the contact in the bed, the
step's cost, convergence, mesh, travel, the paper box in LIGGGHTS, sweep comparisons, scenes). Each
fills in studies/skeleton.py and reads the pipeline (analysis), the kept data (kept) and the
helpers below; no study imports another, and the pipeline never imports a study."""

# the helpers every study may import (tests/test_boundary.py holds the studies to them)
HELPERS = ("studies.pool", "studies.machine", "studies.inputs", "studies.studyfile", "studies.skeleton")
