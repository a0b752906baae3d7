"""How many realisations two shapes need to be told apart, velocity by velocity, from a sweep's
finished runs; and whether a longer window could buy the same for less.

    python -m studies.noise --results DIR [--shapes A B] [--sigmas 3] [--out DIR/noise]

DIR is a sweep folder (results/<profile>, or a kept reference/<name>_figure3) holding config.json
and runs/. For each velocity where both shapes have runs:
  - the difference of their mean F_d and the spread between realisations (SD), pooled over the two
    shapes (equal variance assumed; its degrees of freedom n_A + n_B - 2);
  - the realisations each shape needs for the difference to stand `--sigmas` combined SE clear:
    n = sigmas^2 * 2 s^2 / dF^2 (at least 2, so that an SE exists), with the range that the 68 %
    interval of s^2 (chi-square, its degrees of freedom) gives, and what they cost (the runs' wall);
  - the window route: a window k times longer is worth k realisations only when the drag is
    stationary over it (every run steady by dragcore.steady's trend test) and the realisations
    differ by no more than one run's own block SE says (the bed's structure does not dominate).
    Where either fails the route is closed, and the table says which.
Written: noise.csv, noise.md, noise.png. A study of the data the sweep holds: more realisations
change its numbers, that is its point.
"""
import json
import math
import os
import sys

import numpy as np
import pandas as pd

from analysis.plotting import save_figure, shape_style
from analysis.results import load
from studies import skeleton

# the window route is taken as open when one run's block SE and the realisation spread agree within
# this factor: realisations then differ by what the window's own fluctuations say
CONSISTENT = 2.0


def chi2_interval(s2, dof, level=0.68):
    """(low, high) of the variance behind a sample variance s2 with dof degrees of freedom."""
    from scipy.stats import chi2
    a = (1 - level) / 2
    return s2 * dof / chi2.ppf(1 - a, dof), s2 * dof / chi2.ppf(a, dof)


def needed(s2, dF, sigmas):
    """Realisations per shape for |dF| = sigmas combined SE at equal n, variance s2 each."""
    if not (dF and math.isfinite(s2)):
        return math.nan
    return max(2, math.ceil(sigmas ** 2 * 2 * s2 / dF ** 2))


def pair_table(runs, a, b, sigmas):
    rows = []
    for v in sorted(set(runs.v[runs["shape"] == a]) & set(runs.v[runs["shape"] == b])):
        ga, gb = runs[(runs["shape"] == a) & (runs.v == v)], runs[(runs["shape"] == b) & (runs.v == v)]
        na, nb = len(ga), len(gb)
        Fa, Fb = float(ga.F_d.mean()), float(gb.F_d.mean())
        dF = Fb - Fa
        dof = na + nb - 2
        ss = (((ga.F_d - Fa) ** 2).sum() + ((gb.F_d - Fb) ** 2).sum())
        s2 = float(ss / dof) if dof > 0 else math.nan
        lo, hi = chi2_interval(s2, dof) if dof > 0 else (math.nan, math.nan)
        se_now = math.sqrt(s2 * (1 / na + 1 / nb)) if dof > 0 else math.nan
        block = float(np.sqrt(np.mean(np.concatenate([ga.F_d_se, gb.F_d_se]).astype(float) ** 2)))
        steady = bool(pd.concat([ga.steady, gb.steady]).astype(bool).all())
        wall = float(ga.wall_time_s.mean() + gb.wall_time_s.mean())   # one realisation of both shapes
        n = needed(s2, dF, sigmas)
        n_lo, n_hi = needed(lo, dF, sigmas), needed(hi, dF, sigmas)
        ratio = math.sqrt(s2) / block if dof > 0 and block > 0 else math.nan
        if not steady:
            route = "closed: not stationary (a run's drag trends over the window)"
        elif not math.isfinite(ratio):
            route = "unknown: one realisation a shape"
        elif ratio > CONSISTENT:
            route = f"closed: realisations differ {ratio:.1f}x one run's block SE (the bed's structure)"
        else:
            route = f"open: spread {ratio:.1f}x one run's block SE"
        rows.append({"v": v, "n_a": na, "n_b": nb, "F_a": Fa, "F_b": Fb, "dF": dF, "sd_pooled": math.sqrt(s2),
                     "dof": dof, "dF_over_se_now": dF / se_now if se_now else math.nan,
                     "n_needed": n, "n_needed_lo": n_lo, "n_needed_hi": n_hi,
                     "wall_per_realisation_s": wall, "wall_needed_s": n * wall if math.isfinite(n) else math.nan,
                     "block_se_rms": block, "spread_over_block_se": ratio,
                     "mean_abs_trend": float(pd.concat([ga.trend_rel, gb.trend_rel]).abs().mean()),
                     "all_steady": steady, "window_route": route})
    return pd.DataFrame(rows)


