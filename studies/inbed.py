"""In-bed check of the intruder contact: the meshed sphere with the single-surface
contact against the same intruder as one YADE sphere body, compared over realisations.

    python -m studies.inbed --profile ci [--jobs 2] [--velocities V ...] [--mesh-dp H ...] [--report-only]
                            [--keep reference/inbed_ci]

A realisation is the bed shifted by (sx, sy) d_p (periodic; inbed.shifts_x_dp x inbed.shifts_y_dp):
the steady-window mean of one run is chaotic (docs/intruder-contact.md), so one pair of runs
cannot tell a contact bias from the bed's own spread. Variants, one run per velocity and realisation:
  single       the profile's meshed sphere with the project's contact (dragcore/intruder_contact.py)
  sphere       the same intruder as one YADE sphere body of radius D/2: the reference
  twin         the sphere body started inbed.twin_dx_dp further along x: the reference's own chaos
  facets       raw YADE facets (2-9x over-count, solver notes): the control, what the check can see
  single_m<h>  the single contact on the sphere meshed at h d_p (inbed.mesh_dp)
               (these two: at inbed.study_velocities, on the first inbed.study_realisations)
Runs are kept under results/<p>/inbed/bed-<checksum>/<variant>/v<v>_x<sx>_y<sy>/ (skipped when done:
a rerun resumes; runs shared by every report of that bed). Written to results/<p>/inbed/ (or --out):
inbed.csv (one row per run), summary.csv, comparison.json, report.md, inbed.png and the check's
effective config.json. --keep DIR writes those, the bed (bed.txt, bed_summary.json) and every
finished run (force.csv, meta.json) into DIR (tracked), whole, by the kept-result protocol
(kept/folder.py): one bed build's check, which the tests recompute and reproduce from.
"""
import json
import math
import os
import shutil
import sys
from datetime import datetime, timezone

import numpy as np
import pandas as pd

from analysis import solver
from analysis.config import results_root
from analysis.plotting import save_figure
from dragcore.files import write_if_changed, write_json_atomic
from dragcore.gitinfo import git_commit
from dragcore.steady import LOADING_D, loading_mean, mean_se, over_realisations
from kept import folder
from studies import skeleton
from studies.inputs import bed_tag, mesh_stl
from studies.pool import KEPT, ROOT, read_run, run_all

REL_TOL = 0.03    # the check's target: F_d within 3 % ...
SIGMA = 2.0       # ... or the combined standard error over realisations (2 SE: a 95 % two-sided test)
REFERENCE = "sphere"


def realisations(cfg):
    ib = cfg["inbed"]
    return [(sx, sy) for sx in ib["shifts_x_dp"] for sy in ib["shifts_y_dp"]]  # x-major: list the far-apart x first


CORE = ("single", "sphere", "twin")


def study_variants(cfg):
    return ["facets"] + [f"single_m{h:g}" for h in cfg["inbed"]["mesh_dp"] if h != cfg["intruder"]["mesh_dp"]]


def runs(cfg):
    """(variant, velocity, sx, sy) of every run of the check: the check's comparison at every
    velocity first, then the study (control and meshes) on its first study_realisations."""
    ib = cfg["inbed"]
    core = [(var, v, sx, sy) for v in ib["velocities"] for var in CORE for sx, sy in realisations(cfg)]
    study = [(var, v, sx, sy) for v in ib["study_velocities"] for var in study_variants(cfg)
             for sx, sy in realisations(cfg)[:ib["study_realisations"]]]
    return core + study


def run_dir(base, var, v, sx, sy):
    return os.path.join(base, var, f"v{v:g}_x{sx:g}_y{sy:g}")


def command(cfg, cfg_path, bed, stl, base, var, v, sx, sy, out):
    contact, extra = var, []
    if var == "twin":
        contact, extra = "sphere", ["--x0-dp", repr(cfg["drag"]["start_x_dp"] + cfg["inbed"]["twin_dx_dp"])]
    elif var.startswith("single_m"):
        contact, stl = "single", os.path.relpath(mesh_stl(cfg, base, float(var[len("single_m"):])), ROOT)
    return solver.yade("yade_scripts/drag.py", [cfg_path, bed, stl, repr(v), out, "--contact", contact,
                                                "--shift-dp", repr(sx), "--shift-y-dp", repr(sy)] + extra, cfg["inbed"]["threads"])


