"""Figures 3, 4 and 5 of the paper, their tables (CSV) and results/<profile>/summary.md.

python -m analysis.figures --config results/<p>/config.json --results results/<p> [--only figure3]
"""
import argparse
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy import stats

from dragcore.files import write_text_atomic
from analysis.plotting import MARKERS, colour, label, save_figure

from . import fits, results

EXAMPLE = (2.6, 0.2)  # the paper's worked example shape


def save(fig, out_base):
    os.makedirs(os.path.dirname(out_base), exist_ok=True)
    save_figure(fig, [f"{out_base}.pdf", f"{out_base}.png"], dpi=150, bbox_inches="tight")   # png last: make's target


def missing_note(ax, missing):
    if missing:
        txt = f"missing runs ({len(missing)}): " + ", ".join(missing[:6]) + (" ..." if len(missing) > 6 else "")
        ax.text(0.01, 0.01, txt, transform=ax.transAxes, fontsize=6, color="red", va="bottom")


def fit_table(table):
    out = []
    for shape, g in table.groupby("shape", sort=False):
        f = fits.fit_shape(g["v"].values, g["F_d"].values, g["F_d_se"].values)
        out.append(dict(shape=shape, D_f=g["D_f"].iloc[0], R_r=g["R_r"].iloc[0], n_velocities=len(g),
                        **{k: v for k, v in f.items() if not isinstance(v, list)},
                        linear_range=f.get("linear_range"), quadratic_range=f.get("quadratic_range")))
    return pd.DataFrame(out)


def fit_lines(ax, ftab, shapes, v_range, lw):
    """Eq. 2 (dashed) and Eq. 3 (dotted) of each (shape, colour) that has fits, over v_range(fit row)."""
    for shape, c in shapes:
        if shape is None or shape not in set(ftab["shape"]):
            continue
        f = ftab[ftab["shape"] == shape].iloc[0]
        if f["alpha1"] is None or (isinstance(f["alpha1"], float) and math.isnan(f["alpha1"])):
            continue
        vv = np.linspace(*v_range(f), 200)
        ax.plot(vv, f["F0"] + f["alpha1"] * vv, "--", color=c, lw=lw)
        ax.plot(vv, f["F0"] + f["alpha2"] * vv ** 2, ":", color=c, lw=lw)


