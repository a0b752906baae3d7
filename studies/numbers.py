"""The numbers the README and the manual quote about kept results, written from the kept files
(nothing typed by hand).

    python -m studies.numbers            # rewrite every page's generated blocks in place (PAGES)
    python -m studies.numbers --check    # exit 1, naming each block, when a page's differ

A generated block sits between `<!-- numbers:NAME -->` and `<!-- /numbers:NAME -->`; everything
between is replaced. The blocks read the kept sweeps' summary.md (written from their runs by
`make claims`), the paper box's paperscene.csv, the tie's compare.csv and the kept studies' CSVs.
"""
import glob
import json
import math
import os
import re
import sys

import pandas as pd

from analysis import fits, results
from analysis.claims import CLAIMS, LONG_HEADER, STEADY_CLAIMS, read_claims
from analysis.config import shape_names
from dragcore.bands import for_velocity
from dragcore.steady import mean_se, steady_mean
from dragcore.steadystart import SHORTEST_D
from studies import skeleton

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "reference")
README = os.path.join(ROOT, "README.md")
LONG = os.path.join(REF, "paper_sphere_norolldamp_8D", "steadystart", "summary.csv")   # the paper box's long runs

SHORT = {"transition": "a transition near 1 m/s", "r2": "R² > 0.98", "alpha1": "α1 rising with R_r",
         "alpha2": "α2 rising with R_r", "rr_over_df": "α2 more R_r's than D_f's",
         "shape": "the shape effect resolved at every velocity", "quad": "quadratic above 1 m/s",
         "cd_falls": "C_d falling at low Fr", "cd_levels": "C_d levelling above Fr 10",
         "inertial": "a larger shape effect when inertial"}
BY_TEXT = {text: SHORT[key] for key, text in CLAIMS.items()}
WORDS = [("yes", "holds"), ("no", "does not hold"), ("unresolved", "unresolved"), ("n/a", "not judged (too few steady points)")]

# the scenes whose verdicts the README lists: (label, kept folder, what the scene is)
SCENES = [("quick-held", "quick-held_figure3", "the bed held at 1 kPa by a lid, 20 × 14 × 20 d_p, 5 shapes"),
          ("quick-r2", "quick-r2_figure3", "the paper's fixed layers, 20 × 14 × 20 d_p, 3 shapes"),
          ("paper box", "paperscene", "the paper's box and fixed layers in LIGGGHTS, the sphere and D_f 2.6, R_r 0.2")]


def word(verdict):
    v = verdict.replace("*", "").strip().lower()
    for w, _ in WORDS:
        if v.startswith(w):
            return w
    return "n/a"


def steady_count(folder):
    text = open(os.path.join(folder, "summary.md"), encoding="utf-8").read()
    m = re.search(r"Steady window: (\d+) of (\d+) points steady", text)
    if m:
        return int(m.group(1)), int(m.group(2))
    t = pd.read_csv(os.path.join(folder, "paperscene.csv"))
    return int(t["steady"].astype(bool).sum()), len(t)


def said(rows):
    """'holds: ...; does not hold: ...' of claims-table rows, in the README's short words."""
    return "; ".join(f"{say}: {', '.join(got)}" for w, say in WORDS
                     for got in [[BY_TEXT.get(c, c) for c, _, v in rows if word(v) == w]] if got)


def verdicts_block():
    L = []
    for label, name, what in SCENES:
        folder = os.path.join(REF, name)
        rows = read_claims(folder)
        n_ok, n = steady_count(folder)
        L.append(f"- **{label}** ({what}; {n_ok} of {n} points steady, the rest left out): " + said(rows) + ".")
        steady = read_claims(folder, after=STEADY_CLAIMS)
        if steady:   # the paper box judged again with its long runs' steady windows (studies.paperscene --long)
            L.append(f"  On the steady windows of its long runs in place of their early ones ({folder_rel(folder)}/summary.md): "
                     + said(steady) + ".")
        elif os.path.isfile(LONG) and LONG_HEADER in open(os.path.join(folder, "summary.md"), encoding="utf-8").read():
            early = ", ".join(sorted(set(pd.read_csv(LONG).early_window_D.str.replace("-", "–"))))
            L.append(f"  These verdicts rest on the early windows ({early} D): no long run of this box found a steady state "
                     f"to judge them on instead ({folder_rel(folder)}/summary.md, Long runs).")
    return "\n".join(L)


def folder_rel(folder):
    return os.path.relpath(folder, ROOT)


def fmt_n(x):
    return f"{x:,.0f}" if abs(x) >= 100 else f"{x:.3g}"


def fmt_se(x):
    """Two significant figures, without an exponent."""
    r = float(f"{x:.2g}")
    return f"{r:,.0f}" if r >= 10 else f"{r:g}"


def label(shape):
    m = re.match(r"df([\d.]+)_rr([\d.]+)", shape)
    return f"D_f {m.group(1)}, R_r {m.group(2)}" if m else shape


