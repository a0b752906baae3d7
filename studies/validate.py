"""Cross-solver validation: the sphere case in YADE and LIGGGHTS, run and compared.

    python -m studies.validate --profile ci [--jobs 2] [--report-only] [--intruder-body]

Runs (each skipped when its meta.json exists, so a rerun resumes), under
results/<profile>/validation/bed-<checksum>/<solver>_<law>/v<v>_s<shift>/ (one folder per bed file):
  A  implementation: yade_matched and liggghts_matched (the same equations, docs/validation.md)
     at every validation velocity and every bed shift (realisation);
  B  law: liggghts_matched_damped (A's springs with Table 1's dashpots) at every shift;
     liggghts_hertz and liggghts_hooke (Table 1's e, mu_s, mu_r, epsd) at the profile's E and
     at Table 1's E (*_table1), at the first shift, against yade_cohfrict (the project's law at the
     profile's E) at every shift.
With --intruder-body only A runs, with the intruder as one sphere of diameter D in both solvers
(YADE's sphere body, a LIGGGHTS atom: no mesh contact), into results/<profile>/validation_body/:
whether the paired difference is the bed's.
Then validation.csv (one row per run), summary.csv (per solver, law, velocity), report.md and
validation.png. The effective config of the check (the profile with drag.settle_damping = 0:
LIGGGHTS has no Cundall damping) is written beside them as config.json.
"""
import json
import math
import os
import sys

import pandas as pd

from analysis import solver as solver_cmd
from analysis.config import results_root
from analysis.plotting import save_figure
from dragcore.files import write_if_changed
from dragcore.steady import LOADING_D, loading_mean, mean_se, over_realisations
from studies import skeleton
from studies.inputs import bed_tag
from studies.pool import read_run, run_all

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
A_REL_TOL = 0.05     # the check's target: F_d within 5 % ...
A_SIGMA = 2.0        # ... or 2 combined standard errors over realisations, whichever is larger
RAMP_REL_TOL = 0.05  # loading-ramp means of A within 5 % in every realisation
PAIRED_K = 2.0       # the verdict: the paired ratio's mean within 5 % by its SE, or beyond it by PAIRED_K SE


def paired_verdict(mean, se, tol=A_REL_TOL, k=PAIRED_K):
    """The cross-check's verdict from the same-realisation ratios YADE / LIGGGHTS - 1 (mean ± SE):
    agree when |mean| + SE <= tol, differ when |mean| - k SE > tol, else unresolved (n/a without an SE)."""
    if not (math.isfinite(mean) and math.isfinite(se)):
        return "n/a"
    if abs(mean) + se <= tol:
        return "agree"
    if abs(mean) - k * se > tol:
        return "differ"
    return "unresolved"


B_KEYS = [("liggghts", "matched"), ("liggghts", "matched_damped"), ("liggghts", "hertz"), ("liggghts", "hooke"),
          ("liggghts", "hertz_table1"), ("liggghts", "hooke_table1"),
          ("yade", "cohfrict"), ("yade", "mindlin")]
B_LABELS = {("liggghts", "matched"): "LIGGGHTS matched (no dashpot)",
            ("liggghts", "matched_damped"): "LIGGGHTS matched + dashpots (e = 0.9)",
            ("liggghts", "hertz"): "LIGGGHTS hertz", ("liggghts", "hooke"): "LIGGGHTS hooke",
            ("liggghts", "hertz_table1"): "LIGGGHTS hertz, E Table 1", ("liggghts", "hooke_table1"): "LIGGGHTS hooke, E Table 1",
            ("yade", "cohfrict"): "YADE cohfrict", ("yade", "mindlin"): "YADE mindlin"}


def runs(cfg, table1=True, body=False, a_only=False):
    """(solver, law, velocity, shift) of every run of the check; table1=False leaves out the
    Table-1-E LIGGGHTS runs (--skip-table1); body or a_only: A's pairs only (--intruder-body, --a-only)."""
    val = cfg["validation"]
    out = []
    if body or a_only:
        return [(solver, "matched", v, s) for v in val["velocities"] for s in val["shifts_dp"] for solver in ("yade", "liggghts")]
    for v in val["velocities"]:
        for s in val["shifts_dp"]:
            # the profile's own YADE law (drag.law), on the bed compressed under it
            out += [("yade", "matched", v, s), ("liggghts", "matched", v, s), ("yade", cfg["drag"]["law"], v, s)]
        out += [("liggghts", "matched_damped", v, s) for s in val["shifts_dp"]]
        laws = ("hertz", "hooke") + (("hertz_table1", "hooke_table1") if table1 else ())
        out += [("liggghts", law, v, val["shifts_dp"][0]) for law in laws]
    return out