def figure3(cfg, table, hist, missing, out_dir, ftab):
    D = cfg["derived"]["D"]
    window = cfg["drag"]["window_D"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8))
    vs_a = [v for v in (0.1, 1.0, 3.0) if v in cfg["drag"]["velocities"]]
    example = next((s for s, g in table.groupby("shape") if (g["D_f"].iloc[0], g["R_r"].iloc[0]) == EXAMPLE), None)
    styles = ["-", "--", ":"]
    rrs = sorted(table["R_r"].unique())
    ex_c = colour(EXAMPLE[1], rrs) if example is not None else None   # its colour in every panel
    for k, v in enumerate(vs_a):
        for shape, c in (("sphere", "black"), (example, ex_c)):
            h = hist.get((shape, v))
            if h is None:
                continue
            a.plot(h["x"] / D, h["F_d"], styles[k % 3], color=c, lw=1,
                   label=f"{'sphere' if shape == 'sphere' else label(*EXAMPLE)}, {v:g} m/s")
    a.axvspan(window[0], window[1], color="green", alpha=0.15, label="averaging window")
    a.set_xlabel("intruder displacement / D"); a.set_ylabel("F_d (N)"); a.set_title("(a) drag history")
    a.legend(fontsize=7)
    for shape, g in table.groupby("shape", sort=False):
        df, rr = g["D_f"].iloc[0], g["R_r"].iloc[0]
        b.errorbar(g["v"], g["F_d"], yerr=g["F_d_se"], fmt=MARKERS.get(df, "o"), color=colour(rr, rrs), ms=5,
                   capsize=2, label=label(df, rr))
        ns = g[~g["steady"].astype(bool)]   # still climbing over the window: an open white centre marks it
        b.plot(ns["v"], ns["F_d"], MARKERS.get(df, "o"), color="white", ms=2.5, zorder=5)
    fit_lines(b, ftab, (("sphere", "black"), (example, ex_c)), lambda f: (f["v0"], table["v"].max()), 1.0)
    b.set_xlabel("v (m/s)")
    nmin, nmax = int(table["n"].min()), int(table["n"].max())
    n_txt = f"{nmin}" if nmin == nmax else f"{nmin}-{nmax}"
    if nmin > 1:
        b.set_ylabel(f"mean F_d (N), ± SE over {n_txt} realisations")
    elif nmax > 1:       # some points have one realisation: theirs is that run's block SE
        b.set_ylabel(f"mean F_d (N), ± SE over {nmax} realisations\n(points with one: its block SE)", fontsize=8)
    else:
        b.set_ylabel("mean F_d (N), ± one run's block SE")
    b.set_title("(b) mean drag, Eq. 2 (--) and Eq. 3 (:); hollow: not steady in the window", fontsize=9)
    b.legend(fontsize=6, ncol=2)
    ins = b.inset_axes([0.12, 0.5, 0.35, 0.35])
    sub = table[(table["v"] >= 0.1) & (table["v"] <= 2.0)]
    for shape, g in sub.groupby("shape", sort=False):
        ins.errorbar(g["v"], g["F_d"], yerr=g["F_d_se"], fmt=MARKERS.get(g["D_f"].iloc[0], "o"),
                     color=colour(g["R_r"].iloc[0], rrs), ms=3)
    fit_lines(ins, ftab, (("sphere", "black"), (example, ex_c)), lambda f: (0.1, 2.0), 0.8)
    ins.set_xlim(0.05, 2.05); ins.tick_params(labelsize=6)
    missing_note(b, missing)
    fig.suptitle(f"Figure 3 - profile {cfg['profile']}", fontsize=9)
    save(fig, os.path.join(out_dir, "figure3"))
    write_text_atomic(os.path.join(out_dir, "figure3.csv"), table.to_csv(index=False))


def figure4(cfg, ftab, missing, out_dir):
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    rough = ftab[ftab["R_r"] > 0]
    sph = ftab[ftab["R_r"] == 0]
    for ax, key, lab in ((axs[0], "alpha1", "alpha_1 (N s/m)"), (axs[1], "alpha2", "alpha_2 (N s^2/m^2)")):
        for df, g in rough.groupby("D_f"):
            g = g.dropna(subset=[key]).sort_values("R_r")
            x = np.concatenate([[0.0], g["R_r"].values]) if len(sph) else g["R_r"].values
            y = np.concatenate([sph[key].values[:1], g[key].values]) if len(sph) else g[key].values
            e = np.concatenate([sph[key + "_sigma"].values[:1], g[key + "_sigma"].values]) if len(sph) else g[key + "_sigma"].values
            ax.errorbar(x, y, yerr=e, fmt=MARKERS.get(df, "o"), label=f"D_f = {df:g}", capsize=2)
            if len(x) >= 2 and np.all(np.isfinite(y)):
                p = np.polyfit(x, y, 1)
                xx = np.linspace(0, max(x), 20)
                ax.plot(xx, np.polyval(p, xx), "--", lw=0.8)
        ax.set_xlabel("R_r"); ax.set_ylabel(lab); ax.legend(fontsize=7)
    missing_note(axs[0], missing)
    fig.suptitle(f"Figure 4 - profile {cfg['profile']} (R_r = 0 is the sphere)", fontsize=9)
    save(fig, os.path.join(out_dir, "figure4"))
    write_text_atomic(os.path.join(out_dir, "figure4.csv"), ftab.to_csv(index=False))


def cd_table(cfg, table):
    rho, phi, g = cfg["material"]["density"], cfg["bed"]["phi"], cfg["gravity"]
    R = cfg["derived"]["R_eq"]
    t = table.copy()
    t["C_d"] = fits.drag_coefficient(t["F_d"], t["v"], t["A_p"].astype(float), rho, phi)
    t["Fr"] = fits.froude(t["v"], g, R)
    return t