def collect(cfg, base):
    D = cfg["derived"]["D"]
    rows, hist = [], {}
    for r in runs(cfg):
        done = read_run(run_dir(base, *r))
        if done is None:
            continue
        m, h = done
        hist[r] = h
        ic = m.get("intruder_contact") or {}
        rows.append({"variant": r[0], "velocity": r[1], "shift_x_dp": r[2], "shift_y_dp": r[3],
                     "F_d_mean": m["F_d_mean"], "F_d_stderr": m["F_d_stderr"],
                     "loading_mean": loading_mean(h.x, h.F_d, D),
                     "removed": m["removed"], "particles": m["particles"], "missed": ic.get("missed", 0),
                     "wall_time_s": m["wall_time_s"], "us_per_particle_step": m["us_per_particle_step"]})
    return pd.DataFrame(rows), hist


def summarise(df):
    out = []
    for (var, v), g in df.groupby(["variant", "velocity"], sort=True):
        mean, se, sd, many = over_realisations(g.F_d_mean, g.F_d_stderr)
        out.append({"variant": var, "velocity": v, "realisations": len(g), "F_d_mean": mean,
                    "F_d_sd": sd, "F_d_se": se if many else math.nan,    # the tests compare realisation spreads only
                    "us_per_particle_step": float(g.us_per_particle_step.mean()), "wall_time_s": float(g.wall_time_s.mean())})
    return pd.DataFrame(out)


def compare(df, summ):
    """Every variant against the sphere body, per velocity: the check's test on the means over
    realisations, and the paired (same realisation) ratios and loading ramps."""
    out = []
    for v in sorted(set(summ.velocity)):
        ref = summ[(summ.variant == REFERENCE) & (summ.velocity == v)]
        if ref.empty:
            continue
        ref = ref.iloc[0]
        for var in sorted(set(summ.variant) - {REFERENCE}):
            s = summ[(summ.variant == var) & (summ.velocity == v)]
            if s.empty:
                continue
            s = s.iloc[0]
            pairs = df[(df.velocity == v) & (df.variant == var)].merge(
                df[(df.velocity == v) & (df.variant == REFERENCE)], on=["shift_x_dp", "shift_y_dp"], suffixes=("", "_ref"))
            ratio = (pairs.F_d_mean / pairs.F_d_mean_ref - 1).to_numpy()
            pdiff = (pairs.F_d_mean - pairs.F_d_mean_ref).to_numpy()  # the ratio is ill-conditioned where the reference is small
            ramp = (pairs.loading_mean / pairs.loading_mean_ref - 1).to_numpy()
            # the ramp, paired: before the histories part it is nearly deterministic, the sharper test
            ramp_mean, ramp_se = mean_se(ramp)
            # the reference over the same realisations as the variant (the study runs on a subset)
            k = len(pairs)
            ref_mean, ref_se = mean_se(pairs.F_d_mean_ref)
            diff = s.F_d_mean - ref_mean
            se = math.hypot(s.F_d_se, ref_se)
            tol = max(REL_TOL * abs(ref_mean), SIGMA * se) if math.isfinite(se) else math.nan
            out.append({"velocity": v, "variant": var, "realisations": int(k),
                        "F_d_mean": s.F_d_mean, "F_d_se": s.F_d_se, "ref_mean": ref_mean, "ref_se": ref_se,
                        "rel_diff": diff / ref_mean, "combined_se": se, "tolerance": tol,
                        "within": bool(abs(diff) <= tol) if math.isfinite(tol) else None,
                        "detectable_rel": (SIGMA * se / ref_mean) if math.isfinite(se) else math.nan,
                        "paired_rel": ratio.tolist(), "paired_mean": float(ratio.mean()) if len(ratio) else math.nan,
                        "paired_sd": float(ratio.std(ddof=1)) if len(ratio) > 1 else math.nan,
                        "paired_diff_mean": float(pdiff.mean()) if len(pdiff) else math.nan,
                        "paired_diff_sd": float(pdiff.std(ddof=1)) if len(pdiff) > 1 else math.nan,
                        "ramp_rel": ramp.tolist(), "ramp_max_abs": float(np.abs(ramp).max()) if len(ramp) else math.nan,
                        "same_removed": bool((pairs.removed == pairs.removed_ref).all()),
                        "missed": int(pairs.missed.sum()),
                        "cost_ratio": float(s.us_per_particle_step / ref.us_per_particle_step),
                        "ramp_mean": ramp_mean, "ramp_se": ramp_se,
                        "ramp_within": bool(abs(ramp_mean) <= max(REL_TOL, SIGMA * ramp_se)) if math.isfinite(ramp_se) else None})
    return out


