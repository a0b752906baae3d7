"""The paper's claims, each judged from a statistic ± its SE under a stated rule (analysis.verdicts).

Each row builder returns one line of a claims table `| claim (paper) | numbers | verdict (rule) |`.
The claim texts are shared by every scene's summary (analysis.figures for a profile's sweep,
studies.paperscene for the paper's box), so that studies.scenes can set them side by side.
Rows read a point table (shape, D_f, R_r, v, n, F_d, F_d_se, steady, ...) that holds only the
points the verdicts may use: points that fail the steadiness test are left out by the caller
(`steady_points`) unless it is told otherwise, and the summary says which.
"""
import math
import os
import sys

import numpy as np
import pandas as pd

from . import fits
from .verdicts import K, Verdict, above, every, excess_exponents, linear_combination, log_slopes, regime_gap, weighted_slope, within

EXAMPLE = (2.6, 0.2)                 # the paper's worked example shape
RESOLVED_K = 3.0                     # the shape effect: resolved at 3 combined SE
TRANSITION = (0.5, 2.0)              # m/s: "near 1 m/s"
R2_MIN = 0.98                        # the paper's quality of fit
QUAD_EXPONENT = (1.6, 2.4)           # "quadratic": the exponent of F_d - F_0 within 2 ± 0.4

CLAIMS = {
    "transition": "linear then quadratic, transition near 1 m/s",
    "r2": "R^2 > 0.98 in all fits",
    "alpha1": "alpha1 rises with R_r",
    "alpha2": "alpha2 rises with R_r",
    "rr_over_df": "alpha2 depends more on R_r than on D_f (over the grid's spans)",
    "shape": "the rough shape drags more than the sphere, resolved (> 3 combined SE) at every velocity",
    "quad": "quadratic above 1 m/s (exponent of F_d - F_0 near 2)",
    "cd_falls": "C_d falls at low Fr",
    "cd_levels": f"C_d levels above Fr ~ {fits.CD_LEVEL_FR:g}",
    "inertial": "shape effect larger in the inertial regime",
}

# the paper-scene summary's headings (studies.paperscene writes them, studies.numbers reads after them)
LONG_HEADER = "## Long runs: the early window and the steady one"             # the long-run section's heading
STEADY_CLAIMS = "The claims with the steady window in place of the early one at"   # the second claims table's lead


def row(key, numbers, verdict):
    return f"| {CLAIMS[key]} | {numbers} | {verdict.cell()} |"


def steady_points(table, include_transients=False):
    """(the points verdicts use, the points left out): every point unless it failed the steadiness
    test (a realisation still changing over the window), or every point with include_transients."""
    if include_transients or "steady" not in table:
        return table, table.iloc[0:0]
    ok = table["steady"].astype(bool)
    return table[ok], table[~ok]


def pm(x, s, fmt=".3g"):
    return f"{x:{fmt}} ± {s:.2g}" if math.isfinite(s) else f"{x:{fmt}} (no SE)"


def transition_row(ftab):
    splits = ftab["v_split"].dropna()
    rule = f"every shape's automatic split within {TRANSITION[0]:g}-{TRANSITION[1]:g} m/s; a discrete choice, no SE"
    if splits.empty:
        return row("transition", "no shape with two points on each side of a split", Verdict("n/a", rule))
    ok = bool(np.all((splits >= TRANSITION[0]) & (splits <= TRANSITION[1])))
    return row("transition", f"automatic split at v = {', '.join(f'{s:g}' for s in splits)} m/s",
               Verdict("yes" if ok else "no", rule))


def r2_row(ftab):
    r2 = pd.concat([ftab["R2_lin"], ftab["R2_quad"]]).dropna()
    rule = f"every fit's R^2 above {R2_MIN:g}, the paper's threshold; R^2 is a goodness of fit, no SE"
    if r2.empty:
        return row("r2", "no fits", Verdict("n/a", rule))
    return row("r2", f"min R^2 = {r2.min():.3f} over {len(r2)} fits", Verdict("yes" if r2.min() > R2_MIN else "no", rule))


def alpha_slopes(ctab, key):
    """[(D_f, slope, SE, R_r values)] of key against R_r per D_f, the sphere as R_r = 0 (weighted_slope)."""
    sph = ctab[ctab["R_r"] == 0].dropna(subset=[key])
    out = []
    for df, g in ctab[ctab["R_r"] > 0].dropna(subset=[key]).groupby("D_f"):
        g = pd.concat([sph.head(1), g.sort_values("R_r")])
        if len(g) >= 2:
            b, s = weighted_slope(g["R_r"], g[key], g[key + "_sigma"])
            out.append((float(df), b, s, list(g["R_r"])))
    return out


