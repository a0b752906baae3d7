"""Two sweeps compared point by point: F_d per (shape, v), their change, and the shape effect in each.

    python -m studies.compare A B --labels "0.2 d_p" "0.1 d_p" --out DIR [--paired]

A and B are folders with a runs.csv as analysis.figures writes it (results/<p>/figures/ or a kept
folder such as reference/quick_figure3/), or as studies.paperbox writes it (a kept reference such as
reference/paper_sphere_matched/: its columns are read under the sweep's names). Points are matched on (shape, v) and averaged over the
realisations each sweep has there. Errors: the standard error over realisations where a point has
two or more, else the run's block SE (which understates the realisation spread: docs/record/convergence.md);
the change B/A - 1 carries both combined. The shape effect is each shape minus the sphere at the same
velocity, in each sweep. Written: compare.csv and compare.png (F_d against v, both sweeps; and the
change with its error bars).

--paired: the two sweeps ran on the same bed build (their bed summaries are equal) from the same
starts, so each run of B has its twin in A, and a knob that changes only the run (dt, say) is
measured run by run: the change is that of the window means, its SE the block SE of the difference
history (the window cut into the same 5 x-blocks in both runs; the two histories' common part, the
bed's own fluctuation, cancels). Where the two histories part as two realisations do (quick below
2 m/s, dt halved: docs/record/convergence.md) that SE understates the change's spread, as one run's block SE
understates the realisation spread. Written beside: paired.csv, paired.png, and for each twin pair
both histories (histories.png: F_d, and the top layer's force where both runs record it, against
x/D) and their means in bands of 0.1 D over the whole travel (bands.csv): where the two part.
"""
import json
import math
import os
import sys

import numpy as np
import pandas as pd

from analysis.plotting import save_figure, shape_style
from dragcore.names import run_id
from dragcore.steady import BLOCKS, mean_se
from kept.identity import BED_FIELDS, same_bed
from studies import skeleton
from studies.pool import read_run


def read_runs(path):
    """A runs.csv, a kept paper-box study's (velocity, F_d_block_se, run: studies.paperbox) under the sweep's
    names (v, F_d_se, run_dir) so both kinds compare."""
    runs = pd.read_csv(path)
    if "velocity" in runs and "v" not in runs:
        runs = runs.rename(columns={"velocity": "v", "F_d_block_se": "F_d_se", "run": "run_dir"})
        if "shift_y_dp" not in runs:
            runs["shift_y_dp"] = 0.0
    return runs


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


def _with_run_folder(runs):
    """runs with `rid`, each run's folder under runs/: a reference's own name, else the sweep's layout."""
    own = runs["run_dir"] if "run_dir" in runs else pd.Series([None] * len(runs), index=runs.index)
    rid = [d if isinstance(d, str) else run_id(r.shape, r.v, r.shift_x_dp, r.shift_y_dp)
           for d, r in zip(own, runs.itertuples())]
    return runs.assign(rid=rid)


def twins(dir_a, dir_b, runs_a, runs_b):
    """The twin runs of two sweeps on the same bed build, each read once: a list of (merged row,
    meta_a, history_a, meta_b, history_b). Raises ValueError on another bed build or no shared run."""
    (ra, bed_a), (rb, bed_b) = _sweep_paths(dir_a), _sweep_paths(dir_b)
    sa, sb = json.load(open(bed_a)), json.load(open(bed_b))
    if not same_bed(sa, sb):
        diff = [k for k in BED_FIELDS if sa.get(k) != sb.get(k)]
        raise ValueError(f"not the same bed build (bed summaries differ in {', '.join(diff)}): "
                         "a paired comparison needs both sweeps on one bed; compare them unpaired")
    key = ["shape", "v", "shift_x_dp", "shift_y_dp"]
    runs_a, runs_b = (_with_run_folder(x) for x in (runs_a, runs_b))
    m = runs_a.merge(runs_b, on=key, suffixes=("_a", "_b"))
    if m.empty:
        raise ValueError("the two sweeps share no run")
    out = []
    for r in m.itertuples():
        got = []
        for base, rid in ((ra, r.rid_a), (rb, r.rid_b)):
            done = read_run(os.path.join(base, rid))
            if done is None:
                raise ValueError(f"{os.path.join(base, rid)}: runs.csv lists it, but it has no meta.json")
            got += done
        out.append((r, *got))
    return out


def paired_table(pairs):
    """Run-by-run change of B against A over twins(): window means, the block SE of the difference."""
    rows = []
    for r, meta_a, h_a, meta_b, h_b in pairs:
        bm = [block_means(h["x"], h["F_d"], h["steps"], meta["window"]) for meta, h in ((meta_a, h_a), (meta_b, h_b))]
        d = bm[1] - bm[0]
        diff, diff_se = mean_se(d)
        rows.append({"shape": r.shape, "v": float(r.v), "shift_x_dp": r.shift_x_dp, "shift_y_dp": r.shift_y_dp,
                     "F_d_a": r.F_d_a, "F_d_b": r.F_d_b, "diff": diff, "diff_se": diff_se,
                     "change": diff / float(bm[0].mean()), "change_se": diff_se / float(bm[0].mean()),
                     "wall_a": getattr(r, "wall_time_s_a", math.nan), "wall_b": getattr(r, "wall_time_s_b", math.nan)})
    return pd.DataFrame(rows)


