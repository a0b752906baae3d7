"""The paper's claims in the paper's own scene, from the kept LIGGGHTS reference studies.

    python -m studies.paperscene --from reference/paper_sphere_norolldamp [--from DIR ...] [--long CSV ...] [--out DIR]

Each DIR is a kept reference study (studies/paperbox.py --keep: study.yaml, summary.csv, runs.csv):
the paper's box (60 x 50 x 30 d_p, fixed layers, Table 1, dt 1e-7 s) for one shape. From their
points: F_d(v) with its error bars; the Eq. 3 fit above 1 m/s with F_0 the 1 m/s point (the
scene has no point below it: stated as such), its R^2 and the local exponent d ln(F_d - F_0) / d ln v
between neighbouring velocities (2 in a quadratic regime); C_d against Fr; the shape effect at each
common velocity in combined SE; the box's layer loads over p Lx Ly where the runs recorded them.
Written to --out (default results/paper/paperscene/): summary.md, whose claims table has the form
and claim texts of analysis.figures' summary.md (so that `python -m studies.scenes` sets it beside
the default's and the held scene's), paperscene.csv and paperscene.png.

--long: a steady-start summary (studies/steadystart.py's summary.csv) of longer runs of the same
points. Each point it covers gets its early window (the study's) and its steady window (where the
rule found one, or "not steady within X D") in a table, and the claims are judged a second time with
each such point's steady window in place of its early one (the others as before, said so).
"""
import json
import math
import os
import sys

import numpy as np
import pandas as pd
import yaml

from analysis import claims, fits
from analysis.config import ConfigError, resolve, results_root
from analysis.plotting import save_figure, shape_style
from dragcore.names import parse_shape_name
from studies import skeleton

F0_AT = 1.0      # m/s: the scene's slowest point, F_0 of Eq. 3


def projected_area(shape, cfg, study_dir):
    """A_p of the shape: pi R_eq^2 for the sphere, else its sidecar's (kept with the study, the
    reference's own mesh, or the profile's `make shapes`)."""
    if shape == "sphere":
        return math.pi * cfg["derived"]["R_eq"] ** 2
    study_name = os.path.basename(os.path.normpath(study_dir))
    for d in (os.path.join(study_dir, "shapes"), os.path.join(results_root(), "paper", "paperbox", study_name, "shapes"),
              os.path.join(results_root(), "paper", "shapes")):
        if os.path.isdir(d):
            for f in sorted(os.listdir(d)):
                if f.startswith(shape) and f.endswith(".json"):
                    side = json.load(open(os.path.join(d, f)))
                    if side.get("A_p"):
                        return float(side["A_p"])
    sys.exit(f"error: no A_p for shape {shape!r}: make shapes PROFILE=paper writes its sidecar")


def load_study(d):
    for f in ("study.yaml", "summary.csv", "runs.csv"):
        if not os.path.isfile(os.path.join(d, f)):
            sys.exit(f"error: {d} is not a kept reference study (no {f}; studies.paperbox --keep writes it)")
    study = yaml.safe_load(open(os.path.join(d, "study.yaml")))
    try:
        cfg = resolve(study["profile"], overrides=study.get("overrides"))
    except ConfigError as e:
        sys.exit(f"error: {d}/study.yaml: {e}")
    shape = study.get("shape", "sphere")
    t = pd.read_csv(os.path.join(d, "summary.csv"))
    runs = pd.read_csv(os.path.join(d, "runs.csv"))     # per run: studies.paperbox's collect (box, trend, block SE)
    A_p = projected_area(shape, cfg, d)
    rows = []
    for r in t.itertuples():
        g = runs[np.isclose(runs.velocity, r.velocity)]
        # the spread of F_d between realisations against one run's block SE (how much a lone run's
        # error bar understates); the box over the realisations that recorded it (NaN before it was)
        spread = float(g.F_d.std(ddof=1) / g.F_d_block_se.mean()) if len(g) > 1 else math.nan
        rows.append({"shape": shape, "D_f": parse_shape_name(shape)[0], "R_r": parse_shape_name(shape)[1] or 0.0,
                     "v": float(r.velocity), "n": int(r.n), "F_d": float(r.F_d), "F_d_se": float(r.F_d_se),
                     "se_kind": r.se_kind, "steady": int(r.not_steady) == 0, "not_steady": int(r.not_steady), "A_p": A_p,
                     "wall_time_s": float(r.wall_time_s), "study": study["name"],
                     "sd_over_block_se": spread, "trends": ", ".join(f"{x:+.0%}" for x in g.trend_rel),
                     **{k: float(g[k].mean()) if g[k].notna().any() else math.nan
                        for k in ("F_top_over_pA", "F_bottom_over_pA")}})
    return cfg, pd.DataFrame(rows).sort_values("v")


