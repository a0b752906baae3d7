"""The stiffness a velocity needs: for each velocity, the softest E whose drag is that of ten times
stiffer grains, from a stiffness study's runs (configs/studies/convergence-stiffness-held.yaml), paired.

    python -m studies.stiffness --results results/quick-held/stiffness [--study STUDY] [--out DIR]

Rule (one per velocity): E is rigid enough at v when, on the same bed build and from the same
starts, F_d(10 E) / F_d(E) - 1 averaged over the realisations both have (its SE over them) gives
|change| + SE <= TOL (10 %). The chosen E is the softest that passes; a velocity where none of
the measured pairs passes, or none is measured, says so. Rigid-grain limits scale with speed
(overlap from impact ~ v sqrt(rho / E)), so a slow run may be rigid at a softer E, at sqrt(10)
its time step per decade: what that saves is priced from the runs' measured wall times.
Written: stiffness.csv (one row per velocity and pair), stiffness.md, stiffness.png.
"""
import math
import os
import sys

import numpy as np
import pandas as pd

from analysis.config import resolve
from analysis.plotting import save_figure
from studies import skeleton
from studies.studyfile import load_variants

TOL = 0.10            # |change| + SE at most this: 10 %, the stiffness rule
TABLE1_E = 1.0e10     # Table 1's E, the price the chosen E is set against


def young_of(study, profile):
    """{variant name: E} from the study's overrides (the profile's E where a variant sets none)."""
    base = resolve(profile)["material"]["young"]
    return {v["name"]: float((v.get("overrides") or {}).get("material.young", base)) for v in study["variants"]}


def pairs(runs, E, stiffer=lambda e: 10 * e):
    """[(v, E, stiffer E, change, SE, n)] for every velocity and every E with a stiffer partner (ten
    times, or as `stiffer` says: None for none) run on the same bed build: change = mean over common
    starts of F(stiffer) / F(E) - 1, SE its standard error."""
    runs = runs.assign(E=runs["variant"].map(E))
    out = []
    for v, g in runs.groupby("velocity"):
        for e in sorted(g["E"].unique()):
            e2 = stiffer(e)
            if e2 is None:
                continue
            lo = g[np.isclose(g["E"], e)]
            hi = g[np.isclose(g["E"], e2)]
            if hi.empty:
                continue
            m = lo.merge(hi, on=["shift_x_dp", "shift_y_dp", "bed", "bed_build"], suffixes=("_lo", "_hi"))
            if m.empty:
                continue
            r = (m["F_d_hi"] / m["F_d_lo"] - 1).to_numpy()
            se = float(r.std(ddof=1) / math.sqrt(len(r))) if len(r) >= 2 else math.nan
            out.append({"velocity": float(v), "E": float(e), "E_stiffer": float(e2), "change": float(r.mean()),
                        "change_se": se, "pairs": len(r),
                        "F_d": float(m["F_d_lo"].mean()), "F_d_stiffer": float(m["F_d_hi"].mean()),
                        "not_steady": int((~m["steady_lo"].astype(bool)).sum()),
                        "not_steady_stiffer": int((~m["steady_hi"].astype(bool)).sum()),
                        "wall_s": float(lo["wall_time_s"].mean()), "wall_stiffer_s": float(hi["wall_time_s"].mean())})
    return pd.DataFrame(out)


def passes(r):
    return bool(math.isfinite(r.change_se) and abs(r.change) + r.change_se <= TOL)


def choose(t, velocities):
    """{v: (E chosen or None, why)}: the softest E that passes at v."""
    out = {}
    for v in velocities:
        g = t[np.isclose(t["velocity"], v)].sort_values("E")
        ok = [r for r in g.itertuples() if passes(r)]
        if ok:
            out[v] = (ok[0].E, f"E = {ok[0].E:.0e} within {TOL:.0%} of {ok[0].E_stiffer:.0e} "
                                f"({ok[0].change:+.1%} ± {ok[0].change_se:.1%}, {ok[0].pairs} pairs)")
        elif len(g):
            out[v] = (None, "no measured pair passes: " + "; ".join(
                f"{r.E:.0e} -> {r.E_stiffer:.0e} {r.change:+.1%} ± {r.change_se:.1%} ({r.pairs} pairs)" for r in g.itertuples()))
        else:
            out[v] = (None, "no pair measured")
    return out


def is_decade(e):
    return abs(math.log10(e) - round(math.log10(e))) < 1e-9


def check_pairs(runs, E):
    """The derived E's (not a power of ten) against Table 1's: both rigid by the rule, so they should agree."""
    return pairs(runs, E, stiffer=lambda e: None if is_decade(e) or e >= TABLE1_E else TABLE1_E)