def alpha_rises_row(ctab, key):
    """alpha rises with R_r: each D_f's weighted slope through (R_r, alpha), sphere at R_r 0, above 0."""
    rule = (f"each D_f's weighted slope d{key}/dR_r above 0 by {K:g} SE (SE x the Birge factor of the points' "
            "scatter); fits over the common velocity range")
    sl = alpha_slopes(ctab, key)
    if not sl:
        return row(key, "fewer than two shapes with a fit over the common range", Verdict("n/a", rule))
    words = [above(b, s).word for _, b, s, _ in sl]
    txt = "; ".join(f"D_f {df:g}: {pm(b, s)}" for df, b, s, _ in sl)
    vals = "; ".join(f"{r.shape} {pm(getattr(r, key), getattr(r, key + '_sigma'))}"
                     for r in ctab.dropna(subset=[key]).itertuples())
    return row(key, f"slopes {txt} (from {vals})", Verdict(every(words), rule))


def span_coefficients(ctab, key="alpha2"):
    """The grid's R_r effect and D_f effect on key as linear combinations of the corners' values:
    (corners, values, sigmas, c_rr, c_df, R_r span, D_f span) with dR_r = c_rr . values (the mean over
    the grid's D_f of key(R_r max) - key(R_r min)) and dD_f = c_df . values likewise. None without two
    D_f and two R_r among the rough shapes, or with a corner missing."""
    g = ctab[ctab["R_r"] > 0].dropna(subset=[key, key + "_sigma"])
    if g["D_f"].nunique() < 2 or g["R_r"].nunique() < 2:
        return None
    val = g.groupby(["D_f", "R_r"])[key].mean()
    sig = g.groupby(["D_f", "R_r"])[key + "_sigma"].apply(lambda x: float(np.sqrt((x ** 2).mean() / len(x))))
    dfs, rrs = sorted(g["D_f"].unique()), sorted(g["R_r"].unique())
    corners = [(a, b) for a in (dfs[0], dfs[-1]) for b in (rrs[0], rrs[-1])]
    if any(c not in val.index for c in corners):
        return None
    idx = {c: i for i, c in enumerate(corners)}
    c_rr, c_df = np.zeros(4), np.zeros(4)
    for df in (dfs[0], dfs[-1]):
        c_rr[idx[(df, rrs[-1])]] += 0.5
        c_rr[idx[(df, rrs[0])]] -= 0.5
    for rr in (rrs[0], rrs[-1]):
        c_df[idx[(dfs[-1], rr)]] += 0.5
        c_df[idx[(dfs[0], rr)]] -= 0.5
    values = np.array([val[c] for c in corners])
    sigmas = np.array([sig[c] for c in corners])
    return corners, values, sigmas, c_rr, c_df, (rrs[0], rrs[-1]), (dfs[0], dfs[-1])


def rr_over_df(ctab, key="alpha2"):
    """(dR_r, se, dD_f, se, gap, se, spans) with gap = |dR_r| - |dD_f| = (s_rr c_rr - s_df c_df) . values,
    each corner counted once; None as span_coefficients."""
    e = span_coefficients(ctab, key)
    if e is None:
        return None
    _, values, sigmas, c_rr, c_df, rspan, fspan = e
    d_rr, s_rr = linear_combination(values, sigmas, c_rr)
    d_df, s_df = linear_combination(values, sigmas, c_df)
    gap, s_gap = linear_combination(values, sigmas, np.sign(d_rr) * c_rr - np.sign(d_df) * c_df)
    return d_rr, s_rr, d_df, s_df, gap, s_gap, rspan, fspan


def rr_over_df_row(ctab):
    rule = f"|ΔR_r| - |ΔD_f| beyond 0 by {K:g} SE, each corner counted once; fits over the common velocity range"
    e = rr_over_df(ctab)
    if e is None:
        return row("rr_over_df", "needs the four corners of two D_f and two R_r, fitted over the common range", Verdict("n/a", rule))
    d_rr, s_rr, d_df, s_df, gap, s_gap, (r0, r1), (f0, f1) = e
    return row("rr_over_df", f"R_r {r0:g} -> {r1:g}: {pm(d_rr, s_rr)}; D_f {f0:g} -> {f1:g}: {pm(d_df, s_df)} "
               f"(|ΔR_r| - |ΔD_f| = {gap:+.3g} ± {s_gap:.2g})", Verdict(above(gap, s_gap).word, rule))