def paired(dir_a, dir_b, runs_a, runs_b):
    """Run-by-run change of B against A on the same bed build and starts (see the module doc)."""
    return paired_table(twins(dir_a, dir_b, runs_a, runs_b))


def _diameter(meta):
    """The intruder's diameter D from a run's meta.json (its effective config; its x in D), None if not recorded."""
    return ((meta.get("config") or {}).get("derived") or {}).get("D")


def _common_diameter(ma, mb):
    """D where both twins record the same one, else None (their x then not comparable in D)."""
    D = _diameter(ma)
    return D if D is not None and D == _diameter(mb) else None


def _recorded(ha, hb):
    """The history columns drawn and banded: F_d, and the top layer's force where both runs record it."""
    return [c for c in ("F_d", "F_top") if c in ha and c in hb]


def bands(pairs, width_D=0.1):
    """Both twins' means in bands of width_D over the whole travel, per pair of twins() whose metas
    give the same D (x in D); empty where none does."""
    out = []
    for r, ma, ha, mb, hb in pairs:
        D = _common_diameter(ma, mb)
        if D is None:
            continue
        cols = _recorded(ha, hb)
        n = int(np.ceil(max(ha["x"].max(), hb["x"].max()) / D / width_D - 1e-9))
        for i in range(n):
            x0, x1 = i * width_D, (i + 1) * width_D
            row = {"shape": r.shape, "v": r.v, "shift_x_dp": r.shift_x_dp, "x0_D": round(x0, 6), "x1_D": round(x1, 6)}
            for h, k in ((ha, "a"), (hb, "b")):
                xd = h["x"] / D
                sel = h[(xd >= x0 - 1e-9) & ((xd < x1 - 1e-9) | (i == n - 1))]   # the last band holds the end
                row.update({f"{c}_{k}": float(sel[c].mean()) if len(sel) else math.nan for c in cols})
            out.append(row)
    return pd.DataFrame(out)


def plot_histories(path, pairs, labels):
    """One row per pair of twins(): F_d of both runs, and beside it the top layer's force where both record it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ncol = max(len(_recorded(ha, hb)) for _, _, ha, _, hb in pairs)
    fig, axes = plt.subplots(len(pairs), ncol, figsize=(6 * ncol, 3.2 * len(pairs)), squeeze=False)
    for ax_row, (r, ma, ha, mb, hb) in zip(axes, pairs):
        D = _common_diameter(ma, mb)
        scale, unit = (D, "x / D") if D else (1.0, "x (m)")
        cols = _recorded(ha, hb)
        for ax, c in zip(ax_row, cols):
            for h, lab, ls in ((ha, labels[0], "--"), (hb, labels[1], "-")):
                ax.plot(h["x"] / scale, h[c], ls=ls, lw=1, label=lab)
            ax.axvspan(*(np.asarray(ma["window"]) / scale), color="tab:green", alpha=0.12)
            ax.set_xlabel(unit); ax.legend(fontsize=7)
            ax.set_ylabel("F_d (N)" if c == "F_d" else "force on the top layer (N)")
            ax.set_title(f"{r.shape}, {r.v:g} m/s, shift {r.shift_x_dp:g} d_p (same bed and start; window shaded)",
                         fontsize=8)
        for ax in ax_row[len(cols):]:
            ax.axis("off")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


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


NAME, FLAGS = "compare", ("out",)


def arguments(ap):
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--labels", nargs=2, default=["A", "B"])
    ap.add_argument("--paired", action="store_true", help="run by run, on the same bed build (module doc)")


def run(a):
    if a.out is None:
        sys.exit("error: --out DIR is required (the folder of compare.csv, compare.md and the figures)")
    frames = []
    for d in (a.a, a.b):
        p = os.path.join(d, "runs.csv")
        if not os.path.isfile(p):
            sys.exit(f"error: {p} does not exist (a folder with analysis.figures' runs.csv: results/<p>/figures or a kept sweep)")
        frames.append(read_runs(p))
    try:
        m = compare(*frames)
        pairs = twins(a.a, a.b, *frames) if a.paired else None
    except ValueError as e:
        sys.exit(f"error: {a.a} and {a.b}: {e}")
    o = skeleton.Outputs(a.out, tables={"compare.csv": m}, figures={"compare.png": lambda path: plot(path, m, a.labels)}, echo=True)
    cols = ["shape", "v", "F_d_a", "se_a", "n_a", "F_d_b", "se_b", "n_b", "change", "change_se", "effect_a", "effect_b"]
    text = [f"# {a.labels[0]} = `{a.a}` against {a.labels[1]} = `{a.b}`", "",
            m[cols].to_string(index=False, float_format=lambda x: f"{x:.3g}")]
    if pairs is not None:
        p = paired_table(pairs)
        o.tables["paired.csv"] = p
        o.figures["paired.png"] = lambda path: plot_paired(path, p, a.labels)
        b = bands(pairs)
        if not b.empty:                 # no bands where the runs do not record D
            o.tables["bands.csv"] = b
        o.figures["histories.png"] = lambda path: plot_histories(path, pairs, a.labels)
        w = p[["wall_a", "wall_b"]].sum()
        text += ["", "paired, run by run:", p.to_string(index=False, float_format=lambda x: f"{x:.3g}"),
                 f"run time: {w.wall_a:.0f} s ({a.labels[0]}) against {w.wall_b:.0f} s ({a.labels[1]})"]
    o.reports["compare.md"] = "\n".join(text) + "\n"
    return o


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