def figure5(cfg, table, missing, out_dir):
    t = cd_table(cfg, table)
    rrs = sorted(t["R_r"].unique())
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for shape, g in t.groupby("shape", sort=False):
        ax.loglog(g["Fr"], g["C_d"], MARKERS.get(g["D_f"].iloc[0], "o"), color=colour(g["R_r"].iloc[0], rrs),
                  label=label(g["D_f"].iloc[0], g["R_r"].iloc[0]))
    ax.set_xlabel("Fr = 2 v / sqrt(g R)"); ax.set_ylabel("C_d = F_d / (0.5 rho phi v^2 A_p)")
    ins = ax.inset_axes([0.55, 0.55, 0.4, 0.4])
    sub = t[(t["Fr"] >= 10) & (t["Fr"] <= 100)]
    for shape, g in sub.groupby("shape", sort=False):
        ins.plot(g["Fr"], g["C_d"], MARKERS.get(g["D_f"].iloc[0], "o"), color=colour(g["R_r"].iloc[0], rrs), ms=3)
    ins.set_xscale("log"); ins.set_xlim(10, 100); ins.tick_params(labelsize=6)
    ax.legend(fontsize=6, loc="lower left")
    missing_note(ax, missing)
    fig.suptitle(f"Figure 5 - profile {cfg['profile']}", fontsize=9)
    save(fig, os.path.join(out_dir, "figure5"))
    write_text_atomic(os.path.join(out_dir, "figure5.csv"), t.to_csv(index=False))
    return t