def run_dir(base, solver, law, v, s):
    return os.path.join(base, f"{solver}_{law}", f"v{v:g}_s{s:g}")


def command(cfg_path, bed, stl, solver, law, v, s, out, threads, body=False):
    """A run's command; body: the intruder as one sphere of diameter D in both solvers (YADE's sphere
    body, a LIGGGHTS atom) instead of the mesh, so that only the bed's law and integration differ."""
    if solver == "yade":
        return solver_cmd.yade("yade_scripts/drag.py", [cfg_path, bed, stl, v, out, "--contact", "sphere" if body else "single",
                                                        "--law", law, "--shift-dp", s], threads)
    return solver_cmd.liggghts_run([cfg_path, bed, stl, v, out, "--law", law, "--shift-dp", s] + (["--intruder", "sphere"] if body else []))


def execute(cfg, cfg_path, base, bed, stl, jobs, table1=True, body=False, a_only=False):
    threads = cfg["validation"]["threads"]
    tasks = [(f"{r[0]} {r[1]} v={r[2]:g} shift={r[3]:g}", command(cfg_path, bed, stl, *r, run_dir(base, *r), threads, body),
              run_dir(base, *r)) for r in runs(cfg, table1, body, a_only)]
    return run_all(tasks, jobs, "validate")


def collect(cfg, base, table1=True, body=False, a_only=False):
    D = cfg["derived"]["D"]
    rows, hist = [], {}
    for r in runs(cfg, table1, body, a_only):
        done = read_run(run_dir(base, *r))
        if done is None:
            continue
        m, h = done
        hist[r] = h
        rows.append({"solver": r[0], "law": r[1], "velocity": r[2], "shift_dp": r[3],
                     "F_d_mean": m["F_d_mean"], "F_d_stderr": m["F_d_stderr"],
                     "loading_mean": loading_mean(h.x, h.F_d, D),   # the same rows in both solvers
                     "wall_time_s": m["wall_time_s"], "us_per_particle_step": m["us_per_particle_step"],
                     "particles": m["particles"], "removed": m["removed"]})
    return pd.DataFrame(rows), hist


def summarise(df):
    """Per (solver, law, v): mean over realisations and its standard error (block SE for one run)."""
    out = []
    for (solver, law, v), g in df.groupby(["solver", "law", "velocity"], sort=True):
        mean, se, _, _ = over_realisations(g.F_d_mean, g.F_d_stderr)
        out.append({"solver": solver, "law": law, "velocity": v, "realisations": len(g),
                    "F_d_mean": mean, "F_d_se": se,
                    "wall_time_s": float(g.wall_time_s.mean()), "us_per_particle_step": float(g.us_per_particle_step.mean())})
    return pd.DataFrame(out)


def comparison_a(df, summ):
    """Per velocity: window means over realisations and the loading ramps, YADE against LIGGGHTS."""
    out = []
    for v in sorted(set(summ.velocity)):
        y = summ[(summ.solver == "yade") & (summ.law == "matched") & (summ.velocity == v)]
        li = summ[(summ.solver == "liggghts") & (summ.law == "matched") & (summ.velocity == v)]
        if y.empty or li.empty:
            continue
        y, li = y.iloc[0], li.iloc[0]
        diff = y.F_d_mean - li.F_d_mean
        tol = max(A_REL_TOL * abs(li.F_d_mean), A_SIGMA * math.hypot(y.F_d_se, li.F_d_se))
        ramps, paired = [], []
        for s in sorted(set(df.shift_dp)):
            a = df[(df.solver == "yade") & (df.law == "matched") & (df.velocity == v) & (df.shift_dp == s)]
            b = df[(df.solver == "liggghts") & (df.law == "matched") & (df.velocity == v) & (df.shift_dp == s)]
            if len(a) and len(b):
                ramps.append(float(a.loading_mean.iloc[0] / b.loading_mean.iloc[0] - 1))
                paired.append(float(a.F_d_mean.iloc[0] / b.F_d_mean.iloc[0] - 1))
        # same realisation in both solvers: the paired ratio is the sharper (reported) statistic
        p_mean, p_se = mean_se(paired)
        out.append({"velocity": v, "yade": y.F_d_mean, "yade_se": y.F_d_se, "liggghts": li.F_d_mean,
                    "liggghts_se": li.F_d_se, "rel_diff": diff / li.F_d_mean, "tolerance": tol,
                    "window_ok": bool(abs(diff) <= tol), "ramp_rel_diffs": ramps,
                    "paired_rel_diffs": paired, "paired_mean": p_mean, "paired_se": p_se,
                    "verdict": paired_verdict(p_mean, p_se),
                    "ramp_ok": bool(ramps) and max(abs(x) for x in ramps) <= RAMP_REL_TOL,
                    "speed_ratio": float(y.us_per_particle_step / li.us_per_particle_step)})
    return out


