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

from analysis.plotting import MARKERS, colour, label, save_figure
from dragcore.bands import for_velocity
from dragcore.files import write_text_atomic

from . import claims, fits, results

EXAMPLE = claims.EXAMPLE


def save(fig, out_base):
    os.makedirs(os.path.dirname(out_base), exist_ok=True)
    save_figure(fig, [f"{out_base}.pdf", f"{out_base}.png"], dpi=150, bbox_inches="tight")   # png last: make's target


def missing_note(ax, missing):
    if missing:
        # two names at most: a sweep in progress misses most of its runs, and the list is keep.json's
        txt = f"missing runs ({len(missing)}): " + ", ".join(missing[:2]) + (" ..." if len(missing) > 2 else "")
        ax.text(0.01, 0.01, txt, transform=ax.transAxes, fontsize=6, color="red", va="bottom")


def fit_table(table):
    out = []
    for shape, g in table.groupby("shape", sort=False):
        f = fits.fit_shape(g["v"].values, g["F_d"].values, g["F_d_se"].values)
        out.append(dict(shape=shape, D_f=g["D_f"].iloc[0], R_r=g["R_r"].iloc[0], n_velocities=len(g),
                        **{k: v for k, v in f.items() if not isinstance(v, list)},
                        linear_range=f.get("linear_range"), quadratic_range=f.get("quadratic_range")))
    return pd.DataFrame(out)


def common_fit_table(table):
    """Every shape fitted over the same velocities, for the verdicts that compare their prefactors:
    the velocities every shape has (among the points given: the steady ones), F_0 the lowest of
    them, Eq. 2 and Eq. 3 split at one velocity for all (fits.common_split). Empty columns when the
    shapes share fewer than three velocities."""
    common = set.intersection(*[set(g["v"]) for _, g in table.groupby("shape")]) if len(table) else set()
    sub = table[table["v"].isin(common)]
    groups = list(sub.groupby("shape", sort=False))
    split = fits.common_split([(g["v"].values, g["F_d"].values, g["F_d_se"].values) for _, g in groups]) if len(common) >= 3 else None
    out = []
    for shape, g in table.groupby("shape", sort=False):
        gg = sub[sub["shape"] == shape]
        f = fits.fit_at_split(gg["v"].values, gg["F_d"].values, gg["F_d_se"].values, split) if split is not None else {
            "F0": None, "F0_se": None, "v0": None, "v_split": None, "alpha1": None, "alpha1_sigma": None, "R2_lin": None,
            "alpha2": None, "alpha2_sigma": None, "R2_quad": None}
        out.append(dict(shape=shape, D_f=g["D_f"].iloc[0], R_r=g["R_r"].iloc[0], n_velocities=len(gg),
                        common_velocities=" ".join(f"{v:g}" for v in sorted(common)), **f))
    t = pd.DataFrame(out)
    for c in ("alpha1", "alpha1_sigma", "alpha2", "alpha2_sigma"):
        t[c] = pd.to_numeric(t[c], errors="coerce")
    return t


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
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8))
    example = next((s for s, g in table.groupby("shape") if (g["D_f"].iloc[0], g["R_r"].iloc[0]) == EXAMPLE), None)
    # the paper's panel (a) velocities; a sweep still running draws the ones it has so far
    have = sorted({v for s, v in hist if s in ("sphere", example)})
    vs_a = [v for v in (0.1, 1.0, 3.0) if v in cfg["drag"]["velocities"] and v in have] or have[:3]
    windows = {tuple(for_velocity(cfg, v)["drag"]["window_D"]) for v in vs_a} or {tuple(cfg["drag"]["window_D"])}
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
    for i, window in enumerate(sorted(windows)):      # one per velocity band drawn
        a.axvspan(window[0], window[1], color="green", alpha=0.15 / len(windows), label=None if i else "averaging window")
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
    if table["v"].max() > 2.0:   # the zoom on 0.1-2 m/s, only where the panel reaches beyond it (else it hides points)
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


