"""The travel and window knob, read from finished runs (no new run).

    python -m studies.travel --config results/<p>/config.json [--runs DIR ...] [--study configs/studies/travel.yaml]
                              [--out results/<p>/travel] [--jobs N]
    python -m studies.travel --runs DIR [--runs DIR ...] --study FILE --out DIR     (kept runs only, no profile)

A run's rows up to x do not depend on how far it is driven afterwards (the drive is at constant
velocity from the same start; tests/test_drag.py checks it bit for bit at one thread), so the
first travel_D of a finished run *is* a run of that travel. For each candidate (travel_D, window_D)
of the study file and each finished run long enough for it, this reads the window mean over the
candidate's window and compares it with the run's own (the profile's window), run by run (paired:
the same bed, start and history), and the cost: the run's wall time with its drive cut at the
candidate's travel (set-up and settle kept).

Inputs: the profile's runs (run_list of the config; the missing ones are listed), plus any
`--runs DIR` folder (every meta.json + force.csv below it, e.g. reference/ for the kept LIGGGHTS
runs, compared on their own window). Outputs in --out: travel.csv (one row per run and candidate),
summary.csv (per candidate and velocity), report.md (with an estimate of the profile's sweep time
at each candidate: the measured run walls scaled, scheduled --jobs at a time, longest first),
travel.png.
"""
import heapq
import json
import math
import os
import sys

import pandas as pd

from analysis.config import POS, run_list
from analysis.plotting import save_figure
from dragcore.steady import is_steady, rows_through, steady_mean, window_trend
from studies import skeleton, studyfile
from studies.pool import ROOT, found_runs, read_run, shape_of

STUDY = os.path.join(ROOT, "configs", "studies", "travel.yaml")


def load_study(path):
    """The candidates: [{name, travel_D, window_D}], refused with the value and the allowed range."""
    s = studyfile.load(path, {}, required=("candidates",), free=("candidates",))
    cands = s["candidates"]
    if not isinstance(cands, list):
        studyfile.refuse(path, "`candidates` must be a non-empty list of {name, travel_D, window_D}")
    for c in cands:
        name, t, w = c.get("name"), c.get("travel_D"), c.get("window_D")
        if not isinstance(name, str) or not name:
            studyfile.refuse(path, f"candidate {c!r} has no name")
        studyfile.check(path, f"candidate {name}: travel_D", t, ("float", POS, 100.0, "travel in D"))
        studyfile.check(path, f"candidate {name}: window_D", w, ("floats2", 0.0, t, "steady window [start, end] in D, within the travel"))
        if not w[0] < w[1]:
            studyfile.refuse(path, f"candidate {name}: window_D = {w!r} (allowed: [start, end] with start < end <= travel_D = {t})")
    return cands


def drive_steps_to(h, x_end):
    """Fraction of the drive's steps spent in the rows up to x_end (dragcore.steady.rows_through)."""
    steps = h["steps"].to_numpy(float)
    return float(steps[rows_through(h["x"], x_end)].sum() / steps.sum())


def compare(meta, h, cand, source, label):
    """One row: the run's own window mean against the candidate's, and the candidate's cost."""
    D = meta["config"]["derived"]["D"]
    travel, window = meta["travel"], meta["window"]
    t_c, w_c = cand["travel_D"] * D, [w * D for w in cand["window_D"]]
    if t_c > travel * (1 + 1e-9):
        return None        # the run is shorter than the candidate
    x, F, st = h["x"], h["F_d"], h["steps"]
    Fb, seb, _ = steady_mean(x, F, st, window)
    Fc, sec, _ = steady_mean(x, F, st, w_c)
    tb, tbt = window_trend(x, F, st, window)
    tc, tct = window_trend(x, F, st, w_c)
    frac = drive_steps_to(h, t_c)
    wall = float(meta.get("wall_time_s") or math.nan)
    drive = float(meta.get("drive_wall_time_s") or wall)   # LIGGGHTS: its 1 % settle scaled too
    return {"source": source, "run": label, "solver": meta.get("solver", "yade"), "shape": shape_of(meta),
            "v": float(meta["velocity"]), "shift_x_dp": meta.get("shift_dp", 0.0), "particles": meta.get("particles"),
            "candidate": cand["name"], "travel_D": cand["travel_D"], "window_D": "%g-%g" % tuple(cand["window_D"]),
            "own_window_D": "%g-%g" % (window[0] / D, window[1] / D), "own_travel_D": travel / D,
            "F_own": Fb, "se_own": seb, "F_cand": Fc, "se_cand": sec,
            "rel_change": Fc / Fb - 1 if Fb else math.nan,
            "trend_own": tb, "steady_own": is_steady(tb, tbt), "trend_cand": tc, "steady_cand": is_steady(tc, tct),
            "drive_fraction": frac, "wall_own_s": wall, "wall_cand_s": wall - drive + drive * frac}


