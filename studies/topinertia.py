"""The top boundary's inertia against the drag: from the free surface to the paper's fixed layer.

    python -m studies.topinertia [--point LABEL=DIR:VARIANT:MASS ...] [--out reference/topinertia]

How the top of the bed is held is one knob with two ends: no top layer (a free surface under
gravity, inertia 0) and the paper's fixed layer (a top of infinite inertia: the bed cannot dilate).
Between them a lid or a granular layer loaded at 1 kPa with an inertia of `drag.lid_mass` times the
free bed's mass. Each point is a variant of a kept convergence study (its summary.csv: F_d over
realisations with its SE) with the top's inertia it ran at; the sphere body on quick's kept bed in
every one. Written: topinertia.csv (a row per point and velocity), topinertia.md (the table) and
topinertia.png (F_d against the inertia, one line per boundary and velocity, the free surface at
the left edge and the fixed layer at the right).
"""
import math
import os
import sys

import pandas as pd

from analysis.plotting import save_figure
from studies import skeleton
from studies.pool import ROOT

FREE, FIXED = 0.0, math.inf
# (boundary, kept study, variant, the top's inertia in units of the free bed's mass)
POINTS = [
    ("free surface", "reference/convergence_quick-held", "free", FREE),
    ("lid", "reference/convergence_quick-held", "lid0.01", 0.01),
    ("lid", "reference/convergence_quick-held", "base", 0.1),
    ("lid", "reference/convergence_quick-held", "lid1", 1.0),
    ("granular layer", "reference/convergence_quick-layer", "base", 0.1),
    ("granular layer", "reference/convergence_quick-layer", "heavy", 0.725),
    ("fixed layer", "reference/convergence_quick", "base", FIXED),
]


def parse_point(text):
    """'LABEL=DIR:VARIANT:MASS' (MASS a number, 0 for a free surface, inf for a fixed layer)."""
    try:
        label, rest = text.split("=", 1)
        folder, variant, mass = rest.rsplit(":", 2)
        m = float(mass)
    except ValueError:
        sys.exit(f"error: --point {text!r} (allowed: LABEL=DIR:VARIANT:MASS, MASS a number >= 0 or inf)")
    if not m >= 0:
        sys.exit(f"error: --point {text!r}: mass {mass!r} (allowed: >= 0, inf for a fixed layer)")
    return label, folder, variant, m


def collect(points):
    rows = []
    for label, folder, variant, mass in points:
        path = os.path.join(ROOT, folder, "summary.csv")     # an absolute folder stands as it is
        if not os.path.isfile(path):
            sys.exit(f"error: {path} does not exist (a kept convergence study: make convergence ... --keep)")
        s = pd.read_csv(path)
        s = s[s.variant == variant]
        if s.empty:
            sys.exit(f"error: {path} has no variant {variant!r}")
        for r in s.itertuples():
            rows.append({"boundary": label, "study": folder, "variant": variant, "top_inertia": mass,
                         "velocity": float(r.velocity), "n": int(r.n), "F_d": float(r.F_d), "F_d_se": float(r.F_d_se)})
    return pd.DataFrame(rows).sort_values(["velocity", "top_inertia", "boundary"]).reset_index(drop=True)


def inertia_text(m):
    return "0 (free surface)" if m == FREE else "∞ (fixed)" if m == FIXED else f"{m:g}"


def table(df):
    vs = sorted(df.velocity.unique())
    L = ["| boundary | top inertia (free bed's mass) | " + " | ".join(f"F̄_d at {v:g} m/s (N)" for v in vs) + " |",
         "|---|---|" + "---|" * len(vs)]
    rank = {b: i for i, b in enumerate(dict.fromkeys(df.sort_values("top_inertia").boundary))}
    keys = sorted(df.groupby(["boundary", "top_inertia"]).groups, key=lambda k: (rank[k[0]], k[1]))
    for b, m in keys:
        g = df[(df.boundary == b) & (df.top_inertia == m)]
        cells = []
        for v in vs:
            r = g[g.velocity == v]
            se = "" if r.empty or not math.isfinite(r.F_d_se.iloc[0]) or r.n.iloc[0] < 2 else f" ± {r.F_d_se.iloc[0]:.2g}"
            cells.append("" if r.empty else f"{r.F_d.iloc[0]:.3g}{se} (n = {r.n.iloc[0]})")
        L.append(f"| {b} | {inertia_text(m)} | " + " | ".join(cells) + " |")
    return L