STYLE = {"single": ("C0", "o"), "sphere": ("k", "s"), "twin": ("0.55", "D"), "facets": ("C3", "v"),
         "single_m0.1": ("C2", "^"), "single_m0.05": ("C4", "<")}


def style(var):
    return STYLE.get(var, ("C5", "^"))


def figure(cfg, df, summ, hist, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    D = cfg["derived"]["D"]
    vs = sorted(set(df.velocity))
    fig, axes = plt.subplots(1, len(vs) + 1, figsize=(4.6 * (len(vs) + 1), 4.2), squeeze=False)
    for ax, v in zip(axes[0], vs):
        names = [n for n in ["single", "sphere", "twin", "facets"] + sorted(set(df.variant)) if n in set(df[df.velocity == v].variant)]
        names = list(dict.fromkeys(names))
        for i, var in enumerate(names):
            g = df[(df.velocity == v) & (df.variant == var)]
            c, mk = style(var)
            ax.plot(np.full(len(g), i) + np.linspace(-0.15, 0.15, len(g)), g.F_d_mean, mk, color=c, alpha=0.6, ms=5)
            s = summ[(summ.velocity == v) & (summ.variant == var)].iloc[0]
            ax.errorbar([i + 0.3], [s.F_d_mean], yerr=[SIGMA * s.F_d_se if math.isfinite(s.F_d_se) else 0],
                        fmt="_", color=c, ms=14, capsize=4, lw=2)
        ref = summ[(summ.velocity == v) & (summ.variant == REFERENCE)]
        if len(ref):
            ax.axhspan(ref.F_d_mean.iloc[0] * (1 - REL_TOL), ref.F_d_mean.iloc[0] * (1 + REL_TOL), color="k", alpha=0.1,
                       label="sphere body ± 3 %")
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=30, fontsize=8)
        ax.set_ylabel(r"$\bar F_d$ (N)")
        ax.set_title(f"v = {v:g} m/s: each realisation, mean ± 2 SE", fontsize=10)
        ax.legend(fontsize=7)
    ax = axes[0][-1]
    v_show = 1.0 if 1.0 in vs else vs[-1]
    r0 = realisations(cfg)[0]
    for var in ["sphere", "twin", "single", "facets"] + sorted(set(df.variant)):
        h = hist.get((var, v_show) + r0)
        if h is not None and var not in [l.get_label() for l in ax.get_lines()]:
            c, _ = style(var)
            ax.plot(h.x / D, h.F_d, color=c, lw=1.2 if var in ("sphere", "single") else 0.8, label=var)
    w0, w1 = cfg["drag"]["window_D"]
    ax.axvspan(w0, w1, color="g", alpha=0.1, label="steady window")
    ax.axvline(LOADING_D, color="k", ls=":", lw=1, label="end of compared ramp")
    ax.set_xlabel("displacement / D")
    ax.set_ylabel("$F_d$ (N)")
    ax.set_title(f"histories, v = {v_show:g} m/s, shift ({r0[0]:g}, {r0[1]:g}) d_p", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)


