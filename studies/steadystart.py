"""Where a long run's drag reaches its steady state, read from finished runs (no new run).

    python -m studies.steadystart --runs DIR [--runs DIR ...] --out DIR [--early 0.4 1.2]

For each finished run below the --runs folders (a meta.json and its force.csv; YADE's or
LIGGGHTS'), dragcore.steadystart.steady_start applies the rule written there: the steady state starts
at the first start a (0.4 D, then every 0.2 D) at which the consecutive 1 D windows [a, a + 1] and
[a + 1, a + 2] agree (difference <= 2 combined block SEs and <= 5 % of their mean) and the rest
of the run from a does not trend (dragcore.steady.is_steady); with no such a the run is "not
steady within" its travel. Beside it the early window (--early, the paper box's 1.2 D runs'
0.4-1.2 D): what a short run would have read. Outputs in --out: pairs.csv (every candidate start
of every run), summary.csv and report.md (per run: the early window, the start, the steady mean
+- its block SE, and the box's load there), steadystart.png (F_d and the fixed layers' forces over
p Lx Ly against x / D, the 1 D window means drawn as steps, the start marked).
"""
import math
import os
import re
import sys

import numpy as np
import pandas as pd

from analysis.plotting import save_figure
from dragcore.steady import confining_load, is_steady, steady_mean, window_trend
from dragcore.steadystart import SHORTEST_D, STEADY_AGREE, STEADY_FROM_D, STEADY_SE_K, STEADY_STEP_D, STEADY_WIDTH_D, steady_start
from studies import skeleton
from studies.pool import ROOT, found_runs, read_run, shape_of


def run_D(m):
    c = m["config"]
    return c["intruder"]["diameter_dp"] * c["bed"]["d_p"]


def read_one(d, early_D):
    """(summary row, pair rows) of one finished run."""
    m, h = read_run(d)
    D = run_D(m)
    x, F, w = h["x"].to_numpy(float), h["F_d"].to_numpy(float), h["steps"].to_numpy(float)
    start, mean, se, pairs = steady_start(x, F, w, D)
    e_mean, e_se, _ = steady_mean(x, F, w, [early_D[0] * D, early_D[1] * D])
    e_tr, e_t = window_trend(x, F, w, [early_D[0] * D, early_D[1] * D])
    load = confining_load(m)
    top = bottom = math.nan
    if not math.isnan(start) and "F_top" in h and h.F_top.notna().any():
        top = steady_mean(x, h.F_top.to_numpy(float), w, [start * D, x.max()])[0] / load
        bottom = steady_mean(x, h.F_bottom.to_numpy(float), w, [start * D, x.max()])[0] / load
    # the last 1 D of the run: where a run that never settles has got to
    last = [max(x.max() - D, 0.0), x.max()]
    F_last, se_last, _ = steady_mean(x, F, w, last)
    top_last = steady_mean(x, h.F_top.to_numpy(float), w, last)[0] / load if "F_top" in h and h.F_top.notna().any() else math.nan
    label = os.path.relpath(d, ROOT)
    # a study's intruder is its shape meshed at h: sphere_m0.1.stl is the sphere
    shape = re.sub(r"_m[0-9.]+$", "", shape_of(m))
    row = {"run": label, "solver": m.get("solver", "yade"), "shape": shape, "v": float(m["velocity"]),
           "shift_x_dp": m.get("shift_dp", 0.0), "travel_D": float(x.max()) / D,
           "early_window_D": "%g-%g" % tuple(early_D), "F_early": e_mean, "se_early": e_se,
           "trend_early": e_tr, "steady_early": is_steady(e_tr, e_t),
           "start_D": start, "F_steady": mean, "se_steady": se,
           "steady_over_early": mean / e_mean - 1 if e_mean else math.nan,
           "F_top_over_pA_steady": top, "F_bottom_over_pA_steady": bottom,
           "F_last_D": F_last, "se_last_D": se_last, "F_top_over_pA_last_D": top_last, "wall_s": m.get("wall_time_s")}
    return row, [dict(run=label, **p) for p in pairs]