def report(t, chosen, study_path, results, checks=None):
    L = ["# The stiffness a velocity needs (pressure-held scene, paired)", "",
         f"Study: `{study_path}`; runs: `{results}` (convergence.csv). Each E runs on the base's bed from the same "
         "starts (bed_of), so the change to ten times stiffer is paired run by run and the packing's spread cancels.", "",
         f"Rule: E is rigid enough at a velocity when |F_d(10 E) / F_d(E) - 1| + SE <= {TOL:.0%} (mean and SE over the "
         "realisations both ran); the chosen E is the softest that passes.", "",
         "| v (m/s) | E -> 10 E (Pa) | pairs | F_d at E (N) | at 10 E (N) | change | SE | passes | not steady (E / 10 E) | wall per run "
         "(s, E / 10 E) |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in t.sort_values(["velocity", "E"]).itertuples():
        L.append(f"| {r.velocity:g} | {r.E:.0e} -> {r.E_stiffer:.0e} | {r.pairs} | {r.F_d:.3g} | {r.F_d_stiffer:.3g} | "
                 f"{r.change:+.1%} | {r.change_se:.1%} | {'yes' if passes(r) else '**no**'} | {r.not_steady} / {r.not_steady_stiffer} | "
                 f"{r.wall_s:.0f} / {r.wall_stiffer_s:.0f} |".replace("nan%", "–"))
    L += ["", "Chosen, velocity by velocity:", ""]
    for v, (e, why) in sorted(chosen.items()):
        L.append(f"- {v:g} m/s: {why}" + ("" if e is not None else " (not chosen: a stiffer pair is needed)"))
    if checks is not None and len(checks):
        L += ["", f"The rule's own E against Table 1's {TABLE1_E:.0e} Pa (both rigid by the rule: the same rule, "
              f"|change| + SE <= {TOL:.0%}):", "",
              "| v (m/s) | E (Pa) | pairs | F_d at E (N) | at Table 1's E (N) | change | SE | agrees |",
              "|---|---|---|---|---|---|---|---|"]
        for r in checks.sort_values(["velocity", "E"]).itertuples():
            L.append(f"| {r.velocity:g} | {r.E:.3g} | {r.pairs} | {r.F_d:.3g} | {r.F_d_stiffer:.3g} | {r.change:+.1%} | "
                     f"{r.change_se:.1%} | {'yes' if passes(r) else '**no**'} |".replace("nan%", "–"))
    L += ["", "What it saves: a run's cost goes as sqrt(E) (dt ~ sqrt(m / k)); at the chosen E against Table 1's "
          f"{TABLE1_E:.0e} Pa a run costs sqrt(E / {TABLE1_E:.0e}) of it: " + ", ".join(
              f"{v:g} m/s {math.sqrt(e / TABLE1_E):.2f}" for v, (e, _) in sorted(chosen.items()) if e is not None) + ".", ""]
    return "\n".join(L)


def figure(t, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for v, g in t.groupby("velocity"):
        g = g.sort_values("E")
        ax.errorbar(g["E"] * math.sqrt(10), 100 * g["change"], yerr=100 * g["change_se"], fmt="o-", capsize=3, label=f"{v:g} m/s")
    ax.axhspan(-100 * TOL, 100 * TOL, color="green", alpha=0.12, label=f"±{TOL:.0%}")
    ax.set_xscale("log")
    ax.set_xlabel("E (Pa), the pair's geometric mean")
    ax.set_ylabel("F_d(10 E) / F_d(E) - 1 (%), paired")
    ax.set_title("the drag's change to ten times stiffer grains", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


NAME, FLAGS = "stiffness", ("study", "profile", "out")
STUDY, PROFILE = "configs/studies/convergence-stiffness-held.yaml", "quick-held"


def arguments(ap):
    ap.add_argument("--results", required=True, help="the stiffness study's folder (convergence.csv)")


def run(a):
    csv = os.path.join(a.results, "convergence.csv")
    if not os.path.isfile(csv):
        sys.exit(f"error: {csv} does not exist (make convergence PROFILE={a.profile} CONV_ARGS=\"--study {a.study} ...\" writes it)")
    study = load_variants(a.study)
    runs = pd.read_csv(csv)
    t = pairs(runs, young_of(study, a.profile))
    checks = check_pairs(runs, young_of(study, a.profile))
    if t.empty:
        sys.exit(f"error: {csv} has no E with a ten times stiffer partner on the same bed build yet")
    chosen = choose(t, study["velocities"])
    both = pd.concat([t.assign(kind="ten times stiffer"), checks.assign(kind="the rule's E against Table 1's")])
    return skeleton.Outputs(a.out or a.results, tables={"stiffness.csv": both}, figures={"stiffness.png": lambda p: figure(t, p)},
                            reports={"stiffness.md": report(t, chosen, a.study, a.results, checks)}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
