"""Fits of the paper's Eq. 2 and Eq. 3 to the mean drag of one shape.

    Eq. 2 (linear regime):     F_d = F_0 + alpha_1 v
    Eq. 3 (quadratic regime):  F_d = F_0 + alpha_2 v^2

F_0 is the mean drag at the lowest velocity of the profile (0.01 m/s in the
paper profile, as in the paper), not a fitted value. Each fit is a weighted
least-squares fit of its one prefactor, with weights 1/se_i^2 from the runs'
block standard errors; the error of F_0, common to every point of the fit, is
added to the prefactor's variance: sigma^2 = 1/S_xx + se_0^2 (S_x / S_xx)^2. The split between the two ranges is chosen
automatically: the velocity v_s (one of the measured ones) minimising the sum
of the two fits' weighted residuals, with v <= v_s for Eq. 2 and v >= v_s for
Eq. 3, each range holding at least two points besides F_0. A profile may fix
it instead (not needed so far).
"""
import math

import numpy as np


def fit_prefactor(v, F, se, F0, se0, power):
    """Weighted fit of alpha in F = F0 + alpha v^power: (alpha, sigma_alpha, R^2, chi2)."""
    v, F, se = (np.asarray(a, float) for a in (v, F, se))
    x = v ** power
    w = 1.0 / np.where(se > 0, se ** 2, np.nan)
    if not np.all(np.isfinite(w)):
        w = np.ones_like(x)  # no error estimate: unweighted
    sxx, sx = float(np.sum(w * x * x)), float(np.sum(w * x))
    alpha = float(np.sum(w * x * (F - F0)) / sxx)
    sigma = math.sqrt(1.0 / sxx + (se0 * sx / sxx) ** 2)
    pred = F0 + alpha * x
    ss_res = float(np.sum((F - pred) ** 2))
    ss_tot = float(np.sum((F - F.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    chi2 = float(np.sum(w * (F - pred) ** 2))
    return alpha, sigma, r2, chi2


def fit_shape(v, F, se):
    """Both fits for one shape. v ascending; the first point is F_0.

    Returns a dict with F0, v_split, alpha1, alpha2 (+ sigma, R^2, ranges), or
    None entries when there are too few velocities.
    """
    order = np.argsort(v)
    v, F, se = (np.asarray(a, float)[order] for a in (v, F, se))
    F0, se0 = float(F[0]), float(se[0])
    out = {"F0": F0, "F0_se": se0, "v0": float(v[0]), "v_split": None,
           "alpha1": None, "alpha1_sigma": None, "R2_lin": None, "alpha2": None, "alpha2_sigma": None, "R2_quad": None}
    best = None
    for s in range(2, len(v) - 1):  # linear range v[1..s], quadratic v[s..]; >= 2 points each
        lin = fit_prefactor(v[1:s + 1], F[1:s + 1], se[1:s + 1], F0, se0, 1)
        quad = fit_prefactor(v[s:], F[s:], se[s:], F0, se0, 2)
        cost = lin[3] + quad[3]
        if best is None or cost < best[0]:
            best = (cost, s, lin, quad)
    if best is None:
        return out
    _, s, lin, quad = best
    out.update(v_split=float(v[s]), alpha1=lin[0], alpha1_sigma=lin[1], R2_lin=lin[2],
               alpha2=quad[0], alpha2_sigma=quad[1], R2_quad=quad[2],
               linear_range=[float(v[1]), float(v[s])], quadratic_range=[float(v[s]), float(v[-1])])
    return out


def fit_at_split(v, F, se, v_split):
    """Both fits for one shape at a given split: Eq. 2 over v <= v_split, Eq. 3 over v >= v_split,
    F_0 the first point; a range with fewer than two points besides F_0 gets None entries."""
    order = np.argsort(v)
    v, F, se = (np.asarray(a, float)[order] for a in (v, F, se))
    F0, se0 = float(F[0]), float(se[0])
    out = {"F0": F0, "F0_se": se0, "v0": float(v[0]), "v_split": float(v_split),
           "alpha1": None, "alpha1_sigma": None, "R2_lin": None, "alpha2": None, "alpha2_sigma": None, "R2_quad": None}
    lin = (v > v[0]) & (v <= v_split + 1e-12)
    quad = (v > v[0]) & (v >= v_split - 1e-12)
    if lin.sum() >= 2:
        a, s, r2, _ = fit_prefactor(v[lin], F[lin], se[lin], F0, se0, 1)
        out.update(alpha1=a, alpha1_sigma=s, R2_lin=r2)
    if quad.sum() >= 2:
        a, s, r2, _ = fit_prefactor(v[quad], F[quad], se[quad], F0, se0, 2)
        out.update(alpha2=a, alpha2_sigma=s, R2_quad=r2)
    return out


def common_split(shapes):
    """The one split every shape is fitted at when their prefactors are compared (so that each
    alpha covers the same velocities): among the measured velocities, the one that fits the most
    shapes in both ranges, then the least summed weighted residual. shapes: [(v, F, se)]."""
    best = None
    for vs in sorted({float(x) for v, _, _ in shapes for x in v}):
        n, chi2 = 0, 0.0
        for v, F, se in shapes:
            f = fit_at_split(v, F, se, vs)
            if f["alpha1"] is None or f["alpha2"] is None:
                continue
            n += 1
            v_, F_, se_ = (np.asarray(a, float) for a in (v, F, se))
            o = np.argsort(v_)
            v_, F_, se_ = v_[o], F_[o], se_[o]
            w = 1.0 / np.where(se_ > 0, se_ ** 2, 1.0)
            pred = np.where(v_ <= vs, f["F0"] + f["alpha1"] * v_, f["F0"] + f["alpha2"] * v_ ** 2)
            chi2 += float(np.sum(w[1:] * (F_[1:] - pred[1:]) ** 2))
        if n and (best is None or (n, -chi2) > (best[0], -best[1])):
            best = (n, chi2, vs)
    return None if best is None else best[2]


def drag_coefficient(F, v, A_p, rho, phi):
    """C_d = F / (0.5 rho phi v^2 A_p) (paper Section 3.3)."""
    return np.asarray(F, float) / (0.5 * rho * phi * np.asarray(v, float) ** 2 * A_p)


def froude(v, g, R):
    """Fr = 2 v / sqrt(g R), R the equal-volume radius (paper Section 3.3)."""
    return 2.0 * np.asarray(v, float) / math.sqrt(g * R)


# C_d levels where F_d grows as v^2; the band is the quadratic claim's, F ~ v^(2 +- 0.4)
CD_LEVEL_FR = 10.0
CD_LEVEL_BAND = 0.4


def cd_slopes(cdt, fr_min=CD_LEVEL_FR):
    """[(shape, Fr_lo, Fr_hi, d ln C_d / d ln Fr)] between neighbouring points of each shape at
    Fr >= fr_min. C_d ~ F / v^2 and Fr ~ v, so the slope is F's own exponent minus 2: 0 where C_d
    levels, -1 where F_d grows linearly."""
    out = []
    for shape, g in cdt[cdt["Fr"] >= fr_min].groupby("shape", sort=False):
        g = g.sort_values("Fr")
        for (f1, c1), (f2, c2) in zip(zip(g["Fr"], g["C_d"]), list(zip(g["Fr"], g["C_d"]))[1:]):
            if c1 > 0 and c2 > 0 and f2 > f1:
                out.append((shape, float(f1), float(f2), math.log(c2 / c1) / math.log(f2 / f1)))
    return out


def cd_levels(cdt, fr_min=CD_LEVEL_FR, band=CD_LEVEL_BAND):
    """(slopes, verdict): C_d levels above fr_min when every neighbouring slope lies within +-band;
    None when no shape has two points there."""
    s = cd_slopes(cdt, fr_min)
    return s, (None if not s else bool(all(abs(x[3]) <= band for x in s)))


def eq3_from(g, v0):
    """Eq. 3 through the points of g (columns v, F_d, F_d_se) above v0, F_0 the v0 point: (alpha2,
    sigma, R^2), or None without a v0 point and two above it."""
    at = g[np.isclose(g.v, v0)]
    up = g[g.v > v0 + 1e-9]
    if at.empty or len(up) < 2:
        return None
    a, s, r2, _ = fit_prefactor(up.v, up.F_d, up.F_d_se, float(at.F_d.iloc[0]), float(at.F_d_se.iloc[0]), 2)
    return a, s, r2


def raw_exponents(g):
    """[(v_lo, v_hi, d ln F_d / d ln v)] between neighbouring velocities, F_0 not taken off."""
    g = g[g.F_d > 0].sort_values("v")
    return [(v1, v2, math.log(f2 / f1) / math.log(v2 / v1))
            for (v1, f1), (v2, f2) in zip(zip(g.v, g.F_d), list(zip(g.v, g.F_d))[1:])]