def figure(cfg, summ, hist, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    D = cfg["derived"]["D"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    style = {("yade", "matched"): ("C0", "o", "YADE matched (A)"), ("liggghts", "matched"): ("C1", "s", "LIGGGHTS matched (A)"),
             ("yade", "cohfrict"): ("C2", "^", "YADE cohfrict, profile E (B)"),
             ("yade", "mindlin"): ("C8", "P", "YADE mindlin, profile E (B)"),
             ("liggghts", "matched_damped"): ("C7", "x", "LIGGGHTS matched + dashpots (B)"),
             ("liggghts", "hertz"): ("C3", "v", "LIGGGHTS hertz, profile E (B)"),
             ("liggghts", "hooke"): ("C4", "D", "LIGGGHTS hooke, profile E (B)"),
             ("liggghts", "hertz_table1"): ("C5", "<", "LIGGGHTS hertz, E Table 1 (B)"),
             ("liggghts", "hooke_table1"): ("C6", ">", "LIGGGHTS hooke, E Table 1 (B)")}
    for key, (c, mk, lab) in style.items():
        g = summ[(summ.solver == key[0]) & (summ.law == key[1])]
        if len(g):
            a.errorbar(g.velocity, g.F_d_mean, yerr=g.F_d_se, color=c, marker=mk, capsize=3, label=lab)
    a.set_xscale("log"); a.set_yscale("log")
    a.set_xlabel("$v_i$ (m/s)"); a.set_ylabel(r"$\bar F_d$ (N)")
    a.set_title("(a) steady drag: mean over realisations, ±1 SE", fontsize=10)
    a.legend(fontsize=7)
    vs = sorted(set(k[2] for k in hist))
    v_show = 1.0 if 1.0 in vs else (vs[0] if vs else None)
    s0 = cfg["validation"]["shifts_dp"][0]
    for key, (c, mk, lab) in style.items():
        h = hist.get((key[0], key[1], v_show, s0))
        if h is not None:
            b.plot(h.x / D, h.F_d, color=c, label=lab)
    w0, w1 = cfg["drag"]["window_D"]
    b.axvspan(w0, w1, color="g", alpha=0.12, label="steady window")
    b.axvline(LOADING_D, color="k", ls=":", lw=1, label="end of loading ramp")
    b.set_xlabel("displacement / D"); b.set_ylabel("$F_d$ (N)")
    b.set_title(f"(b) histories at v = {v_show:g} m/s, shift {s0:g} d_p", fontsize=10)
    b.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)


def _table(df):
    if not len(df):
        return ["(none)"]
    fmt = lambda x: f"{x:.4g}" if isinstance(x, float) else str(x)
    return ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)] + \
        ["| " + " | ".join(fmt(x) for x in row) + " |" for row in df.itertuples(index=False)]