def summary(cfg, table, ftab, cdt, missing, path):
    """The paper's claims, each checked in numbers on this profile."""
    L = [f"# Summary - profile `{cfg['profile']}`", ""]
    L.append(f"Runs: {int(table['n'].sum())} finished ({len(table)} points), {len(missing)} missing"
             + (f" ({', '.join(missing)})" if missing else "") + ".")
    L.append(f"F_0 is taken at the profile's lowest velocity, {min(cfg['drag']['velocities']):g} m/s (the paper: 0.01 m/s).")
    ns = table[~table["steady"].astype(bool)]
    L.append(f"Steady window: {len(table) - len(ns)} of {len(table)} points steady (every realisation); not steady (a realisation's F_d changes by more than "
             f"10 % over the window at more than 3 SE of its trend, hollow in Figure 3): "
             + (", ".join(f"{r.shape} v={r.v:g} ({r.trend_rel:+.0%})" for r in ns.itertuples()) or "none") + ".")
    nmin = int(table["n"].min())
    if nmin > 1:
        L.append(f"Each point is the mean over {nmin}-{int(table['n'].max())} realisations (the bed shifted periodically); "
                 "error bars and fit weights are the standard error over them (runs: figures/runs.csv)"
                 + (f", which has {nmin - 1} degree(s) of freedom: a 95 % interval is "
                    f"± {stats.t.ppf(0.975, nmin - 1):.1f} SE." if nmin < 6 else "."))
        L.append(spread_line(table))
    elif int(table["n"].max()) > 1:
        many = table[table["n"] > 1]
        L.append(f"{len(many)} of {len(table)} points are means over {int(many['n'].min())}-{int(many['n'].max())} "
                 "realisations (the bed shifted periodically; error bar and fit weight: the SE over them, with "
                 f"{int(many['n'].min()) - 1} degree(s) of freedom at the least); the other {len(table) - len(many)} have one "
                 "run, whose block SE understates the realisation spread (runs: figures/runs.csv).")
        L.append(spread_line(table))
    else:
        L.append("Points with one realisation carry that run's block standard error, which understates the realisation "
                 "spread several times on the small beds (docs/convergence.md): set drag.shifts_x_dp for more.")
    L.append("")
    L.append("| claim (paper) | this profile | agrees? |")
    L.append("|---|---|---|")

    def yn(b):
        return "n/a" if b is None else ("yes" if b else "**no**")
    splits = ftab["v_split"].dropna()
    trans = None if splits.empty else bool(np.all((splits >= 0.5) & (splits <= 2.0)))
    L.append(f"| linear then quadratic, transition near 1 m/s | automatic split at v = {', '.join(f'{s:g}' for s in splits)} m/s | {yn(trans)} (0.5-2 m/s) |")
    r2 = pd.concat([ftab["R2_lin"], ftab["R2_quad"]]).dropna()
    L.append(f"| R^2 > 0.98 in all fits | min R^2 = {r2.min():.3f} over {len(r2)} fits | {yn(None if r2.empty else bool(r2.min() > 0.98))} |" if not r2.empty else "| R^2 > 0.98 | no fits | n/a |")
    rough = ftab[ftab["R_r"] > 0].dropna(subset=["alpha1", "alpha2"])
    for key in ("alpha1", "alpha2"):
        slopes = []
        for df, g in rough.groupby("D_f"):
            s = ftab[ftab["R_r"] == 0]
            x = np.concatenate([[0.0], g["R_r"]]) if len(s) else g["R_r"].values
            y = np.concatenate([s[key].values[:1], g[key]]) if len(s) else g[key].values
            if len(x) >= 2:
                slopes.append(np.polyfit(x, y, 1)[0])
        ok = None if not slopes else bool(all(s > 0 for s in slopes))
        L.append(f"| {key} rises with R_r | slopes d{key}/dR_r per D_f: {', '.join(f'{s:.3g}' for s in slopes) or 'n/a'} | {yn(ok)} |")
    L.append(rr_over_df_row(ftab, yn))
    lo = cdt[cdt["Fr"] < 10].sort_values("Fr")
    hi = cdt[cdt["Fr"] >= 10]
    fall = None
    if len(lo) >= 2:
        fall = bool(all(g.sort_values("Fr")["C_d"].is_monotonic_decreasing for _, g in lo.groupby("shape") if len(g) >= 2))
    L.append(shape_effect_row(table, yn))
    L.append(f"| C_d falls at low Fr | C_d decreasing below Fr = 10 for every shape: {fall} | {yn(fall)} |")
    L.append(cd_levels_row(cdt, yn))
    if len(table["shape"].unique()) >= 2 and len(lo) and len(hi):
        rel_lo = lo.groupby("v")["C_d"].agg(lambda c: c.std() / c.mean()).mean()
        rel_hi = hi.groupby("v")["C_d"].agg(lambda c: c.std() / c.mean()).mean()
        L.append(f"| shape effect larger in the inertial regime | relative spread of C_d across shapes: {rel_lo:.3g} (Fr < 10) vs {rel_hi:.3g} (Fr >= 10) | {yn(bool(rel_hi > rel_lo))} |")
    L.append("")
    cost = shape_effect_cost(table)
    if cost:
        L += [cost, ""]
    L.append("Fits (Eq. 2 / Eq. 3, weighted, F_0 fixed):")
    L.append("")
    L.append(ftab[["shape", "F0", "v_split", "alpha1", "alpha1_sigma", "R2_lin", "alpha2", "alpha2_sigma", "R2_quad"]]
             .to_markdown(index=False) if hasattr(ftab, "to_markdown") and _has_tabulate() else ftab.to_string(index=False))
    write_text_atomic(path, "\n".join(L) + "\n")


