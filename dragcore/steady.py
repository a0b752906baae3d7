"""Steady-state mean of a drag history and its block-average standard error.

numpy only: imported both by the YADE runs (Debian's numpy, to put F_d into
meta.json) and by the analysis (the venv's numpy). The window rule: every
force.csv row whose displacement x lies in (window[0], window[1]] counts,
weighted by the steps it averages; the rows are cut into `blocks` contiguous
blocks and the standard error is std(block means) / sqrt(blocks).
"""
import math

import numpy as np

from dragcore import bedfile

# force.csv, as every run writes it (YADE's drag.py and liggghts/run.py): steady_mean reads x
# (column 1), F_d (2) and steps (11)
FORCE_COLUMNS = ["t", "x", "F_d", "Fx", "Fy", "Fz", "Tx", "Ty", "Tz", "contacts", "KE_bed", "steps"]
# the box's state, after those in YADE's force.csv (means over each row's steps, as F_d): the top
# layer's rise (m; 0 with fixed layers, nan without a top layer), the z force the bed exerts on the
# top layer (up) and on the bottom layer (down), N, the bed's mean solid fraction between the
# layers' centre planes; and the free bed's z momentum at the row's end, kg m/s (docs/runs.md)
BOX_COLUMNS = ["lid_rise", "F_top", "F_bottom", "phi_bed", "Pz_bed"]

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


# a run is not steady when F_d changes by more than CLIMB over the window at more than CLIMB_T
# standard errors of its trend (window_trend): flagged, never silently averaged
CLIMB, CLIMB_T = 0.10, 3.0


def is_steady(change, t):
    return not (abs(change) > CLIMB and abs(t) > CLIMB_T)


def mean_se(x):
    """(mean, standard error of the mean) of independent values: the paired differences or ratios
    of two scenes, a quantity over realisations; the SE is NaN for fewer than two values."""
    x = np.asarray(x, float)
    if len(x) < 2:
        return (float(x[0]) if len(x) else math.nan), math.nan
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x)))


def over_realisations(F, block_se):
    """(mean, SE, SD, from_realisations) of window means F over realisations; with one realisation
    its block SE (block_se[0]) and SD NaN: one run's SE understates the realisation spread."""
    F = np.asarray(F, float)
    n = len(F)
    if n > 1:
        sd = float(F.std(ddof=1))
        return float(F.mean()), sd / math.sqrt(n), sd, True
    return float(F[0]), float(np.asarray(block_se, float)[0]), math.nan, False


def window_trend(x, F, weights, window, blocks=BLOCKS):
    """(relative change of F over the window, its t statistic): a straight line fitted to the
    window's block means (so neighbouring rows' correlation does not inflate t). A steady window
    has a change near 0; a run still climbing shows a large change at a large t."""
    x, F, weights = (np.asarray(a, float) for a in (x, F, weights))
    m = (x > window[0]) & (x <= window[1] * (1 + 1e-9))
    if m.sum() < blocks or blocks < 3:
        return float("nan"), float("nan")
    xs, Fs, ws = x[m], F[m], weights[m]
    parts = np.array_split(np.arange(len(xs)), blocks)
    bx = np.array([np.sum(xs[p] * ws[p]) / np.sum(ws[p]) for p in parts])
    bF = np.array([np.sum(Fs[p] * ws[p]) / np.sum(ws[p]) for p in parts])
    A = np.vstack([bx - bx.mean(), np.ones(blocks)]).T
    (slope, mean), res, *_ = np.linalg.lstsq(A, bF, rcond=None)
    resid = bF - A @ np.array([slope, mean])
    s2 = float(resid @ resid) / (blocks - 2)
    se = math.sqrt(s2 / float(((bx - bx.mean()) ** 2).sum()))
    change = slope * (window[1] - window[0]) / mean if mean else float("nan")
    t = slope / se if se > 0 else (float("inf") if slope else 0.0)
    return float(change), float(t)


# the loading ramp: the start of the drive before the bed first slips (the earliest first slip seen
# on the ci bed: 0.16 D, docs/validation.md), nearly deterministic, so two scenes' ramps compare
# run by run. One definition for every comparison (validate, inbed).
LOADING_D = 0.1


def rows_through(x, x_end):
    """The rows up to x_end. Rows are equal intervals of travel; a YADE row is labelled with the
    displacement at the step that closed it (up to v dt past the nominal k * interval), a LIGGGHTS
    row with k * interval exactly, so a row counts when its x is within half an interval of x_end:
    both solvers then take the same rows."""
    x = np.asarray(x, float)
    half = 0.5 * float(np.median(np.diff(x))) if len(x) > 1 else 0.0
    return x <= x_end + half


def loading_mean(x, F, D, extent_D=LOADING_D):
    """Mean F_d over the rows up to x = extent_D * D (rows_through)."""
    F = np.asarray(F, float)
    m = rows_through(x, extent_D * D)
    return float(F[m].mean()) if m.any() else float("nan")


def box_window_means(rows, window):
    """The box's window means of a run's force.csv rows (FORCE_COLUMNS + BOX_COLUMNS, as arrays), by
    F_d's own window rule (steady_mean); the row-end momentum has none. drag.py's and
    liggghts/run.py's meta.json `box_window_means`."""
    n = len(FORCE_COLUMNS)
    return {c: steady_mean(rows[:, 1], rows[:, n + j], rows[:, 11], window)[0] for j, c in enumerate(BOX_COLUMNS[:4])}


def confining_load(m):
    """p Lx Ly of a run (its meta.json): the load the top layer carries at rest, over the run's own
    cell (a tiled bed's is nx x ny the config's: meta.json's, else its bed file's header); NaN
    when the run does not say."""
    try:
        Lx, Ly = (m.get("cell") or bedfile.read_cell(m["bed"]))[:2]
        return (m.get("config") or {})["bed"]["pressure"] * Lx * Ly
    except (KeyError, IndexError, TypeError, OSError, ValueError):
        return math.nan


def box_means(m):
    """The box's window means of a run (a run's meta.json, YADE's or LIGGGHTS'; NaN for runs written before it recorded
    them): the top layer's rise in d_p, the bed's z force on the top and bottom layers over the
    confining load p Lx Ly, the bed's mean solid fraction."""
    b = m.get("box_window_means") or {}
    load = confining_load(m)
    try:
        d_p = m["config"]["bed"]["d_p"]
    except (KeyError, TypeError):
        d_p = math.nan

    def get(k, scale=1.0):
        x = b.get(k)
        return math.nan if x is None else float(x) / scale
    return {"lid_rise_dp": get("lid_rise", d_p), "F_top_over_pA": get("F_top", load),
            "F_bottom_over_pA": get("F_bottom", load), "phi_bed": get("phi_bed")}