def report(cfg, df, summ, comp, failed, body=False, a_only=False):
    L = [f"# Cross-solver validation, profile `{cfg['profile']}`" + (", the intruder as one sphere body" if body else ""), "",
         "Generated by `make validate` (studies/validate.py); method and reading in docs/validation.md.", ""]
    if failed:
        L += [f"**{failed} run(s) failed: this report is incomplete.**", ""]
    L += ["## A. Implementation (the same equations in both solvers)", "",
          "| v (m/s) | verdict (paired) | paired window ratios − 1 (mean ± SE) | YADE F̄_d (N) | LIGGGHTS F̄_d (N) | rel. diff of the "
          "means | tolerance (N) | means | loading ramp diffs | ramp | YADE/LIGGGHTS cost |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    law = cfg["drag"]["law"]
    for c in comp:
        L.append(f"| {c['velocity']:g} | {c['verdict'] if c['verdict'] != 'differ' else '**differ**'} | "
                 f"{', '.join(f'{100 * x:+.0f}' for x in c['paired_rel_diffs'])} % ({100 * c['paired_mean']:+.1f} ± "
                 f"{100 * c['paired_se']:.1f} %) | "
                 f"{c['yade']:.4g} ± {c['yade_se']:.2g} | {c['liggghts']:.4g} ± {c['liggghts_se']:.2g} | "
                 f"{100 * c['rel_diff']:+.1f} % | {c['tolerance']:.3g} | {'agree' if c['window_ok'] else 'DISAGREE'} | "
                 f"{', '.join(f'{100 * x:+.1f} %' for x in c['ramp_rel_diffs'])} | {'agree' if c['ramp_ok'] else 'DISAGREE'} | "
                 f"{c['speed_ratio']:.1f}x |")
    L += ["", f"Window: mean over {len(cfg['validation']['shifts_dp'])} realisations (bed shifted by "
          f"{cfg['validation']['shifts_dp']} d_p). The verdict is paired: per realisation (the same bed and start in both "
          f"solvers) YADE / LIGGGHTS - 1, its mean ± SE over the realisations; agree when |mean| + SE <= {A_REL_TOL:.0%}, "
          f"differ when |mean| - {PAIRED_K:g} SE > {A_REL_TOL:.0%}, else unresolved. The means' column (unpaired, the bed's "
          f"spread in it): tolerance max({A_REL_TOL:.0%}, {A_SIGMA:g} combined SE). "
          f"Loading ramp: mean F_d over x <= {LOADING_D} D, per realisation, within {RAMP_REL_TOL:.0%}.", ""]
    if body:
        L += ["The intruder is one sphere of diameter D in both solvers: YADE's sphere body "
              "(yade_scripts/common.py matched_intruder_material: the pair's kn_wall, kt_wall and epsd kr; its rolling cap 0.6 x "
              "LIGGGHTS') and a LIGGGHTS atom (liggghts/deck.py, intruder sphere), on the same bed with the mesh's spheres removed. "
              "No mesh contact enters: what differs is the bed's law and integration.", ""]
    elif not a_only:
        L += law_section(cfg, summ, law)
    L += ["## Runs", "", *_table(df), ""]
    return "\n".join(L)


def law_section(cfg, summ, law):
    """Comparison B's table and its note (the lines of report.md)."""
    b_keys = [k for k in B_KEYS if len(summ[(summ.solver == k[0]) & (summ.law == k[1])])]  # the laws run here
    L = ["## B. Law (the paper's law in LIGGGHTS against the YADE law of the project)", "",
         "| v (m/s) | " + " | ".join(B_LABELS[k] for k in b_keys)
         + f" | dashpot effect (damped / undamped) | YADE {law} / LIGGGHTS hertz | YADE {law} / LIGGGHTS hooke |",
         "|---|" + "---|" * (len(b_keys) + 3)]
    for v in sorted(set(summ.velocity)):
        vals = {}
        for k in b_keys:
            g = summ[(summ.solver == k[0]) & (summ.law == k[1]) & (summ.velocity == v)]
            vals[k] = (g.F_d_mean.iloc[0], g.F_d_se.iloc[0]) if len(g) else (math.nan, math.nan)
        y = vals[("yade", law)][0]
        L.append(f"| {v:g} | " + " | ".join(f"{vals[k][0]:.4g} ± {vals[k][1]:.2g}" for k in b_keys)
                 + f" | {vals[('liggghts', 'matched_damped')][0] / vals[('liggghts', 'matched')][0]:.3g}"
                 + f" | {y / vals[('liggghts', 'hertz')][0]:.3g} | {y / vals[('liggghts', 'hooke')][0]:.3g} |")
    m, val = cfg["material"], cfg["validation"]
    L += ["", f"LIGGGHTS hertz, hooke: E = {m['young']:g} Pa and dt = {cfg['derived']['dt']:.3g} s (the profile's, the E the bed "
          f"was prepared at); *_table1: E = {val['law_young']:g} Pa and dt = {val['law_dt']:g} s on the same bed, whose stress is then "
          f"about {val['law_young'] / m['young']:g}x the 1 kPa it was compressed to (fixed layers: the volume is held). nu = "
          f"{m['poisson']} (project choice), e = {m['restitution']}, "
          f"mu_s = {m['friction']}, mu_r = {m['rolling_friction']}, epsd rolling damping {val['rolling_damping']} "
          f"(project choice), hooke characteristicVelocity {val['characteristic_velocity']} m/s. "
          f"YADE {law}: E = {m['young']:g} Pa (profile), {'no dashpot' if law == 'cohfrict' else 'Hertz-Mindlin with e'}, "
          f"dt = {cfg['derived']['dt']:.3g} s; the bed was compressed under YADE {law}.", ""]
    return L


NAME, FLAGS = "validate", ("profile", "jobs", "report-only", "out")


def arguments(ap):
    ap.add_argument("--velocities", type=float, nargs="+", help="override validation.velocities (recorded in config.json)")
    ap.add_argument("--shifts", type=float, nargs="+", help="override validation.shifts_dp (recorded in config.json)")
    ap.add_argument("--intruder-body", action="store_true",
                    help="A only, the intruder as one sphere of diameter D in both solvers (is the difference the bed's?); "
                         "default folder results/<profile>/validation_body")
    ap.add_argument("--a-only", action="store_true", help="comparison A only (YADE and LIGGGHTS matched, the mesh intruder)")
    ap.add_argument("--skip-table1", action="store_true",
                    help="leave out the Table-1-E LIGGGHTS runs (dt 1e-7 s: the costliest, at low v)")


def run(a):
    # both solvers settle undamped (LIGGGHTS has no Cundall damping); the command line's velocities
    # and shifts go through the validator like any profile value
    over = {"drag.settle_damping": 0.0}
    over.update({f"validation.{k}": v for k, v in (("velocities", a.velocities), ("shifts_dp", a.shifts)) if v})
    cfg = skeleton.profile(a.profile, overrides=over)
    res = os.path.join(results_root(), a.profile)
    base = os.path.abspath(a.out) if a.out else os.path.join(res, "validation_body" if a.intruder_body else "validation")
    os.makedirs(base, exist_ok=True)
    cfg_path = os.path.join(base, "config.json")
    write_if_changed(cfg_path, json.dumps(cfg, indent=1, sort_keys=True))
    # the runs' bed: the profile's, tiled when its drag stage tiles it (analysis.tilebed, made by make)
    nx, ny = cfg["drag"].get("tiles", [1, 1])
    bed = os.path.join(res, "bed", "bed.txt") if (nx, ny) == (1, 1) else os.path.join(res, "bed", f"tiled_{nx}x{ny}", "bed.txt")
    skeleton.need(bed, f"build it with `make validate PROFILE={a.profile}` or `make bed PROFILE={a.profile}`")
    stl = skeleton.need(os.path.join(res, "shapes", "sphere.stl"), f"build it with `make shapes PROFILE={a.profile}`")
    runs_base = os.path.join(base, bed_tag(bed))
    failed = 0 if a.report_only else execute(cfg, cfg_path, runs_base, os.path.relpath(bed, ROOT), os.path.relpath(stl, ROOT), a.jobs,
                                                  not a.skip_table1, a.intruder_body, a.a_only)
    df, hist = collect(cfg, runs_base, not a.skip_table1, a.intruder_body, a.a_only)
    if df.empty:  # nothing to report (e.g. --report-only on a rebuilt bed): say so, write nothing
        sys.exit(f"error: no finished validation runs under {runs_base}")
    summ = summarise(df)
    comp = comparison_a(df, summ)
    return skeleton.Outputs(base, tables={"validation.csv": df, "summary.csv": summ}, json={"comparison_a.json": comp},
                            figures={"validation.png": lambda p: figure(cfg, summ, hist, p)},
                            reports={"report.md": report(cfg, df, summ, comp, failed, a.intruder_body, a.a_only)}, failed=failed,
                            message=f"wrote {base}/report.md, validation.csv, summary.csv, validation.png")


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