def paperbox_block():
    t = pd.read_csv(os.path.join(REF, "paperscene", "paperscene.csv"))
    L = []
    for shape, g in t.groupby("shape", sort=False):
        g = g.sort_values("v")
        pts = ", ".join(f"{fmt_n(r.F_d)} ± {fmt_se(r.F_d_se)} N at {r.v:g} m/s" + ("" if r.steady else " (not steady)")
                        for r in g.itertuples())
        L.append(f"the {label(shape)}: {pts}")
    sp = t[t["shape"] == "sphere"].set_index("v")
    ro = t[t["shape"] != "sphere"].set_index("v")
    common = sorted(set(sp.index) & set(ro.index))
    ratio = []
    for v in common:
        r = ro.F_d[v] / sp.F_d[v]
        se = r * math.hypot(ro.F_d_se[v] / ro.F_d[v], sp.F_d_se[v] / sp.F_d[v])
        z = (ro.F_d[v] - sp.F_d[v]) / math.hypot(ro.F_d_se[v], sp.F_d_se[v])
        ratio.append(f"{r:.2f} ± {se:.2f}× at {v:g} m/s ({z:.1f} combined SE)")
    raw = [e for _, g in t.groupby("shape", sort=False) for *_, e in fits.raw_exponents(g)]
    v0 = float(t.v.min())     # F_0 of Eq. 3: the scene's slowest point, as studies.paperscene takes it
    eq3 = [(s, f) for s, g in t.groupby("shape", sort=False) for f in [fits.eq3_from(g, v0)] if f]
    top, bot = t["F_top_over_pA"].dropna(), t["F_bottom_over_pA"].dropna()
    n_ok = int(t["steady"].astype(bool).sum())
    tie = pd.read_csv(os.path.join(REF, "paper_tie", "compare.csv")).iloc[0]
    txt = ("Mean drag (± SE over realisations, or one run's block SE where there is one): " + "; ".join(L) + ". "
           f"The rough shape over the sphere: {', '.join(ratio)}. "
           f"{n_ok} of {len(t)} points pass the steadiness test; the others fall through their windows. "
           f"The drag grows as v^{min(raw):.2f} to v^{max(raw):.2f} between neighbouring velocities, not as v²; "
           f"Eq. 3 through every point (F_0 the {v0:g} m/s point): " + ", ".join(f"{label(s)} R² = {f[2]:.3f}" for s, f in eq3) + ". "
           f"The fixed top layer carries {top.min():,.0f}–{top.max():,.0f} × the 1 kPa load p Lx Ly, the bottom layer "
           f"{bot.min():,.0f}–{bot.max():,.0f} ×. YADE in the same box (the sphere at {tie.v:g} m/s, the same bed, start and law "
           f"as a LIGGGHTS run): {tie.F_d_b:,.0f} ± {tie.se_b:,.0f} N against LIGGGHTS' {tie.F_d_a:,.0f} ± {tie.se_a:,.0f} N, "
           f"{100 * tie.change:+.1f} ± {100 * tie.change_se:.1f} %.")
    return txt + long_runs()


def long_runs():
    """The paper box driven far (studies.steadystart over the kept long runs): where each settles."""
    p = LONG
    if not os.path.isfile(p):
        return ""
    t = pd.read_csv(p)
    t = t[t.travel_D >= SHORTEST_D - 1e-9].sort_values("travel_D")
    parts = []
    for r in t.itertuples():
        early = r.early_window_D.replace("-", "–")
        head = f"the {label(r.shape)} at {r.v:g} m/s driven {r.travel_D:.0f} D (window {early} D: {fmt_n(r.F_early)} N)"
        if math.isnan(r.start_D):
            tail = ""
            if math.isfinite(getattr(r, "F_last_D", math.nan)):
                change = 100 * (r.F_last_D / r.F_early - 1)
                tail = (f"; its last 1 D reads {fmt_n(r.F_last_D)} ± {fmt_se(r.se_last_D)} N ({change:+.0f} %), "
                        f"the top layer at {r.F_top_over_pA_last_D:,.0f} × p Lx Ly, still falling")
            parts.append(f"{head}: no steady state within {r.travel_D:.0f} D{tail}")
        else:
            parts.append(f"{head}: steady from {r.start_D:g} D at {fmt_n(r.F_steady)} ± {fmt_se(r.se_steady)} N "
                         f"({100 * r.steady_over_early:+.0f} % on the early window; the top layer then at "
                         f"{r.F_top_over_pA_steady:,.0f} × p Lx Ly)")
    return (" Driven further, one run each (two consecutive 1 D windows agreeing within 2 combined SE and 5 %, "
            "the rest of the run not trending: reference/paper_sphere_norolldamp_8D/steadystart/): " + "; ".join(parts) + ".")


def rng(vals, fmt):
    vals = list(vals)
    return f"{fmt(min(vals))}–{fmt(max(vals))}"