def summarise(df):
    rows = []
    for (src, c, v), g in df.groupby(["source", "candidate", "v"], sort=False):
        r = g.rel_change.dropna()
        rows.append({"source": src, "candidate": c, "travel_D": g.travel_D.iloc[0], "window_D": g.window_D.iloc[0],
                     "v": v, "n": len(r), "mean_rel_change": r.mean(), "sd_rel_change": r.std(ddof=1) if len(r) > 1 else math.nan,
                     "max_abs_rel_change": r.abs().max(), "mean_own_block_se_rel": (g.se_own / g.F_own).mean(),
                     "not_steady_own": int((~g.steady_own.astype(bool)).sum()),
                     "not_steady_cand": int((~g.steady_cand.astype(bool)).sum()),
                     "wall_fraction": g.wall_cand_s.sum() / g.wall_own_s.sum()})
    return pd.DataFrame(rows)


def makespan(walls, jobs):
    """Longest-first list scheduling on `jobs` slots: an estimate of a sweep's wall time. make -j
    takes the runs in run_list's order, slowest velocity first, which is this up
    to the shapes' differences (before: shape by shape, quick 86 min estimated, 91 measured)."""
    slots = [0.0] * max(jobs, 1)
    for w in sorted(walls, reverse=True):
        heapq.heappush(slots, heapq.heappop(slots) + w)
    return max(slots)


def shape_separation(df, cand):
    """Per velocity: (roughest shape - sphere) / combined block SE, over the profile's first
    realisation, at the candidate's window (cand None: the run's own)."""
    g = df[df.source == "profile"]
    g = g.drop_duplicates("run") if cand is None else g[g.candidate == cand]
    g = g[g.shift_x_dp == g.shift_x_dp.min()]
    out = {}
    for v, gv in g.groupby("v"):
        sph = gv[gv["shape"] == "sphere"]
        rough = gv[gv["shape"] != "sphere"]
        if sph.empty or rough.empty:
            continue
        r = rough.loc[rough["shape"].str.extract(r"rr([0-9.]+)")[0].astype(float).idxmax()]
        s = sph.iloc[0]
        F, se = ("F_own", "se_own") if cand is None else ("F_cand", "se_cand")
        out[v] = (r[F] - s[F]) / math.hypot(r[se], s[se])
    return out