def report(t, a, b, sigmas, src):
    L = [f"# Telling {b} from {a} apart: realisations or a longer window", "",
         f"Sweep: `{src}`. The realisation spread is pooled over both shapes at each velocity (degrees of "
         f"freedom in brackets); `needed` is the realisations per shape for the difference to stand {sigmas:g} "
         "combined SE clear, with the range the 68 % interval of the spread gives; the cost is the runs' "
         "own wall time (both shapes, one realisation each) times that number.", "",
         "| v (m/s) | n (a, b) | F_a (N) | F_b (N) | dF (N) | SD (dof) | dF / SE now | needed (range) | cost (h) | window route |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in t.itertuples():
        rng = "–" if not math.isfinite(r.n_needed) else f"{r.n_needed:.0f} ({r.n_needed_lo:.0f}–{r.n_needed_hi:.0f})"
        cost = "–" if not math.isfinite(r.wall_needed_s) else f"{r.wall_needed_s / 3600:.2f}"
        sd = "–" if r.dof < 1 else f"{r.sd_pooled:.3g} ({r.dof})"
        z = "–" if not math.isfinite(r.dF_over_se_now) else f"{r.dF_over_se_now:.1f}"
        L.append(f"| {r.v:g} | {r.n_a}, {r.n_b} | {r.F_a:.4g} | {r.F_b:.4g} | {r.dF:+.3g} | {sd} | {z} | {rng} | {cost} | "
                 f"{r.window_route} |")
    L += ["", "The window route: a run's window mean varies between realisations by the window's own fluctuations "
          "plus the bed's structure at the start; a longer window averages both only while the drag is "
          "stationary, and in a periodic cell only until the intruder meets its own wake (one cell length). "
          "Where the route is closed, more realisations are the way; where it is open, a window k times "
          "longer stands in for about k of them at the cost of the extra travel alone.", ""]
    return "\n".join(L)


def figure(t, runs, a, b, sigmas, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    names = [a, b]
    for s in names:
        g = runs[runs["shape"] == s]
        st = shape_style(s, names)
        ax[0].plot(g.v, g.F_d, ls="none", marker=st["marker"], color=st["color"], alpha=0.6, label=st["label"])
    ax[0].set_xscale("log"); ax[0].set_yscale("log")
    ax[0].set_xlabel("v (m/s)"); ax[0].set_ylabel("F_d of each realisation (N)"); ax[0].legend(fontsize=8)
    ax[0].set_title("(a) the realisations")
    ok = t[np.isfinite(t.n_needed)]
    ax[1].errorbar(ok.v, ok.n_needed, yerr=[ok.n_needed - ok.n_needed_lo, ok.n_needed_hi - ok.n_needed],
                   fmt="o-", color="k", capsize=3, label=f"needed for {sigmas:g} SE")
    ax[1].plot(t.v, np.minimum(t.n_a, t.n_b), "s--", color="grey", label="held now")
    ax[1].set_xscale("log"); ax[1].set_yscale("log")
    ax[1].set_xlabel("v (m/s)"); ax[1].set_ylabel("realisations per shape")
    ax[1].set_title("(b) realisations to tell them apart"); ax[1].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


NAME, FLAGS = "noise", ("out",)


def arguments(ap):
    ap.add_argument("--results", required=True, help="a sweep folder with config.json and runs/")
    ap.add_argument("--shapes", nargs=2, metavar=("A", "B"), help="default: the sphere and the largest-R_r shape")
    ap.add_argument("--sigmas", type=float, default=3.0)


def run(a):
    if not (a.sigmas > 0):
        sys.exit(f"error: --sigmas {a.sigmas} is out of range (allowed: > 0)")
    cfg_p = os.path.join(a.results, "config.json")
    if not os.path.isfile(cfg_p):
        sys.exit(f"error: {cfg_p} does not exist (--results must be a sweep folder: results/<profile> or a kept *_figure3)")
    cfg = json.load(open(cfg_p))
    runs, _, _ = load(cfg, a.results)
    if runs.empty:
        sys.exit(f"error: {a.results} holds no finished run")
    shapes = list(dict.fromkeys(runs["shape"]))
    if a.shapes:
        unknown = [s for s in a.shapes if s not in shapes]
        if unknown:
            sys.exit(f"error: shapes {unknown} have no finished run in {a.results} (it has {shapes})")
        sa, sb = a.shapes
    else:
        rr = runs.groupby("shape").R_r.first().astype(float).fillna(0.0)
        sa, sb = rr.idxmin(), rr.idxmax()
        if sa == sb:
            sys.exit(f"error: {a.results} holds runs of one shape only ({sa}): nothing to tell apart")
    t = pair_table(runs, sa, sb, a.sigmas)
    if t.empty:
        sys.exit(f"error: {sa} and {sb} share no velocity in {a.results}")
    out = a.out or os.path.join(a.results, "noise")
    return skeleton.Outputs(out, tables={"noise.csv": t}, figures={"noise.png": lambda p: figure(t, runs, sa, sb, a.sigmas, p)},
                            reports={"noise.md": report(t, sa, sb, a.sigmas, a.results)},
                            message=f"{sa} against {sb} at {len(t)} velocities -> {out}/noise.md")


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
