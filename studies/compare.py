"""Two sweeps compared point by point: F_d per (shape, v), their change, and the shape effect in each.

    python -m studies.compare A B --labels "0.2 d_p" "0.1 d_p" --out DIR [--paired]

A and B are folders with a runs.csv as analysis.figures writes it (results/<p>/figures/ or a kept
folder such as reference/quick_figure3/). Points are matched on (shape, v) and averaged over the
realisations each sweep has there. Errors: the standard error over realisations where a point has
two or more, else the run's block SE (which understates the realisation spread: docs/convergence.md);
the change B/A - 1 carries both combined. The shape effect is each shape minus the sphere at the same
velocity, in each sweep. Written: compare.csv and compare.png (F_d against v, both sweeps; and the
change with its error bars).

--paired: the two sweeps ran on the same bed build (their bed summaries are equal) from the same
starts, so each run of B has its twin in A, and a knob that changes only the run (dt, say) is
measured run by run: the change is that of the window means, its SE the block SE of the difference
history (the window cut into the same 5 x-blocks in both runs; the two histories' common part, the
bed's own fluctuation, cancels). Where the two histories part as two realisations do (quick below
2 m/s, dt halved: docs/convergence.md) that SE understates the change's spread, as one run's block SE
understates the realisation spread. Written beside: paired.csv, and paired.png.
"""
import argparse
import json
import math
import os
import sys

import numpy as np
import pandas as pd

from dragcore.files import write_text_atomic
from analysis.plotting import save_figure, shape_style
from studies.pool import read_run
from kept.seed import BED_FIELDS, same_bed
from dragcore.names import run_id
from dragcore.steady import BLOCKS, mean_se


def points(runs):
    """Per (shape, v): mean F_d, its SE (over realisations if n >= 2, else the block SE) and n."""
    out = []
    for (shape, v), g in runs.groupby(["shape", "v"], sort=True):
        n = len(g)
        se = mean_se(g.F_d)[1] if n >= 2 else float(g.F_d_se.iloc[0])
        out.append({"shape": shape, "v": float(v), "F_d": float(g.F_d.mean()), "se": se, "n": n,
                    "not_steady": int((~g.steady.astype(bool)).sum()) if "steady" in g else 0})
    return pd.DataFrame(out)


def compare(a, b):
    """The matched points of sweeps a and b (runs.csv frames), with change and shape effects."""
    pa, pb = points(a), points(b)
    m = pa.merge(pb, on=["shape", "v"], suffixes=("_a", "_b"))
    if m.empty:
        raise ValueError("the two sweeps share no (shape, v) point")
    m["change"] = m.F_d_b / m.F_d_a - 1
    m["change_se"] = (m.F_d_b / m.F_d_a) * np.hypot(m.se_a / m.F_d_a, m.se_b / m.F_d_b)
    for s in ("a", "b"):
        sph = m[m["shape"] == "sphere"].set_index("v")
        eff, eff_se = [], []
        for r in m.itertuples():
            if r.v in sph.index and r.shape != "sphere":
                eff.append(getattr(r, f"F_d_{s}") - sph.loc[r.v, f"F_d_{s}"])
                eff_se.append(math.hypot(getattr(r, f"se_{s}"), sph.loc[r.v, f"se_{s}"]))
            else:
                eff.append(math.nan)
                eff_se.append(math.nan)
        m[f"effect_{s}"], m[f"effect_se_{s}"] = eff, eff_se
    return m


def _sweep_paths(d):
    """(runs folder, bed summary path) of a sweep folder: a kept one (runs/ and bed_summary.json in
    it) or results/<p>/figures (both one level up)."""
    for base, bed in ((d, "bed_summary.json"), (os.path.dirname(os.path.abspath(d)), os.path.join("bed", "bed_summary.json"))):
        if os.path.isdir(os.path.join(base, "runs")) and os.path.isfile(os.path.join(base, bed)):
            return os.path.join(base, "runs"), os.path.join(base, bed)
    raise ValueError(f"{d}: no runs/ folder with a bed summary beside it (a kept sweep, or results/<p>/figures)")


def block_means(x, F, w, window, blocks=BLOCKS):
    """The window (window[0], window[1]] cut into `blocks` equal x-ranges: their weighted F means."""
    x, F, w = (np.asarray(a, float) for a in (x, F, w))
    edges = np.linspace(window[0], window[1], blocks + 1)
    edges[-1] *= 1 + 1e-9
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (x > lo) & (x <= hi)
        if not m.any():
            raise ValueError(f"no force row in x ({lo:.4g}, {hi:.4g}]: the record interval is too coarse for {blocks} blocks")
        out.append(float(np.sum(F[m] * w[m]) / np.sum(w[m])))
    return np.array(out)