def report(cfg, df, summ, comp, failed):
    ib = cfg["inbed"]
    L = ["# In-bed check of the intruder contact", "",
         f"Profile `{cfg['profile']}`, mesh {cfg['intruder']['mesh_dp']:g} d_p, law {cfg['drag']['law']}, "
         f"{len(realisations(cfg))} realisations (bed shifts x {ib['shifts_x_dp']} d_p, y {ib['shifts_y_dp']} d_p), "
         f"twin start offset {ib['twin_dx_dp']:g} d_p. Test: |mean - mean(sphere body)| <= max({REL_TOL:.0%} of it, "
         f"{SIGMA:g} combined SE over realisations); the same rule on the paired loading ramps "
         f"(x <= {LOADING_D:g} D, mean over realisations of variant / sphere body - 1)."
         + (f" **{failed} run(s) failed.**" if failed else ""), "",
         "| v (m/s) | variant | n | F̄_d (N) | sphere body (N) | diff | tolerance | within | 2 SE / F̄ | paired diff (N) mean ± sd | "
         "paired ratio mean ± sd | ramp mean ± SE | ramp within | ramp max | missed | cost × |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in comp:
        L.append(f"| {c['velocity']:g} | {c['variant']} | {c['realisations']} | {c['F_d_mean']:.4g} ± {c['F_d_se']:.2g} | "
                 f"{c['ref_mean']:.4g} ± {c['ref_se']:.2g} | {c['rel_diff']:+.1%} | {c['tolerance']:.3g} N | {c['within']} | "
                 f"{c['detectable_rel']:.1%} | {c['paired_diff_mean']:+.3g} ± {c['paired_diff_sd']:.3g} | "
                 f"{c['paired_mean']:+.1%} ± {c['paired_sd']:.1%} | {c['ramp_mean']:+.1%} ± {c['ramp_se']:.1%} | "
                 f"{c['ramp_within']} | {c['ramp_max_abs']:.1%} | "
                 f"{c['missed']} | {c['cost_ratio']:.2f} |")
    L += ["", "2 SE / F̄: the smallest bias these realisations can detect. paired: per realisation, variant - sphere body "
          "and variant / sphere body - 1; "
          f"the twin's spread is the chaos of the reference itself. ramp: mean F_d over x <= {LOADING_D:g} D, per realisation. "
          "cost ×: us per particle-step against the sphere body.", "", "## Runs", "",
          "| v | variant | shift x, y (d_p) | F̄_d (N) | block SE | ramp (N) | removed | us/particle-step |",
          "|---|---|---|---|---|---|---|---|"]
    for r in df.sort_values(["velocity", "variant", "shift_y_dp", "shift_x_dp"]).itertuples():
        L.append(f"| {r.velocity:g} | {r.variant} | {r.shift_x_dp:g}, {r.shift_y_dp:g} | {r.F_d_mean:.4g} | {r.F_d_stderr:.2g} | "
                 f"{r.loading_mean:.4g} | {r.removed} | {r.us_per_particle_step:.3g} |")
    return "\n".join(L) + "\n"


OUTPUTS = ("inbed.csv", "summary.csv", "comparison.json", "report.md", "inbed.png", "config.json")


def keep(cfg, bed, base, out, dest):
    """The check as it stands (report, tables, the bed it ran on, every finished run) into dest,
    rewritten whole (kept/folder.py): a kept check is one bed build's."""
    n, commits = 0, set()
    with folder.rewritten(dest) as tmp:
        for f in OUTPUTS:
            shutil.copy(os.path.join(out, f), os.path.join(tmp, f))
        folder.copy_run(os.path.dirname(bed), os.path.join(tmp, "bed"), ("bed_summary.json", "bed.txt"), last="bed.txt")
        for r in runs(cfg):
            src = run_dir(base, *r)
            if os.path.isfile(os.path.join(src, "meta.json")):
                folder.copy_run(src, run_dir(os.path.join(tmp, "runs"), *r), ("force.csv", "meta.json"))
                prov = json.load(open(os.path.join(src, "meta.json"))).get("provenance") or {}
                commits.add(f"{prov.get('git_commit')}{' (dirty)' if prov.get('git_dirty') else ''}")
                n += 1
        commit, dirty = git_commit()
        write_json_atomic(os.path.join(tmp, "keep.json"), {
            "profile": cfg["profile"], "bed": bed_tag(bed), "runs": n, "runs_expected": len(runs(cfg)),
            "run_commits": sorted(commits),
            "kept_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "keeping_commit": commit, "keeping_dirty": dirty})
    print(f"[inbed] {n} runs, the bed and the report kept in {os.path.relpath(dest, ROOT)}", flush=True)


def _override(cfg, key, val, lo, hi, what, lo_incl=False):
    bad = [x for x in val if not (math.isfinite(x) and (lo <= x if lo_incl else lo < x) and x <= hi)]
    if bad:
        sys.exit(f"error: --{key.replace('_', '-')} {bad[0]!r} is out of range "
                 f"(allowed: {lo:g} {'<=' if lo_incl else '<'} {what} <= {hi:g})")
    cfg["inbed"][key] = val


NAME, FLAGS = "inbed", ("profile", "jobs", "report-only", "keep", "out")


def arguments(ap):
    ap.add_argument("--velocities", type=float, nargs="+", help="override inbed.velocities (recorded in config.json)")
    ap.add_argument("--study-velocities", type=float, nargs="*", help="override inbed.study_velocities")
    ap.add_argument("--mesh-dp", type=float, nargs="*", help="override inbed.mesh_dp")


def run(a):
    cfg = skeleton.profile(a.profile)
    if a.velocities:
        _override(cfg, "velocities", a.velocities, 0, 100, "v")
    if a.study_velocities is not None:
        _override(cfg, "study_velocities", a.study_velocities, 0, 100, "v")
    if a.mesh_dp is not None:
        _override(cfg, "mesh_dp", a.mesh_dp, 0.01, 1, "mesh edge (d_p)", lo_incl=True)
    res = os.path.join(results_root(), a.profile)
    bed = skeleton.need(os.path.join(res, "bed", "bed.txt"), f"build it with `make bed PROFILE={a.profile}`")
    stl = skeleton.need(os.path.join(res, "shapes", "sphere.stl"), f"build it with `make shapes PROFILE={a.profile}`")
    base = os.path.join(res, "inbed", bed_tag(bed))
    out = os.path.abspath(a.out) if a.out else os.path.join(res, "inbed")
    os.makedirs(base, exist_ok=True)
    os.makedirs(out, exist_ok=True)
    cfg_path = os.path.join(out, "config.json")
    write_if_changed(cfg_path, json.dumps(cfg, indent=1, sort_keys=True))
    rel = lambda p: os.path.relpath(p, ROOT)
    failed = 0
    if not a.report_only:
        tasks = [(f"{r[0]} v={r[1]:g} shift=({r[2]:g}, {r[3]:g})",
                  command(cfg, rel(cfg_path), rel(bed), rel(stl), base, *r, rel(run_dir(base, *r))), run_dir(base, *r))
                 for r in runs(cfg)]
        failed = run_all(tasks, a.jobs, "inbed")
    df, hist = collect(cfg, base)
    if df.empty:
        sys.exit(f"error: no finished runs under {base}")
    summ = summarise(df)
    comp = compare(df, summ)
    return skeleton.Outputs(out, tables={"inbed.csv": df, "summary.csv": summ}, json={"comparison.json": comp},
                            figures={"inbed.png": lambda p: figure(cfg, df, summ, hist, p)},
                            reports={"report.md": report(cfg, df, summ, comp, failed)}, failed=failed,
                            message=f"wrote {out}/report.md, inbed.csv, summary.csv, comparison.json, inbed.png",
                            keep=lambda dest: keep(cfg, bed, base, out, dest), kept=os.path.join(KEPT, f"inbed_{a.profile}"))


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