def claims_table(t, left_out):
    """The claims table over the points t (analysis.claims' rules; left_out: the points set aside)."""
    L = ["| claim (paper) | this profile | agrees? (rule) |", "|---|---|---|",
         claims.row("transition", "no point below 1 m/s in this scene", claims.Verdict("n/a", ""))]
    fitted = [(s, f) for s, gg in t.groupby("shape", sort=False) for f in [fits.eq3_from(gg, F0_AT)] if f]
    rule = f"every fit's R^2 above {claims.R2_MIN:g}, the paper's threshold; R^2 is a goodness of fit, no SE"
    if fitted:
        L.append(claims.row("r2", f"Eq. 3 above {F0_AT:g} m/s: " + ", ".join(f"{s} R^2 = {f[2]:.3f}" for s, f in fitted),
                            claims.Verdict("yes" if min(f[2] for _, f in fitted) > claims.R2_MIN else "no", rule)))
    else:
        L.append(claims.row("r2", f"no shape with its {F0_AT:g} m/s point and two points above it", claims.Verdict("n/a", rule)))
    L.append(claims.quad_row(t, F0_AT))
    L.append(claims.shape_effect_row(t, left_out))
    L.append(claims.cd_levels_row(t))
    return L


def long_points(long_csvs):
    """One row per (shape, v) of the longest run in the steady-start summaries; empty without any."""
    if not long_csvs:
        return pd.DataFrame()
    lt = pd.concat([pd.read_csv(f) for f in long_csvs], ignore_index=True)
    return lt.sort_values("travel_D").groupby(["shape", "v"], as_index=False).last()


