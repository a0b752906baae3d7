"""Verdicts on the paper's claims: each one a statistic, its standard error and a stated rule.

A verdict is `yes`, `no` or `unresolved` (or `n/a` when the data cannot give the statistic).
The rules, one per kind of claim (K = 2 standard errors unless a claim states its own):
- above(s, se, t): yes when s - K se > t, no when s + K se < t, else unresolved ("s exceeds t");
- within(s, se, lo, hi): yes when [s - K se, s + K se] lies inside [lo, hi], no when it lies
  wholly outside, else unresolved ("s is near a target");
- every(...): a claim made "at every velocity" or "for every shape" is yes when each part is yes,
  no when some part is no, else unresolved.
Standard errors are propagated with the covariances the design implies: a difference of two
fitted prefactors from different shapes' runs is independent, a linear combination over the grid
counts each corner once (linear_combination), and a line fitted through a few points carries its
residual scatter when that exceeds the points' own errors (weighted_slope's Birge factor).
"""
import math
from dataclasses import dataclass

import numpy as np

K = 2.0


@dataclass
class Verdict:
    word: str            # yes | no | unresolved | n/a
    rule: str            # the rule, printed beside the word

    def cell(self):
        w = "**no**" if self.word == "no" else self.word
        return f"{w} ({self.rule})" if self.rule else w

    @property
    def holds(self):
        return {"yes": True, "no": False}.get(self.word)


def above(stat, se, threshold=0.0, k=K, what="the statistic"):
    """yes when stat - k se > threshold, no when stat + k se < threshold, else unresolved."""
    rule = f"{what} beyond {threshold:g} by {k:g} SE"
    if stat is None or se is None or not (math.isfinite(stat) and math.isfinite(se)):
        return Verdict("n/a", rule + ": no SE" if stat is not None and math.isfinite(stat) else rule)
    if stat - k * se > threshold:
        return Verdict("yes", rule)
    if stat + k * se < threshold:
        return Verdict("no", rule)
    return Verdict("unresolved", rule)


def within(stat, se, lo, hi, k=K):
    """yes when stat ± k se lies inside [lo, hi], no when it lies wholly outside, else unresolved."""
    a, b = stat - k * se, stat + k * se
    if not (math.isfinite(a) and math.isfinite(b)):
        return "n/a"
    if lo <= a and b <= hi:
        return "yes"
    if b < lo or a > hi:
        return "no"
    return "unresolved"


def every(words):
    """Combine per-part words: yes if all yes, no if any no, n/a if none judged, else unresolved."""
    words = [w for w in words if w != "n/a"]
    if not words:
        return "n/a"
    if all(w == "yes" for w in words):
        return "yes"
    if any(w == "no" for w in words):
        return "no"
    return "unresolved"


def weighted_slope(x, y, se):
    """(slope, SE) of the weighted line y = a + b x (weights 1/se^2). The SE is the fit's, times
    the Birge factor sqrt(chi^2 / dof) when that exceeds 1 (points scattered beyond their own
    errors, as a non-monotonic set is); with two points (no dof) the fit's alone."""
    x, y, se = (np.asarray(a, float) for a in (x, y, se))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(se) & (se > 0)
    x, y, se = x[ok], y[ok], se[ok]
    if len(x) < 2 or np.ptp(x) == 0:
        return math.nan, math.nan
    w = 1.0 / se ** 2
    S, Sx, Sy, Sxx, Sxy = w.sum(), (w * x).sum(), (w * y).sum(), (w * x * x).sum(), (w * x * y).sum()
    det = S * Sxx - Sx ** 2
    b = (S * Sxy - Sx * Sy) / det
    a = (Sxx * Sy - Sx * Sxy) / det
    sb = math.sqrt(S / det)
    dof = len(x) - 2
    if dof > 0:
        chi2 = float((w * (y - a - b * x) ** 2).sum())
        sb *= max(1.0, math.sqrt(chi2 / dof))
    return float(b), float(sb)


def log_slopes(x, y, se):
    """[(x_lo, x_hi, d ln y / d ln x, SE)] between neighbouring points (x ascending, y > 0); the SE
    from the points' relative errors, independent points."""
    order = np.argsort(np.asarray(x, float))
    x, y, se = (np.asarray(a, float)[order] for a in (x, y, se))
    out = []
    for i in range(len(x) - 1):
        if y[i] > 0 and y[i + 1] > 0 and x[i + 1] > x[i] > 0:
            L = math.log(x[i + 1] / x[i])
            s = math.log(y[i + 1] / y[i]) / L
            e = math.hypot(se[i] / y[i], se[i + 1] / y[i + 1]) / L
            out.append((float(x[i]), float(x[i + 1]), s, e))
    return out


def excess_exponents(v, F, se, F0, se0):
    """[(v_lo, v_hi, d ln(F - F0) / d ln v, SE)] between neighbouring velocities where F > F0; the
    SE carries F0's error, shared by both ends (its covariance taken into account)."""
    order = np.argsort(np.asarray(v, float))
    v, F, se = (np.asarray(a, float)[order] for a in (v, F, se))
    out = []
    for i in range(len(v) - 1):
        d1, d2 = F[i] - F0, F[i + 1] - F0
        if d1 > 0 and d2 > 0:
            L = math.log(v[i + 1] / v[i])
            var = (se[i + 1] / d2) ** 2 + (se[i] / d1) ** 2 + (se0 * (1 / d1 - 1 / d2)) ** 2
            out.append((float(v[i]), float(v[i + 1]), math.log(d2 / d1) / L, math.sqrt(var) / L))
    return out


def linear_combination(values, sigmas, coeffs):
    """(sum c_i x_i, its SE) for independent x_i: each term counted once, so a corner shared by two
    differences enters with its net coefficient."""
    c = np.asarray(coeffs, float)
    return float(np.dot(c, values)), float(math.sqrt(np.dot(c ** 2, np.asarray(sigmas, float) ** 2)))


def regime_gap(lo, hi):
    """(mean(hi) - mean(lo), SE) for two sets of per-velocity values, each mean's SE its scatter
    over velocities / sqrt(n); NaN SE with fewer than two values on a side."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if len(lo) < 2 or len(hi) < 2:
        return (float(hi.mean() - lo.mean()) if len(lo) and len(hi) else math.nan), math.nan
    s = math.hypot(lo.std(ddof=1) / math.sqrt(len(lo)), hi.std(ddof=1) / math.sqrt(len(hi)))
    return float(hi.mean() - lo.mean()), s
