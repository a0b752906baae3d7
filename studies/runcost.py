"""Where a whole run's time goes along its travel, from a sweep's finished runs (meta.json's
row_cost: per row of force.csv the wall time of its steps, the part in the intruder's Python
step, the interactions and the real ones after it).

    python -m studies.runcost --results DIR [--out DIR/runcost]

DIR is a sweep folder (results/<profile>, or a kept reference/<name>_figure3). Per run: the cost
per particle-step over the first tenth of the rows (what a benchmark of the drive's first steps
sees) and over the window, the intruder's Python share of each, and the interactions and real
ones at those two places; the settle and set-up (wall time outside the drive). Written:
runcost.csv, runcost.md, runcost.png. Runs older than the row_cost record are skipped (named).
"""
import json
import os
import sys

import numpy as np
import pandas as pd

from analysis.plotting import save_figure
from studies import skeleton


def read_run(meta_path):
    m = json.load(open(meta_path))
    rc = m.get("row_cost")
    if not rc or not rc["rows"]:
        return None
    rows = np.array(rc["rows"], float)
    cols = rc["columns"]
    wall, py, inter, real = (rows[:, cols.index(k)] for k in ("wall_s", "python_s", "interactions", "real"))
    n_rows = len(rows)
    steps_per_row = m["steps_driven"] / n_rows
    us = 1e6 * wall / (steps_per_row * m["particles"])
    x = (np.arange(n_rows) + 1) / n_rows * m["travel"] / m["config"]["derived"]["D"]
    w0, w1 = (c / m["config"]["derived"]["D"] for c in m["window"])
    first = slice(0, max(1, n_rows // 10))
    win = (x > w0) & (x <= w1 + 1e-9)
    eng = {c.split(":", 1)[1]: rows[:, i] for i, c in enumerate(cols) if c.startswith("engine_s:")}
    engines = {name: (1e3 * t[first].sum() / (steps_per_row * len(t[first])), 1e3 * t[win].sum() / (steps_per_row * win.sum()))
               for name, t in eng.items()}   # ms per step: first tenth, window (drag.py --engine-timing)
    return {"v": m["velocity"], "engines": engines,
            "x_D": x, "us_row": us, "python_share_row": py / wall,
            "us_first": float(us[first].mean()), "us_window": float(us[win].mean()),
            "python_first": float(py[first].sum() / wall[first].sum()), "python_window": float(py[win].sum() / wall[win].sum()),
            "interactions_first": float(inter[first].mean()), "interactions_window": float(inter[win].mean()),
            "real_first": float(real[first].mean()), "real_window": float(real[win].mean()),
            "us_run": m["us_per_particle_step"], "settle_setup_s": m["wall_time_s"] - m["drive_wall_time_s"],
            "wall_s": m["wall_time_s"], "particles": m["particles"]}


def report(t, got, skipped, src):
    L = [f"# Where a run's time goes along its travel: `{src}`", "",
         "Per run, from meta.json's row_cost: µs per particle-step over the first tenth of the rows (what a "
         "benchmark of the drive's first steps sees) and over the window; the intruder's Python step's share "
         "of each; the interactions (real ones: touching) at both; the settle and set-up's wall time.", "",
         "| run | µs/p-s first tenth | window | whole drive | Python share first | window | interactions first | window | real first | "
         "window | settle + set-up s |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in t.itertuples():
        L.append(f"| {r.run} | {r.us_first:.3g} | {r.us_window:.3g} | {r.us_run:.3g} | {r.python_first:.0%} | {r.python_window:.0%} | "
                 f"{r.interactions_first:.0f} | {r.interactions_window:.0f} | {r.real_first:.0f} | {r.real_window:.0f} | "
                 f"{r.settle_setup_s:.0f} |")
    tot_wall = t.wall_s.sum()
    L += ["", f"Over the {len(t)} runs: the window costs {np.median(t.us_window / t.us_first):.2f}x the first tenth per "
          f"particle-step (median; range {(t.us_window / t.us_first).min():.2f}-{(t.us_window / t.us_first).max():.2f}); "
          f"real interactions {np.median(t.real_window / t.real_first):.2f}x; the Python step's share "
          f"{t.python_first.median():.0%} -> {t.python_window.median():.0%} (medians); settle and set-up "
          f"{t.settle_setup_s.sum() / tot_wall:.0%} of the runs' wall time ({t.settle_setup_s.sum():.0f} of {tot_wall:.0f} s)."]
    timed = [r for r in got if r["engines"]]
    if timed:
        L += ["", "YADE's per-engine timing (runs made with `drag.py --engine-timing`), ms per step, first tenth -> window:", "",
              "| run | " + " | ".join(timed[0]["engines"]) + " |", "|---|" + "---|" * len(timed[0]["engines"])]
        for r in timed:
            L.append(f"| {r['run']} | " + " | ".join(f"{a:.3g} -> {b:.3g}" for a, b in r["engines"].values()) + " |")
    if skipped:
        L += ["", f"Skipped (no row_cost record, older code): {', '.join(skipped)}."]
    return "\n".join(L) + "\n"


def figure(got, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    vs = sorted({r["v"] for r in got})
    cmap = plt.get_cmap("viridis")
    shapes = sorted({r["shape"] for r in got})
    styles = ["-", "--", ":", "-."]   # the colour is the speed, the line the shape
    for r in got:
        c = cmap(vs.index(r["v"]) / max(len(vs) - 1, 1))
        ls = styles[shapes.index(r["shape"]) % len(styles)]
        axes[0].plot(r["x_D"], r["us_row"], color=c, ls=ls, lw=1)
        axes[1].plot(r["x_D"], 100 * r["python_share_row"], color=c, ls=ls, lw=1)
    for v in vs:
        axes[0].plot([], [], color=cmap(vs.index(v) / max(len(vs) - 1, 1)), label=f"{v:g} m/s")
    for k, sh in enumerate(shapes):
        axes[1].plot([], [], color="grey", ls=styles[k % len(styles)], label=sh)
    axes[1].legend(fontsize=8)
    axes[0].set_ylabel("µs per particle-step (row)"); axes[1].set_ylabel("intruder's Python step, % of the row")
    for ax in axes:
        ax.set_xlabel("x / D")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


NAME, FLAGS = "runcost", ("out",)
KEYS = ["run", "shape", "v", "particles", "us_first", "us_window", "us_run", "python_first", "python_window",
        "interactions_first", "interactions_window", "real_first", "real_window", "settle_setup_s", "wall_s"]


def arguments(ap):
    ap.add_argument("--results", required=True, help="a sweep folder holding runs/")


def run(a):
    runs_dir = os.path.join(a.results, "runs")
    if not os.path.isdir(runs_dir):
        sys.exit(f"error: --results {a.results!r} has no runs/ folder "
                 "(allowed: a sweep folder, results/<profile> or reference/<name>_figure3)")
    out = a.out or os.path.join(a.results, "runcost")
    got, skipped = [], []
    for root, _, files in sorted(os.walk(runs_dir)):
        if "meta.json" in files:
            r = read_run(os.path.join(root, "meta.json"))
            rel = os.path.relpath(root, runs_dir)
            if r is None:
                skipped.append(rel)
            else:
                r["run"] = rel
                r["shape"] = rel.split(os.sep)[0]
                got.append(r)
    if not got:
        sys.exit(f"error: no run under {runs_dir} records row_cost (runs of older code); nothing written")
    t = pd.DataFrame([{k: r[k] for k in KEYS} for r in got]).sort_values(["shape", "v", "run"])
    return skeleton.Outputs(out, tables={"runcost.csv": t}, figures={"runcost.png": lambda p: figure(got, p)},
                            reports={"runcost.md": report(t, got, skipped, a.results)}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