def shape_effect(table):
    """[(v, difference, SE)] of D_f 2.6 / R_r 0.2 against the sphere at their common velocities."""
    ex = table[(table["D_f"] == EXAMPLE[0]) & (table["R_r"] == EXAMPLE[1])].set_index("v")
    sp = table[table["shape"] == "sphere"].set_index("v")
    return [(float(v), float(ex.F_d[v] - sp.F_d[v]), float(math.hypot(ex.F_d_se[v], sp.F_d_se[v])))
            for v in sorted(set(ex.index) & set(sp.index))]


def shape_effect_row(table, left_out=None):
    rule = (f"at each velocity the difference beyond 0 by {RESOLVED_K:g} combined SE; yes at every one, no where "
            "the sphere drags more by as much")
    parts = shape_effect(table)
    gone = "" if left_out is None else ", ".join(f"{v:g}" for v, *_ in shape_effect(left_out_both(table, left_out)))
    allp = table if left_out is None else pd.concat([table, left_out])
    ex = allp[(allp["D_f"] == EXAMPLE[0]) & (allp["R_r"] == EXAMPLE[1])]
    sp = allp[allp["shape"] == "sphere"]
    unrun = ", ".join(f"{v:g}" for v in sorted(set(ex.v) ^ set(sp.v))) if len(ex) and len(sp) else ""
    tail = (f"; left out as not steady: {gone} m/s" if gone else "") + (f"; run for one of the two only: {unrun} m/s" if unrun else "")
    if not parts:
        return row("shape", "no common steady velocity" + tail, Verdict("n/a", rule))
    txt = ", ".join(f"{v:g} m/s: {d:+.3g} N ({d / s:+.1f} SE)" for v, d, s in parts)
    word = every([above(d, s, k=RESOLVED_K).word for _, d, s in parts])
    if (gone or unrun) and word == "yes":      # "at every velocity" is not shown while some are not judged
        word, rule = "unresolved", rule + "; unresolved while a velocity is left out or not run for both"
    return row("shape", txt + tail, Verdict(word, rule))


def left_out_both(table, left_out):
    """The velocities at which the sphere or the example shape was left out: their points, from both sets."""
    allp = pd.concat([table, left_out])
    ex = allp[(allp["D_f"] == EXAMPLE[0]) & (allp["R_r"] == EXAMPLE[1])]
    sp = allp[allp["shape"] == "sphere"]
    vs = (set(ex.v) & set(sp.v)) - {v for v, *_ in shape_effect(table)}
    return allp[allp.v.isin(vs)]


def cd_slopes(cdt, lo=None, hi=None):
    """[(shape, Fr_lo, Fr_hi, d ln C_d / d ln Fr, SE)] between neighbouring points of each shape with
    lo <= Fr < hi. C_d ~ F / v^2 and Fr ~ v: the slope is F's own exponent minus 2."""
    out = []
    sel = cdt
    if lo is not None:
        sel = sel[sel["Fr"] >= lo]
    if hi is not None:
        sel = sel[sel["Fr"] < hi]
    for shape, g in sel.groupby("shape", sort=False):
        rel = (g["F_d_se"] / g["F_d"]).values * g["C_d"].values     # C_d's SE: F_d's relative error
        out += [(shape,) + s for s in log_slopes(g["Fr"], g["C_d"], rel)]
    return out


def cd_falls_row(cdt):
    rule = f"every neighbouring slope d ln C_d / d ln Fr below Fr {fits.CD_LEVEL_FR:g} below 0 by {K:g} SE"
    s = cd_slopes(cdt, hi=fits.CD_LEVEL_FR)
    if not s:
        return row("cd_falls", f"fewer than two points of a shape below Fr = {fits.CD_LEVEL_FR:g}", Verdict("n/a", rule))
    txt = ", ".join(f"{sh} Fr {a:.3g}-{b:.3g}: {pm(x, e, '+.2f')}" for sh, a, b, x, e in s)
    return row("cd_falls", txt, Verdict(every([above(-x, e).word for *_, x, e in s]), rule))


def cd_levels_row(cdt):
    band = fits.CD_LEVEL_BAND
    rule = f"every neighbouring slope above Fr {fits.CD_LEVEL_FR:g} within ±{band:g} at {K:g} SE (0 level, -1 where F_d is linear in v)"
    s = cd_slopes(cdt, lo=fits.CD_LEVEL_FR)
    if not s:
        return row("cd_levels", f"fewer than two points of a shape above Fr = {fits.CD_LEVEL_FR:g}", Verdict("n/a", rule))
    txt = ", ".join(f"{sh} Fr {a:.3g}-{b:.3g}: {pm(x, e, '+.2f')}" for sh, a, b, x, e in s)
    return row("cd_levels", "d ln C_d / d ln Fr: " + txt, Verdict(every([within(x, e, -band, band) for *_, x, e in s]), rule))