def paired(dir_a, dir_b, runs_a, runs_b):
    """Run-by-run change of B against A on the same bed build and starts (see the module doc)."""
    (ra, bed_a), (rb, bed_b) = _sweep_paths(dir_a), _sweep_paths(dir_b)
    sa, sb = json.load(open(bed_a)), json.load(open(bed_b))
    if not same_bed(sa, sb):
        diff = [k for k in BED_FIELDS if sa.get(k) != sb.get(k)]
        raise ValueError(f"not the same bed build (bed summaries differ in {', '.join(diff)}): "
                         "a paired comparison needs both sweeps on one bed; compare them unpaired")
    key = ["shape", "v", "shift_x_dp", "shift_y_dp"]
    m = runs_a.merge(runs_b, on=key, suffixes=("_a", "_b"))
    if m.empty:
        raise ValueError("the two sweeps share no run")
    rows = []
    for r in m.itertuples():
        rid = run_id(r.shape, r.v, r.shift_x_dp, r.shift_y_dp)
        bm = []
        for base in (ra, rb):
            done = read_run(os.path.join(base, rid))
            if done is None:
                raise ValueError(f"{os.path.join(base, rid)}: runs.csv lists it, but it has no meta.json")
            meta, h = done
            bm.append(block_means(h["x"], h["F_d"], h["steps"], meta["window"]))
        d = bm[1] - bm[0]
        diff, diff_se = mean_se(d)
        rows.append({"shape": r.shape, "v": float(r.v), "shift_x_dp": r.shift_x_dp, "shift_y_dp": r.shift_y_dp,
                     "F_d_a": r.F_d_a, "F_d_b": r.F_d_b, "diff": diff, "diff_se": diff_se,
                     "change": diff / float(bm[0].mean()), "change_se": diff_se / float(bm[0].mean()),
                     "wall_a": getattr(r, "wall_time_s_a", math.nan), "wall_b": getattr(r, "wall_time_s_b", math.nan)})
    return pd.DataFrame(rows)


def plot_paired(path, p, labels):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.2))
    names = list(dict.fromkeys(p["shape"]))
    for i, (shape, g) in enumerate(p.groupby("shape", sort=False)):
        g = g.sort_values("v")
        ax.errorbar(g.v * (1 + 0.04 * (i - 1)), 100 * g.change, 100 * g.change_se, ls="", capsize=2,
                    **shape_style(shape, names))
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xscale("log"); ax.set_xlabel("v (m/s)"); ax.set_ylabel(f"{labels[1]} / {labels[0]} - 1 (%)")
    ax.set_title("paired, run by run (same bed, same start): block SE of the difference", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def plot(path, m, labels):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    shapes = list(dict.fromkeys(m["shape"]))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, shape in enumerate(shapes):
        g = m[m["shape"] == shape].sort_values("v")
        st = shape_style(shape, shapes)
        c, mk, name = st["color"], st["marker"], st["label"]
        ax.errorbar(g.v, g.F_d_a, g.se_a, color=c, ls="--", marker=mk, mfc="none", capsize=2, label=f"{name}, {labels[0]}")
        ax.errorbar(g.v, g.F_d_b, g.se_b, color=c, ls="-", marker=mk, capsize=2, label=f"{name}, {labels[1]}")
        bx.errorbar(g.v * (1 + 0.04 * (i - 1)), 100 * g.change, 100 * g.change_se, ls="", capsize=2, **st)
    ax.set_xscale("log"); ax.set_xlabel("v (m/s)"); ax.set_ylabel("F̄_d (N)"); ax.legend(fontsize=6)
    ax.set_title(f"dashed: {labels[0]}, solid: {labels[1]}", fontsize=9)
    bx.axhline(0, color="0.6", lw=0.8)
    bx.set_xscale("log"); bx.set_xlabel("v (m/s)"); bx.set_ylabel(f"{labels[1]} / {labels[0]} - 1 (%)"); bx.legend(fontsize=7)
    bx.set_title("change, combined SE (block SE where one realisation)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a"); ap.add_argument("b")
    ap.add_argument("--labels", nargs=2, default=["A", "B"])
    ap.add_argument("--out", required=True)
    ap.add_argument("--paired", action="store_true", help="run by run, on the same bed build (module doc)")
    a = ap.parse_args(argv)
    frames = []
    for d in (a.a, a.b):
        p = os.path.join(d, "runs.csv")
        if not os.path.isfile(p):
            sys.exit(f"error: {p} does not exist (a folder with analysis.figures' runs.csv: results/<p>/figures or a kept sweep)")
        frames.append(pd.read_csv(p))
    try:
        m = compare(*frames)
        p = paired(a.a, a.b, *frames) if a.paired else None
    except ValueError as e:
        sys.exit(f"error: {a.a} and {a.b}: {e}")
    os.makedirs(a.out, exist_ok=True)
    write_text_atomic(os.path.join(a.out, "compare.csv"), m.to_csv(index=False))
    plot(os.path.join(a.out, "compare.png"), m, a.labels)
    cols = ["shape", "v", "F_d_a", "se_a", "n_a", "F_d_b", "se_b", "n_b", "change", "change_se", "effect_a", "effect_b"]
    print(m[cols].to_string(index=False, float_format=lambda x: f"{x:.3g}"))
    if p is not None:
        write_text_atomic(os.path.join(a.out, "paired.csv"), p.to_csv(index=False))
        plot_paired(os.path.join(a.out, "paired.png"), p, a.labels)
        print("\npaired, run by run:")
        print(p.to_string(index=False, float_format=lambda x: f"{x:.3g}"))
        w = p[["wall_a", "wall_b"]].sum()
        print(f"run time: {w.wall_a:.0f} s ({a.labels[0]}) against {w.wall_b:.0f} s ({a.labels[1]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