def plot(path, df):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, box) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for _, r in df.iterrows():
        m, h = read_run(os.path.join(ROOT, r.run))
        D = run_D(m)
        x, F, w = h["x"].to_numpy(float), h["F_d"].to_numpy(float), h["steps"].to_numpy(float)
        tag = f"{r['shape']} {r.v:g} m/s ({r.solver})"
        line, = ax.plot(x / D, F, lw=0.5, alpha=0.5, label=tag)
        # the 1 D window means the rule compares, as steps
        edges = np.arange(STEADY_FROM_D, x.max() / D + 1e-9, STEADY_WIDTH_D)
        for a0, a1 in zip(edges[:-1], edges[1:]):
            mu, _, _ = steady_mean(x, F, w, [a0 * D, a1 * D])
            ax.hlines(mu, a0, a1, color=line.get_color(), lw=2)
        if not math.isnan(r.start_D):
            ax.axvline(r.start_D, color=line.get_color(), ls="--", lw=1,
                       label=f"steady from {r.start_D:g} D: {r.F_steady:.4g} +- {r.se_steady:.2g} N")
        else:
            ax.plot([], [], " ", label=f"not steady within {r.travel_D:.3g} D")
        if "F_top" in h and h.F_top.notna().any():
            load = confining_load(m)
            box.plot(x / D, h.F_top / load, lw=0.8, color=line.get_color(), label=f"top, {tag}")
            box.plot(x / D, h.F_bottom / load, lw=0.8, ls="--", color=line.get_color(), label=f"bottom, {tag}")
    ax.set_ylabel("F_d (N)")
    ax.set_title("drag over a long travel: 1 D window means (steps), the steady start (dashed)")
    ax.legend(fontsize=7)
    box.axhline(1.0, color="k", lw=0.5)
    box.set_xlabel("x / D")
    box.set_ylabel("layer force / (p Lx Ly)")
    if box.get_legend_handles_labels()[0]:
        box.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def report(df, runs_dirs):
    lines = ["# Where the drag settles: long runs read window by window", "",
             f"Runs below: {', '.join(os.path.relpath(r, ROOT) for r in runs_dirs)}.", "",
             f"Rule (dragcore.steadystart.steady_start): the steady state starts at the first a = {STEADY_FROM_D:g} D + "
             f"k x {STEADY_STEP_D:g} D at which the consecutive {STEADY_WIDTH_D:g} D windows [a, a + {STEADY_WIDTH_D:g}] and "
             f"[a + {STEADY_WIDTH_D:g}, a + {2 * STEADY_WIDTH_D:g}] agree (their means differ by no more than {STEADY_SE_K:g} combined "
             f"block SEs and no more than {STEADY_AGREE:.0%} of their mean) and the rest of the run from a does not trend "
             "(more than 10 % over it at more than 3 SE: not steady). The steady F_d is the mean from a to the end, "
             "+- its block SE (one run: the realisation spread is not in it). The early window is what a short run reads.", "",
             "| run | v (m/s) | travel (D) | early window (D) | F_d early (N) | early steady | steady from (D) | F_d steady (N) | "
             "steady / early - 1 | F_top / pA | F_bottom / pA |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in df.iterrows():
        st = (f"{r.start_D:g}" if not math.isnan(r.start_D) else "not steady within the run" if r.travel_D >= SHORTEST_D
              else f"too short for the rule ({SHORTEST_D:g} D)")
        fs = "" if math.isnan(r.F_steady) else f"{r.F_steady:.4g} +- {r.se_steady:.2g}"
        rel = "" if math.isnan(r.steady_over_early) else f"{r.steady_over_early:+.0%}"
        box = " | ".join("" if math.isnan(v) else f"{v:.3g}" for v in (r.F_top_over_pA_steady, r.F_bottom_over_pA_steady))
        lines.append(f"| {r.run} | {r.v:g} | {r.travel_D:.3g} | {r.early_window_D} | {r.F_early:.4g} +- {r.se_early:.2g} "
                     f"(trend {r.trend_early:+.0%}) | {'yes' if r.steady_early else 'no'} | {st} | {fs} | {rel} | {box} |")
    lines += ["", "Every candidate start with its two windows: pairs.csv. Figure: steadystart.png.", ""]
    return "\n".join(lines)


NAME, FLAGS = "steadystart", ("out",)


def arguments(ap):
    ap.add_argument("--runs", action="append", required=True, help="a folder holding finished runs (repeatable)")
    ap.add_argument("--early", type=float, nargs=2, default=[0.4, 1.2], metavar=("FROM_D", "TO_D"),
                    help="the early window in D (default 0.4 1.2, the 1.2 D runs')")


def run(a):
    if a.out is None:
        sys.exit("error: --out DIR is required (the folder of pairs.csv, summary.csv, report.md)")
    if not 0.0 <= a.early[0] < a.early[1] <= 100.0:
        sys.exit(f"error: --early {a.early[0]:g} {a.early[1]:g}: allowed 0 <= FROM_D < TO_D <= 100")
    dirs = [d for r in a.runs for d in found_runs(r)]
    if not dirs:
        sys.exit(f"error: no finished run (meta.json and force.csv) below {a.runs}")
    rows, pairs = zip(*(read_one(d, a.early) for d in dirs))
    df = pd.DataFrame(list(rows)).sort_values(["v", "run"])
    return skeleton.Outputs(a.out, tables={"pairs.csv": pd.DataFrame([p for ps in pairs for p in ps]), "summary.csv": df},
                            figures={"steadystart.png": lambda p: plot(p, df)},
                            reports={"report.md": report(df, a.runs)},
                            message=f"{len(df)} runs -> {os.path.join(a.out, 'report.md')}")


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