def scene_block():
    f = pd.read_csv(os.path.join(REF, "fields_quick", "fields.csv"))
    held = []
    for name in ("quick-held", "quick-pistons", "quick-layer"):
        s = pd.read_csv(os.path.join(REF, f"convergence_{name}", "summary.csv"))
        held.append(s[s["variant"] == "base"].set_index("velocity"))
    at = {v: [h.F_d[v] for h in held if v in h.index] for v in (1.0, 3.0)}
    ns = sorted({int(h.n[v]) for h in held for v in (1.0, 3.0) if v in h.index})
    n_txt = f"{ns[0]} realisations each" if len(ns) == 1 else f"{ns[0]}-{ns[-1]} realisations"
    return (f"With the fixed layers of quick the top layer carries {rng(f.F_top_over_pA, lambda x: f'{x:.0f}')} × the "
            f"1 kPa load and {rng(100 * f.drag_long, lambda x: f'{x:.0f}')} % of the drag comes from enduring contacts "
            f"(the sphere and D_f 2.6, R_r 0.2 at {', '.join(f'{v:g}' for v in sorted(set(f.v)))} m/s, reference/fields_quick/). "
            f"Held at 1 kPa by a lid, by pistons or by a granular layer, the sphere reads "
            f"{rng(at[1.0], lambda x: f'{x:.1f}')} N at 1 m/s and {rng(at[3.0], lambda x: f'{x:.1f}')} N at 3 m/s "
            f"({n_txt}, reference/convergence_quick-held, -pistons, -layer).")


def fmt_point(F, se):
    """A mean and its SE at the SE's second significant figure."""
    d = max(0, 1 - math.floor(math.log10(se))) if se > 0 else 2
    return f"{F:,.{d}f} ± {se:,.{d}f}"


def sweep_table(folder):
    """(config, the kept sweep's points: one row per shape and velocity, analysis.results' aggregate
    of its kept runs, the same numbers its figure3.csv holds, missing run ids)."""
    cfg = json.load(open(os.path.join(folder, "config.json")))
    runs, _, missing = results.load(cfg, folder)
    return cfg, (results.aggregate(runs) if len(runs) else pd.DataFrame()), runs, missing


def shape_table(cfg, t, cell, extra=None):
    """A markdown table, a row per velocity of the config and a column per shape; cell(row) -> text."""
    shapes = [s["name"] for s in cfg["shapes"]] if "shapes" in cfg else list(dict.fromkeys(t["shape"]))
    head = ["v (m/s)"] + ([extra[0]] if extra else []) + [label(s) for s in shapes]
    L = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for v in cfg["drag"]["velocities"]:
        cells = [f"{v:g}"] + ([extra[1](v)] if extra else [])
        for s in shapes:
            r = t[(t["shape"] == s) & (t.v == v)] if len(t) else t
            cells.append(cell(r.iloc[0]) if len(r) else "–")
        L.append("| " + " | ".join(cells) + " |")
    return L


def quickheld_block():
    """quick-held's Figure 3 as a table (reference/quick-held_figure3)."""
    folder = os.path.join(REF, "quick-held_figure3")
    cfg, t, _, missing = sweep_table(folder)
    ns = sorted(set(t.n))
    L = shape_table(cfg, t, lambda r: fmt_point(r.F_d, r.F_d_se) + ("" if r.steady else " †"))
    return "\n".join(L + ["", f"F̄_d in N ± the SE over the {'/'.join(map(str, ns))} realisations "
                             f"({len(missing)} runs missing); † not steady in its window (left out of the fits and verdicts)."])


def quickheld_says_block():
    """What quick-held's Figure 3 says, read from its points (reference/quick-held_figure3)."""
    folder = os.path.join(REF, "quick-held_figure3")
    cfg, t, _, _ = sweep_table(folder)
    by = t.set_index(["shape", "v"])
    rough, sphere = "df2.6_rr0.2_s1", "sphere"

    def span(vs):
        g = t[t.v.isin(vs)]
        return rng(g.F_d, lambda x: f"{x:.2g}" if x < 10 else f"{x:.0f}")

    def diff(a, b, v):
        A, B = by.loc[(a, v)], by.loc[(b, v)]
        return A.F_d - B.F_d, (A.F_d - B.F_d) / math.hypot(A.F_d_se, B.F_d_se), A.F_d / B.F_d - 1
    vs = cfg["drag"]["velocities"]
    low = [v for v in vs if v <= 2.0]
    n_ok, n = steady_count(folder)
    eff = ", ".join(f"{d:+.3g} N ({z:.1f} SE) at {v:g}" for v in vs for d, z, _ in [diff(rough, sphere, v)]) + " m/s"
    top = [v for v in vs if v >= 3.0]
    dfe = ", ".join(f"{100 * r:+.0f} % ({z:.1f} SE) at {v:g}" for v in top for _, z, r in [diff(rough, "df2.2_rr0.2_s1", v)])
    rre = ", ".join(f"{100 * r:+.0f} % ({z:.1f} SE) at {v:g}" for v in top for _, z, r in [diff(rough, "df2.6_rr0.1_s1", v)])
    below = [f"{v:g}" for v in vs if by.loc[("df2.2_rr0.1_s1", v)].F_d <= by.loc[(sphere, v)].F_d]
    return (f"- **A plateau, then a steep rise**: every shape reads {span(low)} N from {min(low):g} to {max(low):g} m/s, "
            f"{span([3.0])} N at 3 m/s and {span([5.0])} N at 5 m/s.\n"
            f"- **The roughest shape over the sphere** (D_f 2.6, R_r 0.2; combined SE): {eff}.\n"
            f"- **D_f and R_r** at 3 and 5 m/s: D_f 2.2 → 2.6 at R_r 0.2 {dfe} m/s; R_r 0.1 → 0.2 at D_f 2.6 {rre} m/s. "
            f"D_f 2.2, R_r 0.1 reads at or below the sphere at {', '.join(below) or 'no velocity'} m/s.\n"
            f"- **The claims** ({n_ok} of {n} points steady; the rest left out of the fits and verdicts, summary.md there): "
            f"{said(read_claims(folder))}.")


