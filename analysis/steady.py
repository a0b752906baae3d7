"""Steady-state mean of a drag history and its block-average standard error.

numpy only: imported both by the YADE runs (Debian's numpy, to put F_d into
meta.json) and by the analysis (the venv's numpy). The window rule: every
force.csv row whose displacement x lies in (window[0], window[1]] counts,
weighted by the steps it averages; the rows are cut into `blocks` contiguous
blocks and the standard error is std(block means) / sqrt(blocks).
"""
import math

import numpy as np

# force.csv, as every run writes it (YADE's drag.py and liggghts/run.py): steady_mean reads x
# (column 1), F_d (2) and steps (11)
FORCE_COLUMNS = ["t", "x", "F_d", "Fx", "Fy", "Fz", "Tx", "Ty", "Tz", "contacts", "KE_bed", "steps"]

BLOCKS = 5


def steady_mean(x, F, weights, window, blocks=BLOCKS):
    """(mean, standard error, blocks used); NaNs when the window holds fewer rows than blocks."""
    x, F, weights = (np.asarray(a, float) for a in (x, F, weights))
    m = (x > window[0]) & (x <= window[1] * (1 + 1e-9))
    if m.sum() < blocks:
        return float("nan"), float("nan"), 0
    xs, Fs, ws = x[m], F[m], weights[m]
    mean = float(np.sum(Fs * ws) / np.sum(ws))
    parts = np.array_split(np.arange(len(xs)), blocks)
    bm = np.array([np.sum(Fs[p] * ws[p]) / np.sum(ws[p]) for p in parts])
    return mean, float(bm.std(ddof=1) / math.sqrt(blocks)), blocks