def figure4(cfg, ctab, missing, out_dir):
    """alpha1 and alpha2 against R_r per D_f (the sphere at R_r = 0), fitted over the velocities every
    shape shares at one split (common_fit_table), with the weighted line the verdict tests."""
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, lab in ((axs[0], "alpha1", "alpha_1 (N s/m)"), (axs[1], "alpha2", "alpha_2 (N s^2/m^2)")):
        for df, b, sb, _ in claims.alpha_slopes(ctab, key):
            sph = ctab[ctab["R_r"] == 0].dropna(subset=[key]).head(1)
            g = pd.concat([sph, ctab[(ctab["D_f"] == df) & (ctab["R_r"] > 0)].dropna(subset=[key])]).sort_values("R_r")
            ax.errorbar(g["R_r"], g[key], yerr=g[key + "_sigma"], fmt=MARKERS.get(df, "o"), capsize=2,
                        label=f"D_f = {df:g}: slope {b:.3g} ± {sb:.2g}")
            w = 1 / g[key + "_sigma"] ** 2
            xm, ym = float((w * g["R_r"]).sum() / w.sum()), float((w * g[key]).sum() / w.sum())
            xx = np.linspace(0, g["R_r"].max(), 20)
            ax.plot(xx, ym + b * (xx - xm), "--", lw=0.8)
        ax.set_xlabel("R_r"); ax.set_ylabel(lab)
        if ax.get_legend_handles_labels()[0]:        # nothing fitted: no legend to draw
            ax.legend(fontsize=7)
    common = ctab["common_velocities"].iloc[0] if len(ctab) else ""
    if not ctab["alpha1"].notna().any():
        axs[0].text(0.5, 0.5, f"no common fit: the shapes share\nsteady points at {common or 'no'} m/s only",
                    ha="center", va="center", transform=axs[0].transAxes, fontsize=8)
    missing_note(axs[0], missing)
    fig.suptitle(f"Figure 4 - profile {cfg['profile']} (R_r = 0 is the sphere; fits over {common or 'no common'} m/s)", fontsize=9)
    save(fig, os.path.join(out_dir, "figure4"))
    write_text_atomic(os.path.join(out_dir, "figure4.csv"), ctab.to_csv(index=False))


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
        ns = g[~g["steady"].astype(bool)]   # not steady: left out of the verdicts, hollow
        ax.plot(ns["Fr"], ns["C_d"], MARKERS.get(g["D_f"].iloc[0], "o"), color="white", ms=2.5, zorder=5)
    ax.set_xlabel("Fr = 2 v / sqrt(g R)"); ax.set_ylabel("C_d = F_d / (0.5 rho phi v^2 A_p)")
    ax.set_title("hollow: not steady in the window (left out of the verdicts)", fontsize=8)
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