def span_effects(ftab, key="alpha2"):
    """The grid's R_r effect and D_f effect on a fitted prefactor, each over the grid's own span:
    (ΔR_r, its σ, ΔD_f, its σ, R_r span, D_f span). ΔR_r is the mean over the grid's D_f of
    key(R_r max) - key(R_r min) at that D_f, ΔD_f the mean over its R_r of key(D_f max) - key(D_f min);
    σ from the fits' own uncertainties. None without two D_f and two R_r among the rough shapes."""
    g = ftab[ftab["R_r"] > 0].dropna(subset=[key, key + "_sigma"])
    if g["D_f"].nunique() < 2 or g["R_r"].nunique() < 2:
        return None
    val = g.groupby(["D_f", "R_r"])[key].mean()
    var = g.groupby(["D_f", "R_r"])[key + "_sigma"].apply(lambda x: float((x ** 2).mean()))
    dfs, rrs = sorted(g["D_f"].unique()), sorted(g["R_r"].unique())

    def mean_diff(pairs):
        pairs = [(a, b) for a, b in pairs if a in val.index and b in val.index]
        if not pairs:
            return math.nan, math.nan
        d = np.mean([val[b] - val[a] for a, b in pairs])
        return float(d), math.sqrt(sum(var[a] + var[b] for a, b in pairs)) / len(pairs)
    d_rr, s_rr = mean_diff([((df, rrs[0]), (df, rrs[-1])) for df in dfs])
    d_df, s_df = mean_diff([((dfs[0], rr), (dfs[-1], rr)) for rr in rrs])
    return d_rr, s_rr, d_df, s_df, (rrs[0], rrs[-1]), (dfs[0], dfs[-1])


def rr_over_df_row(ftab, yn):
    """The abstract's claim: the inertial prefactor is more strongly influenced by R_r than by D_f
    (over the grid's spans). yes when |ΔR_r| - |ΔD_f| exceeds 2 combined σ, no when the reverse
    does, else unresolved."""
    claim = "| alpha2 depends more on R_r than on D_f (over the grid's spans) |"
    e = span_effects(ftab)
    if e is None:
        return f"{claim} needs two D_f and two R_r among the rough shapes | n/a |"
    d_rr, s_rr, d_df, s_df, (r0, r1), (f0, f1) = e
    if not (math.isfinite(d_rr) and math.isfinite(d_df)):
        return f"{claim} the grid lacks a corner | n/a |"
    gap, sig = abs(d_rr) - abs(d_df), math.hypot(s_rr, s_df)
    verdict = yn(True) if gap > 2 * sig else (yn(False) if -gap > 2 * sig else "unresolved")
    return (f"{claim} R_r {r0:g} -> {r1:g}: {d_rr:+.3g} ± {s_rr:.2g}; D_f {f0:g} -> {f1:g}: {d_df:+.3g} ± {s_df:.2g} "
            f"(|ΔR_r| - |ΔD_f| = {gap:+.3g} ± {sig:.2g}) | {verdict} |")


def spread_line(table):
    """How far one run's block SE understates the spread over realisations, point by point."""
    t = table[table["n"] > 1]
    ratio = (t["F_d_sd"] / t["F_d_block_se"]).replace([np.inf, -np.inf], np.nan).dropna()
    if ratio.empty:
        return "Spread over realisations: no point with two or more."
    return (f"Spread over realisations against one run's block SE: the SD over realisations is "
            f"{ratio.median():.2g}× the runs' block SE (median over {len(ratio)} points; range "
            f"{ratio.min():.2g}–{ratio.max():.2g}×); F_d moves by {(t['F_d_sd'] / t['F_d']).median():.0%} "
            f"(median SD / mean) between realisations.")


def shape_effect_cost(table):
    """What resolving the shape effect would take, point by point, at the measured difference and
    spread: the SE over realisations falls as 1/sqrt(n), so 3 combined SE need n (3 / z)^2
    realisations (an estimate: difference and spread are themselves read off few realisations),
    at the point's measured wall time per run.
    None when no common point has its SE over two or more realisations on both sides."""
    ex = table[(table["D_f"] == EXAMPLE[0]) & (table["R_r"] == EXAMPLE[1])].set_index("v")
    sp = table[table["shape"] == "sphere"].set_index("v")
    parts = []
    for v in sorted(set(ex.index) & set(sp.index)):
        a, b = ex.loc[v], sp.loc[v]
        if min(a["n"], b["n"]) < 2 or a["se_kind"] != "realisations" or b["se_kind"] != "realisations":
            continue
        n = int(min(a["n"], b["n"]))
        z = (a["F_d"] - b["F_d"]) / math.hypot(a["F_d_se"], b["F_d_se"])
        if z >= 3:
            parts.append(f"{v:g} m/s resolved with {n}")
        elif z <= 0:
            parts.append(f"{v:g} m/s none (the measured difference is not positive)")
        else:
            need = math.ceil(n * (3 / z) ** 2)
            # both shapes' runs at this point's measured mean wall time per run
            hours = need * (a["wall_time_s"] + b["wall_time_s"]) / 3600
            parts.append(f"{v:g} m/s ≈ {need} (≈ {hours:,.0f} h of run time for the two shapes)" if hours >= 10 else
                         f"{v:g} m/s ≈ {need} (≈ {hours:.1f} h of run time for the two shapes)")
    if not parts:
        return None
    return ("Realisations a point would need to resolve the shape effect (> 3 combined SE) at the measured "
            "difference and spread, n (3 / z)^2: " + ", ".join(parts) + ".")