def long_section(t, lt):
    """The early and steady windows of the points with a long run, and the claims judged with the
    steady windows in their place."""
    L = ["", claims.LONG_HEADER, "",
         "Steady start by dragcore/steadystart.py's rule (two consecutive 1 D windows agreeing within 2 combined block "
         "SE and 5 %, and the rest of the run passing the steadiness test); the steady window runs from there to the end "
         "of the run.", "",
         "| shape | v (m/s) | run | travel (D) | early window (D) | F_d early (N) | steady from (D) | F_d steady (N) | "
         "steady / early − 1 | F_top / p Lx Ly, steady |", "|---|---|---|---|---|---|---|---|---|---|"]
    steady_t = t.copy()
    swapped = []
    have = {(r.shape, round(float(r.v), 9)) for r in lt.itertuples()}
    for r in t.itertuples():   # every point without a long run: its early window only
        if (r.shape, round(float(r.v), 9)) not in have:
            L.append(f"| {r.shape} | {r.v:g} | (no long run) | – | the study's | {r.F_d:.4g} ± {r.F_d_se:.2g} | not measured | – | – | – |")
    for r in lt.itertuples():
        if math.isnan(r.start_D):
            st = f"not steady within {r.travel_D:.3g} D"
            if math.isfinite(getattr(r, "F_last_D", math.nan)):
                st += (f" (its last 1 D: {r.F_last_D:.4g} ± {r.se_last_D:.2g} N, {100 * (r.F_last_D / r.F_early - 1):+.0f} % on the "
                       f"early window; the top layer at {r.F_top_over_pA_last_D:.3g} × p Lx Ly)")
            L.append(f"| {r.shape} | {r.v:g} | {r.run} | {r.travel_D:.3g} | {r.early_window_D} | {r.F_early:.4g} ± {r.se_early:.2g} | "
                     f"{st} | – | – | – |")
            continue
        L.append(f"| {r.shape} | {r.v:g} | {r.run} | {r.travel_D:.3g} | {r.early_window_D} | {r.F_early:.4g} ± {r.se_early:.2g} | "
                 f"{r.start_D:.3g} | {r.F_steady:.4g} ± {r.se_steady:.2g} | {100 * r.steady_over_early:+.1f} % | "
                 f"{r.F_top_over_pA_steady:.3g} |".replace("nan", "–"))
        at = (steady_t["shape"] == r.shape) & np.isclose(steady_t["v"], r.v)
        if at.any():
            steady_t.loc[at, ["F_d", "F_d_se", "n", "se_kind", "steady", "not_steady", "trends"]] = \
                [r.F_steady, r.se_steady, 1, "steady window block SE", True, 0, "steady window"]
            swapped.append(f"{r.shape} {r.v:g} m/s")
    if swapped:
        used, left_out = claims.steady_points(steady_t)
        L += ["", f"{claims.STEADY_CLAIMS} " + ", ".join(swapped)
              + " (every other point on its early window, as above; one run's block SE there):", "",
              claims.left_out_line(left_out), ""]
        L += claims_table(used, left_out)
    return L