def summary(cfg, table, ftab, ctab, cdt, missing, path, include_transients=False):
    """The paper's claims, each judged on this profile by a statistic ± SE under a stated rule
    (analysis.claims). table, ftab, ctab and cdt hold the points the verdicts use (the steady ones
    unless include_transients); the points left out are listed."""
    full = table
    used, left_out = claims.steady_points(table, include_transients)
    L = [f"# Summary - profile `{cfg['profile']}`", ""]
    L.append(f"Runs: {int(full['n'].sum())} finished ({len(full)} points), {len(missing)} missing"
             + (f" ({', '.join(missing)})" if missing else "") + ".")
    L.append(f"F_0 is taken at the lowest velocity a fit uses (the profile's lowest is {min(cfg['drag']['velocities']):g} m/s; "
             "the paper's 0.01 m/s).")
    L.append(f"Steady window: {len(used) if not include_transients else len(full) - int((~full['steady'].astype(bool)).sum())} "
             f"of {len(full)} points steady (every realisation).")
    L.append("Points that failed it enter the fits and verdicts (--include-transients): "
             + (", ".join(f"{r.shape} {r.v:g} m/s ({r.trend_rel:+.0%})" for r in full[~full['steady'].astype(bool)].itertuples()) or "none")
             + "." if include_transients else claims.left_out_line(left_out))
    nmin = int(full["n"].min())
    if nmin > 1:
        nmax = int(full["n"].max())
        L.append(f"Each point is the mean over {nmin if nmin == nmax else f'{nmin}-{nmax}'} realisations (the bed shifted periodically); "
                 "error bars and fit weights are the standard error over them (runs: figures/runs.csv)"
                 + (f", which has {nmin - 1} degree(s) of freedom: a 95 % interval is "
                    f"± {stats.t.ppf(0.975, nmin - 1):.1f} SE." if nmin < 6 else "."))
        L.append(spread_line(full))
    elif int(full["n"].max()) > 1:
        many = full[full["n"] > 1]
        L.append(f"{len(many)} of {len(full)} points are means over {int(many['n'].min())}-{int(many['n'].max())} "
                 "realisations (the bed shifted periodically; error bar and fit weight: the SE over them, with "
                 f"{int(many['n'].min()) - 1} degree(s) of freedom at the least); the other {len(full) - len(many)} have one "
                 "run, whose block SE understates the realisation spread (runs: figures/runs.csv).")
        L.append(spread_line(full))
    else:
        L.append("Points with one realisation carry that run's block standard error, which understates the realisation "
                 "spread several times on the small beds (docs/convergence.md): set drag.shifts_x_dp for more.")
    common = ctab["common_velocities"].iloc[0] if len(ctab) else ""
    L.append(f"Prefactors are compared over the velocities every shape has among the points used ({common or 'none'} m/s), "
             f"split at one velocity for all ({ctab['v_split'].dropna().iloc[0]:g} m/s)." if len(ctab) and ctab["v_split"].notna().any()
             else "Prefactors are not compared: the shapes share fewer than three velocities among the points used "
                  f"({common or 'none'} m/s).")
    L += ["", "| claim (paper) | this profile | agrees? (rule) |", "|---|---|---|",
          claims.transition_row(ftab), claims.r2_row(ftab),
          claims.alpha_rises_row(ctab, "alpha1"), claims.alpha_rises_row(ctab, "alpha2"),
          claims.rr_over_df_row(ctab),
          claims.shape_effect_row(used, None if include_transients else left_out),
          claims.cd_falls_row(cdt), claims.cd_levels_row(cdt)]
    if len(used["shape"].unique()) >= 2:
        L.append(claims.inertial_row(cdt))
    L.append("")
    cost = shape_effect_cost(used)
    if cost:
        L += [cost, ""]
    L.append("Fits (Eq. 2 / Eq. 3, weighted, F_0 fixed), each shape at its own automatic split:")
    L.append("")
    cols = ["shape", "F0", "v_split", "alpha1", "alpha1_sigma", "R2_lin", "alpha2", "alpha2_sigma", "R2_quad"]
    L.append(ftab[cols].to_markdown(index=False) if _has_tabulate() else ftab[cols].to_string(index=False))
    L += ["", "Fits over the common velocities at the common split (what the prefactor verdicts compare):", ""]
    L.append(ctab[cols].to_markdown(index=False) if _has_tabulate() else ctab[cols].to_string(index=False))
    write_text_atomic(path, "\n".join(L) + "\n")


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
    ap.add_argument("--include-transients", action="store_true",
                    help="let points that fail the steadiness test enter the fits and verdicts (the summary says so)")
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
    used, _ = claims.steady_points(table, a.include_transients)   # what the fits and verdicts may use
    ftab, ctab = fit_table(used), common_fit_table(used)
    if a.only in (None, "figure3"):
        figure3(cfg, table, hist, missing, out, ftab)
    if a.only in (None, "figure4"):
        figure4(cfg, ctab, missing, out)
    if a.only in (None, "figure5"):
        figure5(cfg, table, missing, out)
    if a.only is None:
        summary(cfg, table, ftab, ctab, cd_table(cfg, used), missing, os.path.join(a.results, "summary.md"), a.include_transients)
    if missing:
        print(f"warning: {len(missing)} runs missing: {', '.join(missing)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