def plot(path, df):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    finite = df[(df.top_inertia > 0) & (df.top_inertia < FIXED)].top_inertia
    lo, hi = finite.min() / 4, finite.max() * 4          # where the two ends are drawn
    x = df.top_inertia.clip(lower=lo, upper=hi).where(df.top_inertia > 0, lo)
    d = df.assign(x=x.where(df.top_inertia < FIXED, hi))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    colors = {v: c for v, c in zip(sorted(d.velocity.unique()), plt.cm.viridis([0.1, 0.4, 0.65, 0.9]))}
    markers = {"free surface": "v", "lid": "o", "granular layer": "s", "fixed layer": "^"}
    for v, g in d.groupby("velocity"):
        g = g.sort_values("x")
        # the lid's line runs from the free surface to the fixed layer; the granular layer's apart
        main = g[g.boundary != "granular layer"]
        ax.plot(main.x, main.F_d, "-", color=colors[v], lw=0.8, alpha=0.6)
        lay = g[g.boundary == "granular layer"]
        ax.plot(lay.x, lay.F_d, ":", color=colors[v], lw=1.0, alpha=0.8)
        for b, h in g.groupby("boundary"):
            ax.errorbar(h.x, h.F_d, yerr=h.F_d_se, fmt=markers.get(b, "o"), color=colors[v], ms=6, capsize=2,
                        label=f"{v:g} m/s" if b == "lid" else None)
    for b, mk in markers.items():
        ax.plot([], [], mk, color="grey", label=b)
    ax.set_xscale("log"); ax.set_yscale("log")
    decades = [10.0 ** k for k in range(math.ceil(math.log10(lo * 1.01)), math.floor(math.log10(hi / 1.01)) + 1)]
    ax.set_xticks([lo] + decades + [hi])
    ax.set_xticklabels(["free"] + [f"{t:g}" for t in decades] + ["fixed"])
    ax.minorticks_off()
    ax.set_xlabel("the top's inertia (units of the free bed's mass; lid: solid, granular layer: dotted)")
    ax.set_ylabel("F̄_d (N), sphere, mean ± SE over realisations")
    ax.set_title("From a free surface to the paper's fixed layer (quick's bed)", fontsize=10)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)


NAME, FLAGS = "topinertia", ("out",)
OUT = os.path.join(ROOT, "reference", "topinertia")


def arguments(ap):
    ap.add_argument("--point", action="append", help="LABEL=DIR:VARIANT:MASS (default: the kept quick, quick-held, quick-layer studies)")


def run(a):
    df = collect([parse_point(p) for p in a.point] if a.point else POINTS)
    text = ["# The drag against the top boundary's inertia", "",
            "The sphere as one YADE sphere body on quick's kept bed (20 × 14 × 20 d_p), the top of the bed held "
            "at 1 kPa by a lid or a granular layer of the given inertia (units of the free bed's mass; the top "
            "layer's own spheres weigh 0.11 of it), left free (a free surface) or fixed (the paper's scene). "
            "Mean ± SE over realisations (n) from the kept convergence studies named in topinertia.csv. "
            "`python -m studies.topinertia` rebuilds it.", ""] + table(df) + ["", "![F_d against the top's inertia](topinertia.png)", ""]
    return skeleton.Outputs(a.out or OUT, tables={"topinertia.csv": df}, figures={"topinertia.png": lambda p: plot(p, df)},
                            reports={"topinertia.md": "\n".join(text)}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