def summary(cfg, t, studies, long_t=None):
    rho, phi, g = cfg["material"]["density"], cfg["bed"]["phi"], cfg["gravity"]
    t = t.copy()
    t["C_d"] = fits.drag_coefficient(t.F_d, t.v, t.A_p, rho, phi)
    t["Fr"] = fits.froude(t.v, g, cfg["derived"]["R_eq"])
    L = ["# Summary - the paper's scene (LIGGGHTS, kept references)", "",
         "Studies: " + ", ".join(f"`{s}`" for s in studies) + ". The paper's box (60 x 50 x 30 d_p, top and bottom "
         "layers fixed, Table 1, dt 1e-7 s), the law without the rolling dashpot (Eq. 1's beta_r has no value in "
         f"the paper). F_0 of Eq. 3 is the {F0_AT:g} m/s point: this scene has no point below it, so Eq. 2 and the "
         "linear range are not measured here.", ""]
    one = t[t.n < 2]
    L.append(f"{len(one)} of {len(t)} points have one realisation: their error bar is that run's block SE, which "
             "understates the spread between realisations (several times on the small beds, docs/convergence.md).")
    many = t[t.n >= 2]
    if len(many):
        L.append("Where two or more realisations were run, their SD over one run's block SE (mean of theirs): " + ", ".join(
            f"{r.shape} {r.v:g} m/s {r.sd_over_block_se:.2g} (n = {r.n})" for r in many.itertuples()) + ".")
    used, left_out = claims.steady_points(t)
    L += ["", claims.left_out_line(left_out), ""]
    L += claims_table(used, left_out)
    L += ["", "The same claims with the points that fail the steadiness test included (--include-transients: these "
          "verdicts rest on windows the drag falls through, so they are not this scene's steady state):", ""]
    L += claims_table(t, None)
    fitted = [(s, f) for s, gg in used.groupby("shape", sort=False) for f in [fits.eq3_from(gg, F0_AT)] if f]
    L += ["", "The change over the window is each run's F_d trend across it (a line through its block means, as a "
          "fraction of the mean; `not steady` past the reference's threshold): negative where the drag falls "
          "from an early peak through the window.", "",
          "| shape | v (m/s) | n | F_d (N) | SE (N) | SE from | change over the window (runs) | not steady | C_d | Fr | "
          "F_top / p Lx Ly | F_bottom / p Lx Ly |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in t.itertuples():
        L.append(f"| {r.shape} | {r.v:g} | {r.n} | {r.F_d:.4g} | {r.F_d_se:.2g} | {r.se_kind} | {r.trends or '–'} | "
                 f"{r.not_steady} | {r.C_d:.3g} | {r.Fr:.3g} | "
                 f"{r.F_top_over_pA:.3g} | {r.F_bottom_over_pA:.3g} |".replace("nan", "–"))
    raw = [(s, fits.raw_exponents(gg)) for s, gg in t.groupby("shape", sort=False)]
    if any(e for _, e in raw):
        L += ["", "The drag's own exponent d ln F_d / d ln v between neighbouring velocities (no F_0 taken off; "
              "2 where the drag is all inertial): " + "; ".join(
                  f"{s} " + ", ".join(f"{a:g}-{b:g} m/s {e:.2f}" for a, b, e in es) for s, es in raw if es) + "."]
    for s, f in fitted:
        L.append("")
        L.append(f"Eq. 3 for {s}: alpha_2 = {f[0]:.4g} ± {f[1]:.2g} N s^2/m^2 (F_0 = the {F0_AT:g} m/s point), R^2 = {f[2]:.4f}.")
    if long_t is not None and len(long_t):
        L += long_section(t, long_t)
    L.append("")
    return "\n".join(L), t


def figure(t, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for s, g in t.groupby("shape", sort=False):
        st = shape_style(s)
        ax[0].errorbar(g.v, g.F_d, yerr=g.F_d_se, fmt=st["marker"], color=st["color"], capsize=3, label=st["label"])
        f = fits.eq3_from(g, F0_AT)
        if f:
            at = float(g[np.isclose(g.v, F0_AT)].F_d.iloc[0])
            vv = np.linspace(F0_AT, g.v.max(), 100)
            ax[0].plot(vv, at + f[0] * vv ** 2, ":", color=st["color"], label=f"Eq. 3, R^2 {f[2]:.3f}")
        ax[1].loglog(g.Fr, g.C_d, st["marker"] + "-", color=st["color"], label=st["label"])
    ax[0].set_xscale("log"); ax[0].set_yscale("log")
    ax[0].set_xlabel("v (m/s)"); ax[0].set_ylabel("F_d (N)"); ax[0].legend(fontsize=7)
    ax[0].set_title("(a) the paper's scene: F_d(v)", fontsize=9)
    ax[1].set_xlabel("Fr"); ax[1].set_ylabel("C_d"); ax[1].set_title("(b) C_d against Fr", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


NAME, FLAGS = "paperscene", ("out",)


def arguments(ap):
    ap.add_argument("--from", dest="studies", action="append", required=True, metavar="DIR",
                    help="a kept paper-box study (reference/paper_*, studies.paperbox --keep writes it); repeatable")
    ap.add_argument("--long", action="append", default=[], help="a steady-start summary.csv of longer runs (studies/steadystart.py)")


def run(a):
    for f in a.long:
        if not os.path.isfile(f):
            sys.exit(f"error: --long {f}: no such steady-start summary (python -m studies.steadystart writes it)")
    cfg, parts = None, []
    for d in a.studies:
        c, t = load_study(d)
        cfg = cfg or c
        parts.append(t)
    t = pd.concat(parts, ignore_index=True)
    text, t = summary(cfg, t, [os.path.basename(os.path.normpath(d)) for d in a.studies], long_points(a.long))
    out = a.out or os.path.join(results_root(), "paper", "paperscene")
    return skeleton.Outputs(out, tables={"paperscene.csv": t}, figures={"paperscene.png": lambda p: figure(t, p)},
                            reports={"summary.md": text}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