def plot(path, df):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    srcs = list(dict.fromkeys(df.source))
    fig, axes = plt.subplots(1, len(srcs), figsize=(6 * len(srcs), 4.2), squeeze=False)
    for ax, src in zip(axes[0], srcs):
        g = df[df.source == src]
        cands = list(dict.fromkeys(g.candidate))
        for k, c in enumerate(cands):
            gc = g[g.candidate == c]
            off = 1 + 0.06 * (k - (len(cands) - 1) / 2)
            frac = gc.wall_cand_s.sum() / gc.wall_own_s.sum()
            ax.plot(gc.v * off, 100 * gc.rel_change, "o", alpha=0.6,
                    label=f"{c} (travel {gc.travel_D.iloc[0]:g} D, window {gc.window_D.iloc[0]} D): {100 * frac:.0f} % of the wall time")
        ax.axhline(0, color="k", lw=0.8)
        ax.axhspan(-10, 10, color="g", alpha=0.08)
        ax.set_xscale("log")
        ax.set_xlabel("v (m/s)")
        ax.set_ylabel("window mean: candidate / own - 1 (%)")
        ax.set_title(f"{src}: {g.run.nunique()} runs, own window {g.own_window_D.iloc[0]} D", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def report(df, s, missing, cfg, jobs):
    L = ["# Travel and window, read from finished runs", "",
         "Each candidate's window mean against the run's own window on the same run (paired: same bed, start and "
         "history; a run's first rows do not depend on its travel). The shaded band in travel.png is +-10 %. "
         "Wall time: the run's measured wall with its drive cut at the candidate's travel.", ""]
    if missing:
        L += [f"**{len(missing)} of the profile's runs are not finished and not read**: {', '.join(missing[:8])}"
              + (" ..." if len(missing) > 8 else ""), ""]
    L += ["| source | candidate | window (D) | v (m/s) | n | mean change | SD over runs | max abs | own block SE | not steady own / "
          "cand | wall fraction |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in s.iterrows():
        sd = "–" if math.isnan(r.sd_rel_change) else f"{100 * r.sd_rel_change:.1f} %"
        L.append(f"| {r.source} | {r.candidate} | {r.window_D} | {r.v:g} | {r.n} | {100 * r.mean_rel_change:+.1f} % | {sd} | "
                 f"{100 * r.max_abs_rel_change:.1f} % | {100 * r.mean_own_block_se_rel:.1f} % | {r.not_steady_own} / {r.not_steady_cand} | "
                 f"{100 * r.wall_fraction:.0f} % |")
    prof = df[df.source == "profile"]
    if len(prof):
        own = prof.drop_duplicates("run")
        L += ["", f"## The profile's sweep ({cfg['profile']}, {len(own)} runs, {jobs} at a time, longest first: "
              "an estimate from the measured walls)", "",
              "| candidate | run time (min) | sphere vs roughest shape, in combined block SE, per v |", "|---|---|---|"]
        sep = shape_separation(df, None)
        L.append(f"| own ({own.own_window_D.iloc[0]} D) | {makespan(own.wall_own_s, jobs) / 60:.1f} | "
                 + ", ".join(f"{v:g}: {x:.1f}" for v, x in sep.items()) + " |")
        for c in dict.fromkeys(prof.candidate):
            gc = prof[prof.candidate == c]
            complete = len(gc) == len(own)
            sep = shape_separation(df, c)
            L.append(f"| {c} | {makespan(gc.wall_cand_s, jobs) / 60:.1f}{'' if complete else ' (runs too short left out)'} | "
                     + ", ".join(f"{v:g}: {x:.1f}" for v, x in sep.items()) + " |")
        L += ["", "The bed is built once before the runs (its time is not in this table). Block SE understates the "
              "realisation spread (docs/convergence.md), so the separations are upper bounds on the resolution."]
    return "\n".join(L) + "\n"


NAME, FLAGS, JOBS = "travel", ("study", "out", "jobs"), 2


def arguments(ap):
    ap.add_argument("--config", help="the profile's effective config (results/<p>/config.json); without it only --runs is read")
    ap.add_argument("--runs", action="append", default=[], help="a further folder of finished runs (e.g. reference)")


def run(a):
    cands = load_study(a.study)
    if a.config is None and not (a.runs and a.out):
        sys.exit("error: without --config (a profile's runs) give --runs DIR and --out DIR (kept runs only)")
    if a.config is not None and not os.path.isfile(a.config):
        sys.exit(f"error: config {a.config!r} does not exist (make config PROFILE=...)")
    cfg = json.load(open(a.config)) if a.config else {"profile": None}
    rdir = os.path.dirname(os.path.abspath(a.config)) if a.config else None
    out = a.out or os.path.join(rdir, "travel")
    rows, missing = [], []
    for _, _, _, _, rid in (run_list(cfg) if a.config else []):
        got = read_run(os.path.join(rdir, "runs", rid))
        if got is None:
            missing.append(rid)
            continue
        rows += [r for c in cands if (r := compare(*got, c, "profile", rid))]
    for root in a.runs:
        if not os.path.isdir(root):
            sys.exit(f"error: --runs {root!r} is not a folder")
        for d in found_runs(root):
            got = read_run(d)
            rel = os.path.relpath(d, root)
            src = os.path.basename(os.path.normpath(root)) + "/" + rel.split(os.sep)[0]   # one study of the folder
            rows += [r for c in cands if (r := compare(*got, c, src, rel))]
    if not rows:
        sys.exit(f"error: no finished run long enough for any candidate (profile runs missing: {len(missing)}; "
                 + (f"make runs PROFILE={cfg['profile']} first)" if a.config else f"--runs {a.runs})"))
    df = pd.DataFrame(rows)
    s = summarise(df)
    return skeleton.Outputs(out, tables={"travel.csv": df, "summary.csv": s}, figures={"travel.png": lambda p: plot(p, df)},
                            reports={"report.md": report(df, s, missing, cfg, a.jobs)},
                            message=f"{df.run.nunique()} runs x {len(cands)} candidates -> {out}/report.md"
                                    + (f" ({len(missing)} profile runs not finished)" if missing else ""))


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