def held_block():
    """The converged held sweep so far (reference/held_figure3): every kept point, what is missing, what it cost."""
    folder = os.path.join(REF, "held_figure3")
    cfg, t, runs, missing = sweep_table(folder)
    young = lambda v: f"{for_velocity(cfg, v)['material']['young']:.3g}".replace("e+0", "e").replace("e+", "e")
    n_all = len(runs) + len(missing)
    L = shape_table(cfg, t, lambda r: fmt_point(r.F_d, r.F_d_se) + f" ({int(r.n)})" + ("" if r.steady else " †"),
                    extra=("E (Pa)", young))
    done = runs.groupby("v").size().to_dict() if len(runs) else {}
    return "\n".join([f"Kept so far: **{len(runs)} of {n_all} runs** (reference/held_figure3/; keep.json lists the missing), "
                      f"{runs.wall_time_s.sum() / 3600:.1f} h of run time at {rng(runs.us_per_particle_step, lambda x: f'{x:.1f}')} µs "
                      f"per particle-step (one thread a run; " + ", ".join(f"{n} at {v:g} m/s" for v, n in sorted(done.items())) + "). "
                      "F̄_d in N ± the SE over its realisations (n), or one run's block SE where n = 1 (which understates "
                      "the spread); † not steady in its window; – not run yet. Figure: reference/held_figure3/figure3.png "
                      "(`python -m kept.claims reference/held_figure3 --only figure3`).", ""] + L + ["", drift(runs, folder)])


def half_changes(folder):
    """Each kept run's window mean (dragcore.steady's) over its second half against its first."""
    out = []
    for meta_p in sorted(glob.glob(os.path.join(folder, "runs", "*", "v*", "*", "meta.json"))):
        m = json.load(open(meta_p))
        h = pd.read_csv(os.path.join(os.path.dirname(meta_p), "force.csv"))
        w0, w1 = m["window"]
        mid = (w0 + w1) / 2
        (fa, *_), (fb, *_) = (steady_mean(h.x, h.F_d, h.steps, half) for half in ((w0, mid), (mid, w1)))
        out.append(fb / fa - 1)
    return out


def drift(runs, folder):
    """The runs' trends over their windows, pooled: a common drift no single run's test resolves."""
    hm, hse = mean_se(half_changes(folder))
    tr = runs.trend_rel.astype(float)
    m, se = mean_se(tr)
    mt, set_ = mean_se(runs.trend_t.astype(float))
    falling = int((tr < 0).sum())
    return (f"The change of F_d over each run's window (the steadiness test's trend): {falling} of {len(tr)} kept runs fall, "
            f"mean {minus(f'{100 * m:+.0f}')} ± {100 * se:.0f} % (SE over the runs; {abs(m) / se:.1f} SE from none), the trend's "
            f"t statistic {minus(f'{mt:+.2f}')} ± {set_:.2f} on average. Each run's test (more than 10 % at more than 3 SE) "
            f"passes {int(runs.steady.astype(bool).sum())} of them. The window's second half against its first: "
            f"{minus(f'{100 * hm:+.0f}')} ± {100 * hse:.0f} % on average. A common drift below what one run resolves is not "
            "excluded; if it is real the windows start before the drag has settled, and the travel needs measuring again.")


def held_status_block():
    """One line for the README: how far the converged held sweep has got."""
    folder = os.path.join(REF, "held_figure3")
    cfg, t, runs, missing = sweep_table(folder)
    got = sorted(set(runs.v)) if len(runs) else []
    _, pts = default_vs_held()
    rs, rq = held_ratios(pts)
    vs_default = (f" At the {len(pts)} points computed so far it reads {min(rs):.1f}–{max(rs):.1f}× the pressure-held "
                  f"quick-held's" + (f" and {min(rq):.2f}–{max(rq):.2f}× the default quick's (fixed layers)" if rq else "")
                  + ": neither small scene gives the converged one's numbers (docs/pressure-held.md).") if pts else ""
    return (f"The converged held scene (`held`: 40 × 28 × 30 d_p, E by velocity) is being computed, cheapest runs first: "
            f"**{len(runs)} of {len(runs) + len(missing)} runs** kept so far, at {', '.join(f'{v:g}' for v in got) or 'no'} m/s "
            f"(reference/held_figure3/figure3.png; the table in docs/pressure-held.md). Its claims are judged when every "
            f"point has its runs." + vs_default)


