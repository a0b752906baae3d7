"""The studies: what the scene's numbers are worth (the cross-check, the contact in the bed, the
step's cost, convergence, mesh, travel, the LIGGGHTS reference, sweep comparisons, scenes). Each
reads the pipeline (analysis) and the kept data (kept); the pipeline never imports a study."""