def spreads(cdt):
    """[(v, Fr, relative spread of C_d across shapes)] at each velocity with two or more shapes."""
    out = []
    for v, g in cdt.groupby("v"):
        if len(g) >= 2 and g["C_d"].mean() > 0:
            out.append((float(v), float(g["Fr"].iloc[0]), float(g["C_d"].std() / g["C_d"].mean())))
    return out


def inertial_row(cdt):
    rule = (f"mean relative spread of C_d across shapes, Fr >= {fits.CD_LEVEL_FR:g} minus Fr < {fits.CD_LEVEL_FR:g}, "
            f"beyond 0 by {K:g} SE (SE: each regime's scatter over its velocities)")
    sp = spreads(cdt)
    lo = [s for v, fr, s in sp if fr < fits.CD_LEVEL_FR]
    hi = [s for v, fr, s in sp if fr >= fits.CD_LEVEL_FR]
    if not lo or not hi:
        return row("inertial", "needs velocities with two or more shapes on both sides of Fr 10", Verdict("n/a", rule))
    gap, se = regime_gap(lo, hi)
    txt = (", ".join(f"{v:g} m/s {s:.3g}" for v, _, s in sp) + f"; Fr < 10: {np.mean(lo):.3g}, Fr >= 10: {np.mean(hi):.3g}, "
           f"gap {pm(gap, se, '+.3g')}")
    if not math.isfinite(se):
        return row("inertial", txt, Verdict("n/a", rule + ": one velocity in a regime, no SE"))
    return row("inertial", txt, above(gap, se, what="the gap"))


def quad_row(table, F0_at):
    """The paper box's quadratic test: d ln(F_d - F_0) / d ln v between neighbouring velocities above
    F0_at, F_0 that point's drag, within 2 ± 0.4 at 2 SE."""
    lo, hi = QUAD_EXPONENT
    rule = f"every exponent within {lo:g}-{hi:g} at {K:g} SE (F_0's error shared by both ends)"
    parts = []
    for shape, g in table.groupby("shape", sort=False):
        at = g[np.isclose(g.v, F0_at)]
        up = g[g.v > F0_at + 1e-9]
        if len(at) and len(up) >= 2:
            parts += [(shape,) + e for e in excess_exponents(up.v, up.F_d, up.F_d_se, float(at.F_d.iloc[0]), float(at.F_d_se.iloc[0]))]
    if not parts:
        return row("quad", f"no shape with its {F0_at:g} m/s point and two steady points above it", Verdict("n/a", rule))
    txt = ", ".join(f"{s} {a:g}-{b:g} m/s: {pm(e, se, '.2f')}" for s, a, b, e, se in parts)
    return row("quad", txt, Verdict(every([within(e, se, lo, hi) for *_, e, se in parts]), rule))


def left_out_line(left_out):
    if left_out is None or left_out.empty:
        return "Every point passed the steadiness test: all enter the fits and verdicts."
    return ("Left out of the fits and verdicts as not steady (a realisation's F_d changes by more than 10 % over the "
            "window at more than 3 SE of its trend; hollow in the figures): "
            + ", ".join(f"{r.shape} {r.v:g} m/s ({trend_text(r)})" for r in left_out.itertuples()) + ".")


def trend_text(r):
    """A point's change over the window: its mean trend, or its runs' when the table lists them."""
    t = getattr(r, "trend_rel", None)
    return f"{t:+.0%}" if t is not None and math.isfinite(t) else str(getattr(r, "trends", "") or "–")


HEADER = "| claim (paper) |"


def read_claims(folder, after=None):
    """[(claim, numbers, verdict)] of folder/summary.md's claims table, in its order: the first one, or
    the first after the line that starts with `after` ([] when there is no such line)."""
    path = os.path.join(folder, "summary.md")
    if not os.path.isfile(path):
        sys.exit(f"error: {path} does not exist (make figures PROFILE=... writes it)")
    lines = open(path, encoding="utf-8").read().splitlines()
    if after is not None:
        at = [i for i, x in enumerate(lines) if x.startswith(after)]
        if not at:
            return []
        lines = lines[at[0]:]
    rows, inside = [], False
    for line in lines:
        line = line.rstrip("\n")
        if line.startswith(HEADER):
            inside = True
            continue
        if inside:
            if not line.startswith("|"):
                break
            if set(line) <= set("|-: "):    # the header's rule
                continue
            cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
            if len(cells) != 3:
                sys.exit(f"error: {path}: a claims row of {len(cells)} cells, not 3: {line!r}")
            rows.append(tuple(cells))
    if not rows:
        sys.exit(f"error: {path} has no claims table (a line starting {HEADER!r})")
    return rows