def minus(text):
    """The manual's typographic minus (the README's and the pages' prose use it)."""
    return text.replace("-", "−")


def pct(x, d=1):
    return minus(f"{100 * x:+.{d}f} %")


def pm(m, se, d=1):
    """A relative mean and its SE in per cent: '+0.9 ± 3.1 %'."""
    return minus(f"{100 * m:+.{d}f} ± {100 * se:.{d}f} %")


def span_pct(xs):
    return minus(f"{100 * min(xs):+.1f} to {100 * max(xs):+.1f} %")


def rel(x):
    """A relative difference: per cent, or the raw ratio where it is below 1e-4 (a last-digit agreement)."""
    return pct(x, 2) if abs(x) >= 1e-4 else f"{minus(f'{x:+.1e}')} (relative)"


def pieces_block():
    """The cross-check at 1 m/s piece by piece (reference/validation_pieces_ci: the mesh, a sphere body)."""
    folder = os.path.join(REF, "validation_pieces_ci")
    got = {k: json.load(open(os.path.join(folder, k, "comparison_a.json")))[0] for k in ("mesh", "body")}
    what = {"mesh": ("the mesh (comparison A, `--a-only`)", "the bed's law and integration, and the intruder contact"),
            "body": ("the intruder as one sphere body (`--intruder-body`)", "the bed's law and integration only")}
    L = ["| piece | what differs between the solvers | YADE / LIGGGHTS − 1, mean ± SE (median; positive of n) "
         "| paired verdict | loading ramps, mean ± SE (range) |", "|---|---|---|---|---|"]
    for k in ("mesh", "body"):
        c = got[k]
        r = sorted(c["paired_rel_diffs"])
        med = (r[(len(r) - 1) // 2] + r[len(r) // 2]) / 2
        rm, rse = mean_se(c["ramp_rel_diffs"])
        L.append(f"| {what[k][0]} | {what[k][1]} | **{pm(c['paired_mean'], c['paired_se'])}** "
                 f"({pct(med)}; {sum(x > 0 for x in r)} of {len(r)}) | {c['verdict']} "
                 f"| {pm(rm, rse)} ({span_pct(c['ramp_rel_diffs'])}) |")
    d = [a - b for a, b in zip(got["mesh"]["paired_rel_diffs"], got["body"]["paired_rel_diffs"])]
    dm, dse = mean_se(d)
    L.append(f"| their difference, per realisation | the intruder contact's share | {pm(dm, dse)} "
             f"({sum(x > 0 for x in d)} of {len(d)} positive) | – | – |")
    return "\n".join(L + ["", f"At {got['mesh']['velocity']:g} m/s, {len(d)} realisations (the ci bed shifted along x), "
                              "the same bed and start in both solvers; reference/validation_pieces_ci/ (README.md: the bed, "
                              "the commit, the commands)."])


EDGE_CASES = [("flat2", "flat plate, 2 triangles"), ("flatfine", "flat plate, fine triangles"),
              ("sphere_0.0005r", "sphere, 0.0005 r"), ("sphere_0.005r", "sphere, 0.005 r"), ("sphere_0.05r", "sphere, 0.05 r")]


def edgesweep_block():
    """One still sphere under a sliding mesh, both solvers (reference/edgesweep_ci and its quick/, curvature10/)."""
    base = os.path.join(REF, "edgesweep_ci")
    t = {k: pd.read_csv(os.path.join(base, *sub, "summary.csv")).set_index("case")
         for k, sub in (("ci", ()), ("quick", ("quick",)), ("curv", ("curvature10",)))}
    L = ["| mesh and overlap | triangles (ci / 0.1 d_p) | J_x single / LIGGGHTS − 1: ci mesh (0.2 d_p) | the paper's mesh (0.1 d_p) "
         "| ci mesh, LIGGGHTS `curvature 10` | contact steps single / LIGGGHTS (ci, curvature 10) |", "|---|---|---|---|---|---|"]
    for case, text in EDGE_CASES:
        a, q, c = t["ci"].loc[case], t["quick"].loc[case], t["curv"].loc[case]
        L.append(f"| {text} | {int(a.triangles):,} / {int(q.triangles):,} | {rel(a.Jx_ratio_minus_1)} | {rel(q.Jx_ratio_minus_1)} "
                 f"| {rel(c.Jx_ratio_minus_1)} | {int(c.contact_steps_project):,} / {int(c.contact_steps_liggghts):,} |")
    s = t["ci"]
    worst = s.loc["sphere_0.05r"]
    return "\n".join(L + ["", f"On the ci mesh at 0.05 r LIGGGHTS' force along the drive reaches {worst.ratio_max:.1f}× the single "
                              f"contact's on some steps; its largest ratio on the paper's mesh is "
                              f"{t['quick'].loc['sphere_0.05r'].ratio_max:.1f}×. "
                              "reference/edgesweep_ci/ (report.md, provenance.json: config, commit, LIGGGHTS version)."])


def inbed_block():
    """The single contact against a sphere body in the ci bed (reference/inbed_ci)."""
    folder = os.path.join(REF, "inbed_ci")
    cmp = json.load(open(os.path.join(folder, "comparison.json")))
    keep = json.load(open(os.path.join(folder, "keep.json")))
    L = ["| v (m/s) | variant | F̄_d over n (N) | sphere body (N) | diff | rule: max(3 %, 2 combined SE) | detectable (2 SE) "
         "| paired diff, sd (N) | ramp, paired mean ± SE | ramp, worst realisation | missed | cost / sphere body |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in cmp:
        L.append(f"| {c['velocity']:g} | {c['variant']} | {c['F_d_mean']:.1f} ± {fmt_se(c['F_d_se'])} ({c['realisations']}) "
                 f"| {c['ref_mean']:.1f} ± {fmt_se(c['ref_se'])} | {pct(c['rel_diff'])} | {'pass' if c['within'] else 'fail'} "
                 f"({c['tolerance']:.0f} N) | {100 * c['detectable_rel']:.0f} % "
                 f"| {minus(format(c['paired_diff_mean'], '+.1f'))}, {c['paired_diff_sd']:.0f} "
                 f"| {pm(c['ramp_mean'], c['ramp_se'])} ({'pass' if c['ramp_within'] else 'fail'}) "
                 f"| {100 * c['ramp_max_abs']:.1f} % | {c['missed']} | ×{c['cost_ratio']:.2f} |")
    return "\n".join(L + ["", f"The ci bed {keep['bed']}, {keep['runs']} runs, kept {keep['kept_at'][:10]} at commit "
                              f"{keep['keeping_commit'][:7]}: reference/inbed_ci/ (report.md, inbed.csv, inbed.png)."])


FIELD_COLS = [("F_d (N)", lambda r: fmt_n(r.F_d)), ("φ far", lambda r: f"{r.phi_far:.3f}"), ("φ wake", lambda r: f"{r.phi_wake:.3f}"),
              ("p far / p0", lambda r: fmt_n(r.p_far_over_p0)), ("p front / p0", lambda r: fmt_n(r.p_front_over_p0)),
              ("front", lambda r: f"{r.drag_front:.2f}"), ("sliding", lambda r: f"{r.drag_sliding:.2f}"),
              ("long-term", lambda r: f"{r.drag_long:.2f}"), ("median age (t_c)", lambda r: fmt_n(r.age_median_tc)),
              ("λ (d_p)", lambda r: "–" if math.isnan(r.decay_length_dp) else f"{r.decay_length_dp:.1f}"),
              ("F_top / p A", lambda r: fmt_n(r.F_top_over_pA))]


def fields_block():
    """The kept fields of quick (fixed layers) and quick-held (a lid at 1 kPa): reference/fields_quick*/fields.csv."""
    scenes = [("fixed", pd.read_csv(os.path.join(REF, "fields_quick", "fields.csv"))),
              ("held", pd.read_csv(os.path.join(REF, "fields_quick-held", "fields.csv")))]
    L = ["| scene | shape | v (m/s) | " + " | ".join(h for h, _ in FIELD_COLS) + " |", "|" + "---|" * (3 + len(FIELD_COLS))]
    for name, t in scenes:
        for r in t.assign(rough=t["shape"] != "sphere").sort_values(["rough", "shape", "v"]).itertuples():   # the sphere first
            L.append(f"| {name} | {label(r.shape)} | {r.v:g} | " + " | ".join(f(r) for _, f in FIELD_COLS) + " |")
    f, h = scenes[0][1], scenes[1][1]
    pc = lambda x: f"{100 * x:.0f}"
    sweep = pd.read_csv(os.path.join(REF, "quick_figure3", "figure3.csv")).set_index(["shape", "v"])
    vs = []
    for r in f.itertuples():
        s = sweep.loc[(r.shape, r.v)]
        z = (r.F_d - s.F_d) / math.hypot(r.F_d_se, s.F_d_se)
        vs.append(f"{label(r.shape)} at {r.v:g} m/s {fmt_n(r.F_d)} against {fmt_n(s.F_d)} N ({minus(f'{z:+.1f}')} combined SE)")
    lam = [f"{r.decay_length_dp:.1f} d_p ({name}, {label(r.shape)} at {r.v:g} m/s)"
           for name, t in scenes for r in t.itertuples() if not math.isnan(r.decay_length_dp)]
    seg = f.seguin_dp.iloc[0]
    text = [
        f"- **Fixed layers**: {rng(f.drag_long, pc)} % of the drag from enduring contacts (older than 10 t_c), "
        f"{rng(f.drag_sliding, pc)} % from sliding ones, drag-weighted median contact age "
        + ", ".join(f"{rng(g.age_median_tc, fmt_n)} t_c at {v:g} m/s" for v, g in f.groupby("v"))
        + f"; the bed far from the intruder at {rng(f.p_far_over_p0, fmt_n)} p0, "
        f"the top layer carrying {rng(f.F_top_over_pA, fmt_n)} × p A.",
        f"- **Held at 1 kPa**: {rng(h.drag_long, pc)} % from enduring contacts, {rng(h.drag_sliding, pc)} % from sliding ones, "
        f"median age {rng(h.age_median_tc, lambda x: f'{x:.2g}')} t_c; "
        f"the bed far from it at {rng(h.p_far_over_p0, lambda x: f'{x:.2g}')} p0, "
        f"the lid carrying {rng(h.F_top_over_pA, lambda x: f'{x:.2f}')} × p A.",
        f"- **The wake** (φ one D behind): {rng(h.phi_wake, lambda x: f'{x:.2f}')} held against {rng(f.phi_wake, lambda x: f'{x:.2f}')} "
        f"with fixed layers. **The front cap's share** of the drag: the rough shape "
        f"{rng(pd.concat([t[t['shape'] != 'sphere'].drag_front for _, t in scenes]), pc)} %, the sphere "
        f"{rng(pd.concat([t[t['shape'] == 'sphere'].drag_front for _, t in scenes]), pc)} %.",
        "- **Decay length** ahead of the intruder: " + ("; ".join(lam) or "none") + f" against Seguin et al.'s {seg:g} d_p; "
        f"in the other {len(f) + len(h) - len(lam)} runs the bed's speed does not fall by e within the half cell.",
        "- **These runs against the kept quick sweep** (reference/quick_figure3, the same config, bed and start at other commits; "
        "block SE): " + "; ".join(vs) + ".",
    ]
    return "\n".join(L + ["", "One realisation each (block SE of F_d in fields.csv); t_c the binary collision time of a mean "
                              "sphere on the surface; p0 = 1 kPa. Kept: reference/fields_quick/ and reference/fields_quick-held/ "
                              "(README.md there: commits, machine).", ""] + text)

def default_vs_held():
    """(held config, [(shape, v, quick-held row, held row, quick row or None)]) at the points the kept
    quick-held and held sweeps both have; quick (the default, fixed layers) where it has the point."""
    _, a, _, _ = sweep_table(os.path.join(REF, "quick-held_figure3"))
    _, q, _, _ = sweep_table(os.path.join(REF, "quick_figure3"))
    cfg, b, _, _ = sweep_table(os.path.join(REF, "held_figure3"))
    if not len(b):
        return cfg, []
    A, B, Q = a.set_index(["shape", "v"]), b.set_index(["shape", "v"]), q.set_index(["shape", "v"])
    pts = [(sh, v, A.loc[(sh, v)], B.loc[(sh, v)], Q.loc[(sh, v)] if (sh, v) in Q.index else None)
           for sh, v in B.index if (sh, v) in A.index]
    return cfg, pts


def ratio_se(x, y):
    """x / y and its SE from the two means' SEs (independent sweeps)."""
    r = x.F_d / y.F_d
    return r, r * math.hypot(x.F_d_se / x.F_d, y.F_d_se / y.F_d)


def held_ratios(pts):
    """held / quick-held at every shared point, and held / quick where quick has it."""
    return ([ratio_se(b, a)[0] for _, _, a, b, _ in pts],
            [ratio_se(b, q)[0] for _, _, _, b, q in pts if q is not None])


def point(r):
    return f"{fmt_point(r.F_d, r.F_d_se)} ({int(r.n)}){'' if r.steady else ' †'}"


def default_held_block():
    """The default (quick, fixed layers) and its pressure-held scene (quick-held) against the converged
    held scene, point by point."""
    cfg, pts = default_vs_held()
    if not pts:
        return "No point of the converged held sweep is kept yet."
    shapes = shape_names(cfg)
    L = ["| v (m/s) | shape | quick F̄_d (N) | quick-held F̄_d (N) | held F̄_d (N) | held / quick-held | held / quick |",
         "|---|---|---|---|---|---|---|"]
    for sh, v, a, b, q in sorted(pts, key=lambda p: (p[1], shapes.index(p[0]))):
        r, se = ratio_se(b, a)
        rq = "–" if q is None else "{:.3f} ± {:.3f}".format(*ratio_se(b, q))
        L.append(f"| {v:g} | {label(sh)} | {'–' if q is None else point(q)} | {point(a)} | {point(b)} | {r:.2f} ± {se:.2f} | {rq} |")
    by = {(sh, v): (a, b) for sh, v, a, b, _ in pts}
    rough = shapes[-1]
    eff = []
    for v in sorted({p[1] for p in pts}):
        if ("sphere", v) in by and (rough, v) in by:
            (sa, sb), (ra, rb) = by[("sphere", v)], by[(rough, v)]
            da, db = ra.F_d - sa.F_d, rb.F_d - sb.F_d
            ea, eb = math.hypot(ra.F_d_se, sa.F_d_se), math.hypot(rb.F_d_se, sb.F_d_se)
            eff.append(f"{v:g} m/s: {minus(f'{da:+.2f}')} ± {ea:.2f} N in quick-held, {minus(f'{db:+.2f}')} ± {eb:.2f} N in held")
    rs, rq = held_ratios(pts)
    quick = f" and {min(rq):.3f}–{max(rq):.3f}× the default quick's (fixed layers, {len(rq)} points)" if rq else ""
    return "\n".join(L + ["", f"At the {len(pts)} points both have, the converged scene reads {min(rs):.2f}–{max(rs):.2f}× "
                              f"quick-held's{quick}. The roughest shape ({label(rough)}) minus the sphere: "
                              + ("; ".join(eff) or "no velocity with both yet") + ". "
                              "SE: over realisations where n ≥ 2, else one run's block SE (which understates the spread); "
                              "† not steady in its window. quick: reference/quick_figure3; quick-held: "
                              "reference/quick-held_figure3; held: reference/held_figure3."])


def sci(x):
    return f"{x:.3g}".replace("e+0", "e").replace("e+", "e")


def stiffness_block():
    """The paired stiffness study on quick-held's bed (reference/stiffness_quick-held/stiffness.csv) under its
    rule, and the E each velocity band of `held` takes (reference/held_figure3/config.json)."""
    t = pd.read_csv(os.path.join(REF, "stiffness_quick-held", "stiffness.csv"))
    cfg = json.load(open(os.path.join(REF, "held_figure3", "config.json")))
    L = ["| v (m/s) | E (Pa) | against (Pa) | F̄_d(against) / F̄_d(E) − 1 | pairs | rigid enough (\\|change\\| + SE ≤ 10 %) |",
         "|---|---|---|---|---|---|"]
    for r in t.sort_values(["velocity", "E"]).itertuples():
        se = r.change_se
        ok = "–" if math.isnan(se) else ("yes" if abs(r.change) + se <= 0.10 else "no")
        ch = pct(r.change, 1) if math.isnan(se) else pm(r.change, se)
        L.append(f"| {r.velocity:g} | {sci(r.E)} | {sci(r.E_stiffer)} | {ch}{' (one pair: no SE)' if math.isnan(se) else ''} "
                 f"| {int(r.pairs)} | {ok} |")
    bands = ", ".join(f"{sci(for_velocity(cfg, v)['material']['young'])} at {v:g}" for v in cfg["drag"]["velocities"])
    return "\n".join(L + ["", f"`held` takes E = {bands} m/s (its velocity bands). Rows marked \"the rule's E against Table 1's\" "
                              "in stiffness.csv compare an E with 1e10 directly. reference/stiffness_quick-held/ (stiffness.md: "
                              "the runs, their commits)."])



BLOCKS = {"verdicts": verdicts_block, "paperbox": paperbox_block, "scene": scene_block,
          "quickheld": quickheld_block, "quickheld_says": quickheld_says_block, "held": held_block, "held_status": held_status_block,
          "pieces": pieces_block, "edgesweep": edgesweep_block, "inbed": inbed_block, "fields": fields_block,
          "default_held": default_held_block, "stiffness": stiffness_block}
# the pages with generated blocks, and the blocks each must hold
PAGES = {README: ("held_status", "verdicts", "paperbox", "scene"),
         os.path.join(ROOT, "docs", "pressure-held.md"): ("quickheld", "quickheld_says", "stiffness", "held", "default_held"),
         os.path.join(ROOT, "docs", "validation.md"): ("pieces", "edgesweep"),
         os.path.join(ROOT, "docs", "intruder-contact.md"): ("inbed",),
         os.path.join(ROOT, "docs", "fields.md"): ("fields",)}


def render(text, names=None, page="README.md"):
    """text with each generated block of `names` (default: the README's) rewritten; (new text, names of
    the blocks that changed)."""
    changed = []
    for name in names or PAGES[README]:
        make = BLOCKS[name]
        pat = re.compile(rf"(<!-- numbers:{name} -->\n)(.*?)(<!-- /numbers:{name} -->)", re.S)
        m = pat.search(text)
        if m is None:
            sys.exit(f"error: {page} has no block <!-- numbers:{name} --> ... <!-- /numbers:{name} -->")
        body = make() + "\n"
        if m.group(2) != body:
            changed.append(name)
        text = text[:m.start(2)] + body + text[m.end(2):]
    return text, changed


NAME, FLAGS = "numbers", ()


def arguments(ap):
    ap.add_argument("--check", action="store_true", help="exit 1 when a block differs from what the kept data gives")
    ap.add_argument("--readme", help="check or rewrite this file's README blocks only (default: every page with blocks)")


def run(a):
    pages = {a.readme: PAGES[README]} if a.readme else PAGES
    o = skeleton.Outputs(ROOT)
    said, stale = [], []
    for page, names in pages.items():
        new, changed = render(open(page, encoding="utf-8").read(), names, os.path.relpath(page, ROOT))
        rel = os.path.relpath(os.path.abspath(page), ROOT)
        if changed:
            stale.append(f"{rel} ({', '.join(changed)})")
            if not a.check:
                o.reports[rel] = new
        said.append(f"{rel}: {len(changed)} of {len(names)} block(s) {'stale' if a.check else 'rewritten'}"
                    + (f": {', '.join(changed)}" if changed else ""))
    if a.check and stale:
        print(f"error: stale generated blocks in {'; '.join(stale)} (make numbers rewrites them)", file=sys.stderr)
        o.code = 1
    o.message = "; ".join(said) if not (a.check and not stale) else "every generated block is what the kept data gives"
    return o


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