def cd_levels_row(cdt, yn):
    """The plateau test: d ln C_d / d ln Fr between neighbouring points above Fr 10, within the
    quadratic claim's band (fits.cd_levels)."""
    slopes, ok = fits.cd_levels(cdt)
    if ok is None:
        return f"| C_d levels above Fr ~ {fits.CD_LEVEL_FR:g} | fewer than two points of a shape above Fr = {fits.CD_LEVEL_FR:g} | n/a |"
    txt = ", ".join(f"{s} Fr {a:.3g}-{b:.3g}: {x:+.2f}" for s, a, b, x in slopes)
    return (f"| C_d levels above Fr ~ {fits.CD_LEVEL_FR:g} | d ln C_d / d ln Fr (0 level, -1 where F_d is linear in v): {txt} "
            f"| {yn(ok)} (±{fits.CD_LEVEL_BAND:g}) |")


def shape_effect_row(table, yn):
    """The resolution test: the sphere and D_f 2.6 / R_r 0.2 apart by more than 3 combined SE
    at every velocity both have."""
    ex = table[(table["D_f"] == EXAMPLE[0]) & (table["R_r"] == EXAMPLE[1])].set_index("v")
    sp = table[table["shape"] == "sphere"].set_index("v")
    vs = sorted(set(ex.index) & set(sp.index))
    if not vs:
        return "| shape effect resolved (sphere vs D_f 2.6, R_r 0.2 apart by > 3 combined SE) | no common velocities | n/a |"
    z = [(ex.F_d[v] - sp.F_d[v]) / math.hypot(ex.F_d_se[v], sp.F_d_se[v]) for v in vs]
    txt = ", ".join(f"{v:g} m/s: {ex.F_d[v] - sp.F_d[v]:+.3g} N ({zz:+.1f} SE)" for v, zz in zip(vs, z))
    return f"| the rough shape drags more than the sphere, resolved (> 3 combined SE) at every velocity | {txt} | {yn(bool(all(zz > 3 for zz in z)))} |"


def _has_tabulate():
    try:
        import tabulate  # noqa: F401
        return True
    except ImportError:
        return False


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True); ap.add_argument("--results", required=True)
    ap.add_argument("--only", choices=["figure3", "figure4", "figure5"])
    a = ap.parse_args(argv)
    with open(a.config) as fh:
        cfg = json.load(fh)
    runs, hist, missing = results.load(cfg, a.results)
    if runs.empty:
        print(f"error: no finished runs under {a.results}/runs (missing: {len(missing)})", file=sys.stderr)
        return 2
    table = results.aggregate(runs)   # a point: the mean over its realisations, their SE its error bar
    out = os.path.join(a.results, "figures")
    os.makedirs(out, exist_ok=True)
    write_text_atomic(os.path.join(out, "runs.csv"), runs.to_csv(index=False))
    ftab = fit_table(table)
    if a.only in (None, "figure3"):
        figure3(cfg, table, hist, missing, out, ftab)
    if a.only in (None, "figure4"):
        figure4(cfg, ftab, missing, out)
    if a.only in (None, "figure5"):
        cdt = figure5(cfg, table, missing, out)
    if a.only is None:
        summary(cfg, table, ftab, cdt, missing, os.path.join(a.results, "summary.md"))
    if missing:
        print(f"warning: {len(missing)} runs missing: {', '.join(missing)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
