"""The convergence study: how F_d of the sphere moves when one knob of the scene changes.

    python -m studies.convergence --profile P [--study configs/studies/convergence.yaml]
                                   [--jobs N] [--variants A B ...] [--report-only] [--keep]

The study file lists variants of the base profile (overrides of config keys, validated as a
profile is, and optionally the bed tiled in x and y, or `bed_of: <variant>`: run on that
variant's bed, so that a drag-stage knob is paired with it run by run). For each variant: its bed (compressed under
its own config; shared by variants whose bed keys agree; tiled from that bed when asked), then
one run per velocity and realisation (the bed shifted periodically), the sphere as one YADE
sphere body. Every bed and run is a file kept under results/<p>/convergence/ and skipped when
done, so a killed study resumes. Written: convergence.csv (one row per run, with the window
trend), summary.csv (per variant and velocity: mean over realisations, its standard error, n,
cost, change against the base with its uncertainty), report.md and convergence.png (F_d per
knob and the cost against the change).

What the repository keeps is not recomputed: reference/convergence_<P>/ (written by --keep) holds
the report, CSVs and figures and every finished run with the bed summary of the build it ran on
and its variant's spec. A kept run whose variant tiles and config keys (STAGE_KEYS["runs"]),
velocity and start are this study's is copied in before anything runs (meta.json last), and a
variant's bed is built only when it still has runs to do. Bed builds are not bitwise reproducible,
so runs are paired against the base only on the same build (the bed summaries agree).
"""
import json
import math
import os
import re
import shutil
import sys

import numpy as np
import pandas as pd
import yaml

from analysis import solver
from analysis.config import ConfigError, bed_dir, bed_key, resolve, results_root, shape_names
from analysis.plotting import save_figure
from dragcore import bedfile
from dragcore.bands import for_velocity
from dragcore.files import write_if_changed, write_json_atomic
from dragcore.steady import CLIMB, CLIMB_T, box_means, is_steady, mean_se, over_realisations, window_trend
from kept import folder
from kept.bedseed import copy_kept_bed
from kept.identity import BED_FIELDS, differs, fields_differ
from studies import skeleton, studyfile
from studies.machine import machine
from studies.pool import KEPT, ROOT, read_run, run_all

STUDY = os.path.join(ROOT, "configs", "studies", "convergence.yaml")
# the errors are taken against both kept paper-box runs, first the one the YADE law can aim at: the paper
# box with e = 0.9 and no rolling dashpot (Eq. 1's beta_r has no value in the paper; CohFrictMat has
# none), then the one with the project's eta_r = 0.3 (docs/record/convergence.md, "The paper-box run and the law")
DEFAULT_REFS = [os.path.join(KEPT, "paper_sphere_norolldamp", "summary.csv"), os.path.join(KEPT, "paper_sphere", "summary.csv")]


# the study file: the variant format the stiffness study reads too (studies.studyfile)
SCHEMA, load_study = studyfile.VARIANTS_SCHEMA, studyfile.load_variants


def write_text(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_if_changed(path, text)
    return path


BED_CONFIG = {}   # bed dir -> (config, config path) of a variant that owns it: what builds it


def prepare(profile, study, base, beds_root):
    """Variants with their configs written and their bed paths: [(var, cfg, cfg_path, bed_dir, bed_path)].
    Beds come from config.bed_dir: the profile's own, or the shared cache beds_root/<bed key>/."""
    out = []
    for var in study["variants"]:
        try:
            cfg = resolve(profile, overrides=var.get("overrides") or {})
        except ConfigError as e:
            sys.exit(f"error: variant {var['name']}: {e}")
        cfgp = write_text(os.path.join(base, "configs", var["name"] + ".json"), json.dumps(cfg, indent=1, sort_keys=True))
        bdir = bed_dir(profile, cfg, beds_root)
        bed = os.path.join(bdir, "bed.txt")
        if var.get("tiles"):
            nx, ny = var["tiles"]
            bed = os.path.join(beds_root, bed_key(cfg), f"tiled_{nx}x{ny}", "bed.txt")   # never beside `make bed`'s
        out.append((var, cfg, cfgp, bdir, bed))
    # bed_of: the variant runs on another variant's bed (a drag-stage knob such as the stiffness,
    # paired run by run against it: the packing's spread cancels)
    own = {var["name"]: (bdir, bed) for var, _, _, bdir, bed in out}
    for var, cfg, cfgp, bdir, bed in out:
        if not var.get("bed_of"):
            BED_CONFIG.setdefault(bdir, (cfg, cfgp))
    return [(var, cfg, cfgp, *own[var["bed_of"]]) if var.get("bed_of") else (var, cfg, cfgp, bdir, bed)
            for var, cfg, cfgp, bdir, bed in out]


def variant_runs(prepared, study):
    """Every run of the study, variant by variant: ((var, cfg, cfg path, bed dir, bed), v, sx, sy)."""
    for p in prepared:
        for sx, sy in realisations(study):
            for v in study["velocities"]:
                yield p, v, sx, sy


def pending(prepared, study, base):
    """The variants that still have a run to do (a variant whose runs are all done or seeded needs no bed)."""
    return [p for p in prepared if any(not os.path.isfile(os.path.join(run_dir(base, p[0]["name"], v, sx, sy), "meta.json"))
                                       for _, v, sx, sy in variant_runs([p], study))]


def build_beds(prepared, jobs):
    """Each distinct bed once (a kept bed of its key copied, else bed.py under that config), then the tiled ones."""
    todo = {}
    for var, cfg, cfgp, bdir, bed in prepared:
        cfg, cfgp = BED_CONFIG.get(bdir, (cfg, cfgp))      # a bed_of variant's bed is built under its owner's config
        if not os.path.isfile(os.path.join(bdir, "bed.txt")) and copy_kept_bed(cfg, bdir, os.path.join(KEPT, "beds")):
            print(f"[convergence] bed of {var['name']} copied from reference/beds/{bed_key(cfg)} (kept, not built)")
        if not os.path.isfile(os.path.join(bdir, "bed.txt")):
            todo.setdefault(bdir, (var["name"], solver.yade("yade_scripts/bed.py", [cfgp, bdir], 1), bdir))
    tasks = list(todo.values())
    # bed.py writes bed.txt last; run_all skips a run by its meta.json, so beds get their own marker
    failed = 0
    if tasks:
        print(f"[convergence] building {len(tasks)} beds, {jobs} at a time", flush=True)
        failed = run_all([(n, c, d) for n, c, d in tasks], jobs, "convergence bed", done_file="bed.txt")
    for var, cfg, cfgp, bdir, bed in prepared:
        if var.get("tiles") and not os.path.isfile(bed) and os.path.isfile(os.path.join(bdir, "bed.txt")):
            bedfile.tile_file(os.path.join(bdir, "bed.txt"), bed, *var["tiles"])
    return failed


def run_dir(base, name, v, sx, sy):
    return os.path.join(base, "runs", name, f"v{v:g}_x{sx:g}_y{sy:g}")


def run_bed_summary(out, bdir):
    """The summary of the bed build a run ran on: its own copy when it came from the kept study,
    else the variant's bed here (None when neither exists)."""
    for path in (os.path.join(out, "bed_summary.json"), os.path.join(bdir, "bed_summary.json")):
        if os.path.isfile(path):
            with open(path) as fh:
                return json.load(fh)
    return None


def build_tag(summary):
    """One bed build, as the fields bed.py derives from its spheres (kept.seed.BED_FIELDS)."""
    return "unknown" if summary is None else "|".join(repr(summary.get(k)) for k in BED_FIELDS)


def seed_from_kept(prepared, study, base, src):
    """Copy the kept runs of this study in (see the module's doc); returns how many were copied."""
    copied = other = 0
    for (var, cfg, cfgp, bdir, bed), v, sx, sy in variant_runs(prepared, study):
        dst, kept = run_dir(base, var["name"], v, sx, sy), run_dir(src, var["name"], v, sx, sy)
        if os.path.isfile(os.path.join(dst, "meta.json")) or not all(
                os.path.isfile(os.path.join(kept, f)) for f in KEPT_RUN_FILES):
            continue
        with open(os.path.join(kept, "meta.json")) as fh:
            m = json.load(fh)
        with open(os.path.join(kept, "variant.json")) as fh:
            kv = json.load(fh)
        why = (differs(m, for_velocity(cfg, v), stage="runs", contact="sphere", velocity=v, shift_dp=sx, shift_y_dp=sy)
               or fields_differ(kv, tiles=var.get("tiles"), bed_of=var.get("bed_of")))
        if why:
            other += 1
            print(f"[convergence] kept {os.path.relpath(kept, ROOT)} is of {why}: rerun")
            continue
        folder.copy_run(kept, dst, KEPT_RUN_FILES)
        copied += 1
    if copied or other:
        print(f"[convergence] {copied} run(s) copied from {os.path.relpath(src, ROOT)} (kept, not rerun), {other} of another config")
    return copied


KEPT_RUN_FILES = ("force.csv", "bed_summary.json", "variant.json", "meta.json")
KEPT_OUTPUTS = ("convergence.csv", "summary.csv", "front.csv", "report.md", "front.png", "convergence.png")


def keep(prepared, study, study_path, base, dest):
    """Write the report, its tables and figures and every finished run (with the bed summary of its
    build and its variant's spec) into dest (tracked), by the kept-result protocol (kept/folder.py).
    Kept runs that this study did not produce here stay (no result is lost)."""
    n = 0
    with folder.rewritten(dest, carry=("runs",)) as tmp:
        os.makedirs(os.path.join(tmp, "runs"), exist_ok=True)
        for f in KEPT_OUTPUTS:
            shutil.copy(os.path.join(base, f), os.path.join(tmp, f))
        shutil.copy(study_path, os.path.join(tmp, "study.yaml"))
        for (var, cfg, cfgp, bdir, bed), v, sx, sy in variant_runs(prepared, study):
            out = run_dir(base, var["name"], v, sx, sy)
            if not os.path.isfile(os.path.join(out, "meta.json")):
                continue
            summ = run_bed_summary(out, bdir)
            if summ is None:
                sys.exit(f"error: no bed summary for {out} (its bed {bdir} is gone): nothing kept")
            d = run_dir(tmp, var["name"], v, sx, sy)
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            write_json_atomic(os.path.join(d, "bed_summary.json"), summ)
            write_json_atomic(os.path.join(d, "variant.json"), var)
            folder.copy_run(out, d, ("force.csv", "meta.json"))
            n += 1
    print(f"[convergence] {n} runs and the report kept in {os.path.relpath(dest, ROOT)}")


def realisations(study):
    r = study["realisations"]
    return [(sx, sy) for sx in r["shifts_x_dp"] for sy in r["shifts_y_dp"]]


def run_tasks(prepared, study, base, stl, velocities=None):
    """The runs, realisation-major: a study stopped early has every variant at its first
    realisations. `velocities`: only these (a subset of the study's); the report still covers all."""
    tasks = []
    for sx, sy in realisations(study):
        for v in study["velocities"]:
            if velocities and v not in velocities:
                continue
            for var, cfg, cfgp, bdir, bed in prepared:
                out = run_dir(base, var["name"], v, sx, sy)
                cmd = solver.yade("yade_scripts/drag.py", [cfgp, bed, stl, repr(v), out, "--contact", "sphere",
                                                           "--shift-dp", repr(sx), "--shift-y-dp", repr(sy)], cfg["drag"]["threads"])
                tasks.append((f"{var['name']} v={v:g} ({sx:g}, {sy:g})", cmd, out))
    return tasks


def collect(prepared, study, base):
    rows = []
    for (var, cfg, cfgp, bdir, bed), v, sx, sy in variant_runs(prepared, study):
        done = read_run(run_dir(base, var["name"], v, sx, sy))
        if done is None:
            continue
        m, h = done
        rel, t = window_trend(h.x, h.F_d, h.steps, m["window"])
        summ = run_bed_summary(run_dir(base, var["name"], v, sx, sy), bdir)
        rows.append({"variant": var["name"], "knob": var["knob"], "value": str(var["value"]), "velocity": v,
                     "bed": os.path.relpath(bed, ROOT),
                     "bed_build": build_tag(summ),
                     "phi": float(summ.get("phi_interior", math.nan)) if summ else math.nan,
                     "shift_x_dp": sx, "shift_y_dp": sy, "F_d": m["F_d_mean"], "F_d_block_se": m["F_d_stderr"],
                     "trend_rel": rel, "trend_t": t,
                     "steady": is_steady(rel, t),
                     "particles": m["particles"], "steps": m["steps_driven"], "dt": m["dt"],
                     "wall_time_s": m["wall_time_s"], "us_per_particle_step": m["us_per_particle_step"],
                     "particle_steps_per_s": m["particles"] * m["steps_driven"] / max(m["drive_wall_time_s"], 1e-9),
                     **box_means(m)})
    return pd.DataFrame(rows)


BOX = ("lid_rise_dp", "F_top_over_pA", "F_bottom_over_pA", "phi_bed")


def summarise(df):
    out = []
    for (name, v), g in df.groupby(["variant", "velocity"], sort=False):
        mean, se, sd, many = over_realisations(g.F_d, g.F_d_block_se)
        out.append({"variant": name, "knob": g.knob.iloc[0], "value": g.value.iloc[0], "velocity": v, "n": len(g),
                    "F_d": mean, "F_d_se": se if many else math.nan, "F_d_sd": sd,
                    "not_steady": int((~g.steady).sum()), "particles": int(g.particles.iloc[0]),
                    "wall_time_s": float(g.wall_time_s.mean()), "us_per_particle_step": float(g.us_per_particle_step.mean()),
                    **{k: float(g[k].mean()) if k in g else math.nan for k in BOX}})
    s = pd.DataFrame(out)
    # change against the base variant, same velocity, with the combined standard error
    for col in ("rel_change", "rel_change_se", "paired_change", "paired_change_se", "pairs"):
        s[col] = math.nan
    for i, r in s.iterrows():
        b = s[(s.variant == "base") & (s.velocity == r.velocity)]
        if b.empty or r.variant == "base":
            continue
        b = b.iloc[0]
        s.loc[i, "rel_change"] = r.F_d / b.F_d - 1
        s.loc[i, "rel_change_se"] = (r.F_d / b.F_d) * math.hypot(r.F_d_se / r.F_d, b.F_d_se / b.F_d)
        # paired, realisation by realisation, where the variant runs on the base's own bed (same start
        # positions in the same packing): the bed's spread cancels, the knob's own effect remains
        mine = df[(df.variant == r.variant) & (df.velocity == r.velocity)]
        ref = df[(df.variant == "base") & (df.velocity == r.velocity)]
        pr = mine.merge(ref, on=["shift_x_dp", "shift_y_dp"], suffixes=("", "_b"))
        pr = pr[(pr.bed == pr.bed_b) & (pr.bed_build == pr.bed_build_b)]
        if len(pr):
            ratio = (pr.F_d / pr.F_d_b - 1).to_numpy()
            s.loc[i, "pairs"] = len(ratio)
            s.loc[i, "paired_change"], s.loc[i, "paired_change_se"] = mean_se(ratio)
    return s


def with_rates(s, df):
    """The summary with each variant's measured particle-steps per second (mean over its runs)."""
    s = s.copy()
    rate = df.groupby(["variant", "velocity"]).particle_steps_per_s.mean()
    s["particle_steps_per_s"] = [rate.get((r.variant, r.velocity), math.nan) for r in s.itertuples()]
    return s


def kept_scenes(kept, exclude):
    """The other kept LIGGGHTS scenes (reference/<name>/, not the reference itself) as front rows:
    the same sphere at other boxes and laws, measured by studies.paperbox."""
    rows = []
    for name in sorted(os.listdir(kept)) if os.path.isdir(kept) else []:
        d = os.path.join(kept, name)
        if name == exclude or not (os.path.isfile(os.path.join(d, "summary.csv")) and os.path.isfile(os.path.join(d, "study.yaml"))):
            continue
        st = yaml.safe_load(open(os.path.join(d, "study.yaml")))
        if not {"law", "tiles"} <= set(st or {}):   # a kept study of another kind (a convergence study): not a scene
            continue
        extra = ", ".join(f"{k}={v}" for k, v in (st.get("overrides") or {}).items() if k.startswith(("validation.", "material.")))
        for r in pd.read_csv(os.path.join(d, "summary.csv")).itertuples():
            rows.append({"variant": f"liggghts:{name}", "knob": "LIGGGHTS scene",
                         "value": f"{st['law']}, tiles {st['tiles'][0]}x{st['tiles'][1]}" + (f", {extra}" if extra else ""),
                         "velocity": r.velocity, "n": r.n, "F_d": r.F_d, "F_d_se": r.F_d_se if r.n > 1 else math.nan,
                         "wall_time_s": r.wall_time_s, "particle_steps_per_s": 1e6 / r.us_per_particle_step})
    return pd.DataFrame(rows)


def errors_against(s, ref):
    """Each row's error against a paper-box summary at its velocity (F_d / F_ref - 1) with the
    combined SE; NaN where it has no point."""
    s = s.copy()
    for col in ("ref_F_d", "ref_se", "error", "error_se"):
        s[col] = math.nan
    if ref is None:
        return s
    for i, r in s.iterrows():
        m = ref[np.isclose(ref.velocity, r.velocity)]
        if m.empty:
            continue
        F, se = float(m.F_d.iloc[0]), float(m.F_d_se.iloc[0])
        s.loc[i, ["ref_F_d", "ref_se"]] = F, se
        s.loc[i, "error"] = r.F_d / F - 1
        # unknown spread (one realisation) stays unknown: NaN, never zero
        s.loc[i, "error_se"] = (r.F_d / F) * math.hypot(r.F_d_se / r.F_d, se / F)
    return s


def runs_machine(kept):
    """The machine the kept runs ran on, as the kept report first said (runs record no CPU)."""
    p = os.path.join(kept, "report.md")
    m = re.search(r"Machine: (.+?)(?: \(the runs', as first reported; [^)]*\))?\. The sphere", open(p, encoding="utf-8").read()) \
        if os.path.isfile(p) else None
    return m.group(1) if m else "not recorded"


def read_against(paths):
    """[(label, path, frame)] for each paper-box summary that exists (its folder's name the label); a
    missing one is said and skipped (no error is invented against it), a malformed one is refused."""
    refs = []
    for path in paths:
        if not os.path.isfile(path):
            print(f"[convergence] no paper-box summary at {path}: no errors against it")
            continue
        ref = pd.read_csv(path)
        if not {"velocity", "F_d", "F_d_se"} <= set(ref.columns):
            sys.exit(f"error: paper-box summary {path}: needs the columns velocity, F_d, F_d_se (has {list(ref.columns)})")
        refs.append((os.path.basename(os.path.dirname(os.path.abspath(path))), path, ref))
    return refs


def pareto(wall, err):
    """True where no other point is at least as cheap and at least as accurate, and better in one."""
    wall, err = np.asarray(wall, float), np.abs(np.asarray(err, float))
    on = np.zeros(len(wall), bool)
    for i in range(len(wall)):
        if not (math.isfinite(wall[i]) and math.isfinite(err[i])):
            continue
        better = (wall <= wall[i]) & (err <= err[i]) & ((wall < wall[i]) | (err < err[i]))
        on[i] = not better.any()
    return on


def front_table(s):
    """The front CSV: one row per variant, velocity and paper box (s has its `against`
    column), the Pareto front marked per velocity and paper box."""
    cols = ["variant", "knob", "value", "velocity", "F_d", "F_d_se", "n", "wall_time_s", "particle_steps_per_s",
            "ref_F_d", "ref_se", "error", "error_se", "against"]
    f = s[cols].copy()
    f.insert(4, "shape", "sphere")
    f["pareto"] = False
    for _, g in f.groupby(["velocity", "against"]):
        f.loc[g.index, "pareto"] = pareto(g.wall_time_s, g.error)
    return f


def plot_front(path, f, refs):
    """Wall time against |error|, a panel per paper box (refs: label -> its summary frame)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = list(refs) or [""]
    fig, axes = plt.subplots(1, len(labels), figsize=(6.5 * len(labels), 4.5), squeeze=False)
    for ax, label in zip(axes[0], labels):
        ref = refs.get(label)
        ref_wall = dict(zip(ref.velocity, ref.wall_time_s)) if ref is not None and "wall_time_s" in ref else {}
        g_ref = f[(f.against == label) & f.error.notna()]
        for v, g in g_ref.groupby("velocity"):
            line = ax.errorbar(g.wall_time_s, 100 * g.error.abs(), yerr=100 * g.error_se.fillna(0), fmt="o", capsize=3,
                               label=f"v = {v:g} m/s", alpha=0.8)
            on = g[g.pareto].sort_values("wall_time_s")
            ax.plot(on.wall_time_s, 100 * on.error.abs(), "-", color=line[0].get_color(), lw=1)
            for r in g.itertuples():
                ax.annotate(r.variant, (r.wall_time_s, 100 * abs(r.error)), fontsize=7, xytext=(3, 3), textcoords="offset points")
            if v in ref_wall:
                ax.axvline(ref_wall[v], color=line[0].get_color(), ls=":", lw=1)
        ax.axhline(10, color="k", ls="--", lw=0.6)
        if len(g_ref):
            ax.set_xscale("log"); ax.set_yscale("log")
            ax.legend(fontsize=8)
        ax.set_xlabel("wall time per run (s; dotted: the paper box's own run, 2 MPI ranks)")
        ax.set_ylabel("|F̄_d / F̄_ref - 1| (%); dashed: the 10 % target")
        ax.set_title(f"against {label}: lines join the Pareto front" if label else "nothing to compare against: no errors")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def report(s, df, profile, study_path, mach, refs, front):
    """refs: [(label, path, frame)]; front: the front table, a row per variant, velocity and paper box."""
    lines = [f"# Convergence study, base profile `{profile}`", "",
             f"Study: `{os.path.relpath(study_path, ROOT)}`. Machine: {mach}. The sphere as one YADE sphere body; "
             "F_d is the steady-window mean of each run, averaged over realisations (the bed shifted); "
             "SE is the standard error over realisations (not one run's block error). `change` is against "
             "the base variant at the same velocity, with its combined SE. A run is `not steady` when its "
             f"F_d changes by more than {CLIMB:.0%} over the window at more than {CLIMB_T:g} SE of the trend.", "",
             "| variant | knob | value | v (m/s) | n | F_d (N) | SE (N) | change | paired change (same bed) | not steady | spheres | "
             "wall per run (s) | µs / particle-step |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def pm(x, se, n=None):
        if not math.isfinite(x):
            return ""
        tail = f" ± {se:.1%}" if math.isfinite(se) else " (one realisation on a side: no SE)"
        return f"{x:+.1%}{tail}" + (f", {int(n)} pairs" if n is not None and math.isfinite(n) else "")
    for r in s.itertuples():
        lines.append(f"| {r.variant} | {r.knob} | {r.value} | {r.velocity:g} | {r.n} | {r.F_d:.4g} | {r.F_d_se:.2g} | "
                     f"{pm(r.rel_change, r.rel_change_se)} | {pm(r.paired_change, r.paired_change_se, r.pairs)} | "
                     f"{r.not_steady} | {r.particles} | {r.wall_time_s:.0f} | {r.us_per_particle_step:.3g} |")
    for label, ref_path, _ in refs or []:
        lines += ["", f"## Against {label} ({ref_path}: the paper's scene, LIGGGHTS)", "",
                  "Error = F̄_d / F̄_ref - 1 with the combined SE (blank where the paper box has no point or one "
                  "side has one realisation). `front`: no other variant is both cheaper and closer.", "",
                  "| v (m/s) | F̄_ref (N) | variant | F_d (N) | error | wall per run (s) | front |", "|---|---|---|---|---|---|---|"]
        g = front[(front.against == label) & front.error.notna()]
        for r in g.sort_values(["velocity", "wall_time_s"]).itertuples():
            lines.append(f"| {r.velocity:g} | {r.ref_F_d:.4g} ± {r.ref_se:.2g} | {r.variant} | {r.F_d:.4g} | "
                         f"{pm(r.error, r.error_se)} | {r.wall_time_s:.0f} | {'yes' if r.pareto else ''} |")
    lines += verdicts(s)
    lines += box_section(s)
    if refs:
        lines += targets(s, df, front, refs, profile)
    lines += ["", "Runs (one row per realisation): convergence.csv. Figures: convergence.png, front.png (front.csv)."]
    return "\n".join(lines).replace("| nan |", "| – |") + "\n"


def verdicts(s):
    """Each knob's verdict in one line: its change against the base at each velocity (paired, run by
    run on the base's own bed, where it can be; else the change of the means), and at each velocity
    whether F̄_d is within TARGET of the base with its error bar (|change| + SE <= TARGET), moved
    beyond it (|change| - SE > TARGET), or unresolved (the error bar straddles the target)."""
    L = ["", f"## Each knob's verdict (within: |change| + its SE ≤ {TARGET:.0%}; moves: |change| − SE > "
         f"{TARGET:.0%}; else unresolved at this number of realisations)", ""]
    for name, g in s[s.variant != "base"].groupby("variant", sort=False):
        parts, calls = [], []
        for r in g.sort_values("velocity").itertuples():
            paired = math.isfinite(r.paired_change)
            c, se = (r.paired_change, r.paired_change_se) if paired else (r.rel_change, r.rel_change_se)
            if not math.isfinite(c):
                continue
            if not math.isfinite(se):
                call = "no SE"
            elif within_target(c, se):
                call = "within"
            elif abs(c) - se > TARGET:
                call = "moves"
            else:
                call = "unresolved"
            calls.append(call)
            parts.append(f"{r.velocity:g} m/s {c:+.0%}" + (f" ± {se:.0%}" if math.isfinite(se) else "")
                         + (" paired" if paired else "") + f" ({call})")
        if not parts:
            continue
        if "moves" in calls:
            word = "**moves F̄_d** at " + ", ".join(p.split(" m/s")[0] + " m/s" for p, c in zip(parts, calls) if c == "moves")
        elif all(c == "within" for c in calls):
            word = "converged (within the target at every velocity)"
        else:
            word = "not decided: error bars wider than the target" + (" or one realisation" if "no SE" in calls else "")
        L.append(f"- {name} ({g.knob.iloc[0]}: {g.value.iloc[0]}): {word}; " + ", ".join(parts) + ".")
    return L


def box_section(s):
    """The box's state in the steady window (means over realisations), where the runs recorded it."""
    b = s[s[list(BOX)].notna().any(axis=1)] if set(BOX) <= set(s.columns) else s.iloc[:0]
    if b.empty:
        return []
    L = ["", "## The box in the steady window", "",
         "Means over realisations: the top layer's rise (d_p; 0 with fixed layers, blank without a top layer), the "
         "z force the bed exerts on the top and the bottom layer over the confining load p Lx Ly (the top layer "
         "carries p Lx Ly plus its own weight when the bed is at rest and held), the bed's mean solid fraction "
         "between the layers' centre planes.", "",
         "| variant | v (m/s) | lid rise (d_p) | F_top / pA | F_bottom / pA | φ_bed |", "|---|---|---|---|---|---|"]
    for r in b.itertuples():
        L.append(f"| {r.variant} | {r.velocity:g} | {r.lid_rise_dp:.3g} | {r.F_top_over_pA:.3g} | "
                 f"{r.F_bottom_over_pA:.3g} | {r.phi_bed:.4f} |")
    return L


TARGET = 0.10   # the target: the default's F_d within 10 % of the paper box, error bars included
PHI_TOL = 0.01  # the paper's phi = 0.59 +- 0.01


def within_target(err, se):
    """The target's test: |err| + se <= TARGET; an unknown SE never meets it."""
    return math.isfinite(se) and abs(err) + se <= TARGET


def phi_slopes(s, df):
    """d ln F_d / d phi of each solid-fraction variant against the base at the same velocity, from
    the mean interior phi of the beds their runs ran on: [(variant, v, phi, phi_base, slope)]."""
    out = []
    for r in s[s.knob == "solid fraction"].itertuples():
        b = s[(s.variant == "base") & (s.velocity == r.velocity)]
        phi = df[(df.variant == r.variant) & (df.velocity == r.velocity)].phi.mean()
        phi_b = df[(df.variant == "base") & (df.velocity == r.velocity)].phi.mean()
        if b.empty or not (math.isfinite(phi) and math.isfinite(phi_b)) or abs(phi - phi_b) < 1e-4 or r.F_d <= 0:
            continue
        out.append((r.variant, r.velocity, phi, phi_b, math.log(r.F_d / b.F_d.iloc[0]) / (phi - phi_b)))
    return out


def targets(s, df, front, refs, profile):
    """The targets as measured, and what the first would take: lines of report.md.
    refs: [(label, path, frame)]; front: the front table (YADE variants and kept LIGGGHTS scenes)."""
    L = ["", "## The targets: met or not, and what each would take", "",
         f"**F̄_d within {TARGET:.0%} of the paper box at 1 and 3 m/s, error bars included** (met when "
         f"|error| + its SE ≤ {TARGET:.0%}; the closest YADE variant of this study):", "",
         "| against | v (m/s) | closest variant | error | met |", "|---|---|---|---|---|"]
    yade = front[~front.variant.str.startswith("liggghts:") & front.error.notna()].copy()
    yade["met"] = [within_target(e, se) for e, se in zip(yade.error, yade.error_se)]
    for (label, v), g in yade.groupby(["against", "velocity"], sort=False):
        r = g.loc[g.error.abs().idxmin()]
        tail = f" ± {r.error_se:.1%}" if math.isfinite(r.error_se) else " (no SE)"
        L.append(f"| {label} | {v:g} | {r.variant} | {r.error:+.1%}{tail} | {'yes' if r.met else '**no**'} |")
    # the target is both velocities at once: a variant that meets one only is not a scene that measures the drag
    L.append("")
    for label, g in yade.groupby("against", sort=False):
        vs = sorted(g.velocity.unique())
        both, one = [], []
        for n, h in g.groupby("variant", sort=False):
            if len(h) == len(vs) and h.met.all():
                both.append(n)
            elif h.met.any():
                one.append(f"{n} ({', '.join(f'{v:g}' for v in h[h.met].velocity)} m/s only)")
        L.append(f"- against {label}, variants that meet it at {' and '.join(f'{v:g}' for v in vs)} m/s together: "
                 f"{', '.join(both) or '**none**'}" + (f"; at one velocity only: {', '.join(one)}" if one else "") + ".")
    # the one scene known to meet it is the paper box's own: its cost in YADE at this study's rate
    # the fastest base run: walls of shared cores are slower, never faster, than the machine's own rate
    rate = df[df.variant == "base"].us_per_particle_step.min()
    try:
        cfg = resolve(profile)
        vels, n_shapes = cfg["drag"]["velocities"], len(shape_names(cfg))
    except ConfigError:
        vels, n_shapes = [], 0
    for label, path, _ in refs:
        runs_csv = os.path.join(ROOT, os.path.dirname(path), "runs.csv")
        if not (os.path.isfile(runs_csv) and math.isfinite(rate)):
            continue
        runs = pd.read_csv(runs_csv)
        if not {"velocity", "particles", "steps", "wall_time_s"} <= set(runs.columns) or runs.empty:
            continue
        L += ["", f"What it would take: the paper box's own scene, the one scene known to meet it (in YADE with its "
              "dashpots too, which CohFrictMat lacks: `drag.law: mindlin` has them), priced from "
              f"{label}'s runs at this study's YADE rate ({rate:.3g} µs per particle-step, the base variant's fastest "
              "run, one core; sphere body):", ""]
        for r in runs.sort_values("velocity").itertuples():
            ps = r.particles * r.steps
            L.append(f"- {r.velocity:g} m/s: {r.particles:,} spheres × {r.steps:,} steps = {ps:.3g} particle-steps: "
                     f"YADE ≈ {ps * rate * 1e-6 / 3600:.3g} h a run; LIGGGHTS took {r.wall_time_s / 3600:.2g} h "
                     f"({getattr(r, 'ranks', '?')} MPI ranks).")
        r0 = runs.sort_values("velocity").iloc[0]
        if vels and n_shapes:
            # same travel and dt: the steps scale as 1 / v
            ps = sum(r0.particles * r0.steps * r0.velocity / v for v in vels) * n_shapes
            L.append(f"- `{profile}`'s Figure 3 ({n_shapes} shapes × {len(vels)} velocities, "
                     f"{min(vels):g}–{max(vels):g} m/s) in that scene, steps ∝ 1 / v: {ps:.3g} particle-steps, "
                     f"YADE ≈ {ps * rate * 1e-6 / 3600:,.0f} core-hours; at LIGGGHTS' rate here "
                     f"{ps * r0.wall_time_s / (r0.particles * r0.steps) / 3600:,.0f} h on {int(r0.get('ranks', 2))} cores.")
        break   # one paper box's runs give the scale; the other's scene is the same box
    stiff = s[(s.knob == "stiffness") & s.rel_change.notna()]
    if len(stiff):
        L += ["", f"**The rigid-grain limit** (F̄_d independent of E within {TARGET:.0%}, error bar included):", ""]
        for r in stiff.itertuples():
            ratio, se = 1 + r.rel_change, r.rel_change_se
            inside = within_target(r.rel_change, se)
            L.append(f"- {r.variant} ({r.value}), {r.velocity:g} m/s: F̄_d × {ratio:.3g}"
                     + (f" ± {se:.2g}" if math.isfinite(se) else " (no SE)") + " against the base: "
                     + ("inside it." if inside else "**not** in the limit: the drag follows the particle stiffness."))
    slopes = phi_slopes(s, df)
    if slopes:
        L += ["", f"**The paper box itself is defined only up to the paper's φ = 0.59 ± {PHI_TOL:g}.** "
              "Measured here, d ln F̄_d / d φ of the fixed-layer scene against the base bed:", ""]
        for name, v, phi, phi_b, k in slopes:
            L.append(f"- {name}, {v:g} m/s: φ {phi_b:.4f} → {phi:.4f}: {k:+.3g}, a factor "
                     f"{math.exp(abs(k) * PHI_TOL):.3g} per {PHI_TOL:g} of φ.")
    L += ["", "The other targets are the figure sweep's: the shape effect (sphere against D_f 2.6, R_r 0.2 apart by "
          "more than 3 combined SE at every velocity, with the realisations it would need) is judged in summary.md of "
          f"`make figures PROFILE={profile}-r2`, and `make figure3`'s time from a fresh clone is measured, not "
          "asserted (README)."]
    return L


def plot(path, s, df):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    vels = sorted(s.velocity.unique())
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    ax = axes[0]
    names = list(dict.fromkeys(s.variant))
    for k, v in enumerate(vels):
        g = s[s.velocity == v].set_index("variant").reindex(names)
        x = np.arange(len(names)) + 0.25 * k
        ax.errorbar(x, g.F_d, yerr=g.F_d_se, fmt="o", capsize=3, label=f"v = {v:g} m/s")
        d = df[df.velocity == v]
        for i, n in enumerate(names):
            pts = d[d.variant == n]
            ax.plot(np.full(len(pts), x[i] + 0.08), pts.F_d, ".", color="0.6", ms=4)
    ax.set_xticks(np.arange(len(names)) + 0.125 * (len(vels) - 1)); ax.set_xticklabels(names, rotation=30, ha="right")
    ax.set_ylabel("F̄_d (N): mean ± SE over realisations (grey: runs)"); ax.set_yscale("log"); ax.legend()
    ax = axes[1]
    for k, v in enumerate(vels):
        g = s[(s.velocity == v) & s.rel_change.notna()]
        ax.errorbar(g.wall_time_s, 100 * g.rel_change, yerr=100 * g.rel_change_se, fmt="o", capsize=3, label=f"v = {v:g} m/s")
        for r in g.itertuples():
            ax.annotate(r.variant, (r.wall_time_s, 100 * r.rel_change), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(0, color="k", lw=0.5)
    if s.rel_change.notna().any():   # nothing to compare before the base has runs
        ax.set_xscale("log")
        ax.legend()
    ax.set_xlabel("wall time per run (s)"); ax.set_ylabel("change of F̄_d against base (%)")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


NAME, FLAGS = "convergence", ("profile", "study", "jobs", "report-only", "out", "keep")


def arguments(ap):
    ap.add_argument("--variants", nargs="*", help="only these variants (default: all)")
    ap.add_argument("--velocities", nargs="*", type=float, help="only these of the study's velocities (default: all)")
    ap.add_argument("--against", action="append", metavar="SUMMARY",
                    help="a paper-box summary.csv (studies.paperbox) the errors are taken against; may be given again "
                         "(default: reference/paper_sphere_norolldamp/ and reference/paper_sphere/)")
    ap.add_argument("--kept", metavar="DIR", help="the kept study (default reference/convergence_<P>/): its runs copied in "
                                                  "before running; --keep without a folder writes it")
    ap.add_argument("--seed-from", action="append", default=[],
                    help="another kept study whose runs of the same variant name and config are copied in too (may be given again)")


def run(a):
    study = load_study(a.study)
    if a.variants:
        unknown = set(a.variants) - {v["name"] for v in study["variants"]}
        if unknown:
            sys.exit(f"error: unknown variants {sorted(unknown)} (the study has {[v['name'] for v in study['variants']]})")
    if a.velocities:
        unknown = set(a.velocities) - set(study["velocities"])
        if unknown:
            sys.exit(f"error: velocities {sorted(unknown)} are not the study's (allowed: {study['velocities']})")
    base = a.out or os.path.join(results_root(), a.profile, "convergence")
    # the bed cache every study shares (results/beds/<bed key>/: the key hashes every bed input,
    # whatever the profile); a study written elsewhere (--out) keeps its own
    beds_root = os.path.join(a.out, "beds") if a.out else os.path.join(results_root(), "beds")
    prepared = prepare(a.profile, study, base, beds_root)
    # --variants / --velocities: run only those; the report covers every variant with finished runs
    selected = [p for p in prepared if not a.variants or p[0]["name"] in a.variants]
    stl = os.path.join(results_root(), a.profile, "shapes", "sphere.stl")
    if not a.report_only:
        skeleton.need(stl, f"make shapes PROFILE={a.profile}")
    kept = a.kept or os.path.join(KEPT, f"convergence_{a.profile}")
    for src in [kept] + a.seed_from:
        seed_from_kept(prepared, study, base, src)
    failed = 0
    if not a.report_only:
        failed += build_beds(pending(selected, study, base), a.jobs)
        ready = [p for p in selected if os.path.isfile(p[4])]
        failed += run_all(run_tasks(ready, study, base, stl, a.velocities), a.jobs, "convergence")
    df = collect(prepared, study, base)
    if df.empty:
        sys.exit("error: no finished convergence runs yet: nothing to report (run without --report-only)")
    # the paper boxes: --against, else the study's own list (`against: []` for a scene no kept
    # paper-box run is of), else the fixed-layer paper scene's
    refs = read_against(a.against or [os.path.join(ROOT, r) for r in study.get("against", [])]
                           if a.against or "against" in study else DEFAULT_REFS)
    s = with_rates(summarise(df), df)
    fronts = []
    for label, path, ref in refs:
        # the other kept LIGGGHTS scenes join the front when the errors are taken against a kept paper box
        kept_ref = os.path.dirname(os.path.dirname(os.path.abspath(path))) == os.path.abspath(KEPT)
        scenes = kept_scenes(KEPT, label) if kept_ref else pd.DataFrame()
        rows = errors_against(pd.concat([s, scenes], ignore_index=True) if len(scenes) else s, ref)
        fronts.append(front_table(rows.assign(against=label)))
    # summary.csv carries the errors against the first paper box; front.csv has a row per paper box
    s = errors_against(s, refs[0][2] if refs else None)
    f = pd.concat(fronts, ignore_index=True) if fronts else front_table(s.assign(against=""))
    mach = machine()
    where = f"{mach['cpu']}, {mach['cores']} cores"
    if a.report_only:   # rewritten from finished runs: their walls are the machine they ran on, not this one
        where = f"{runs_machine(kept)} (the runs', as first reported; this report rewritten from them on {where})"
    text = report(s, df, a.profile, a.study, where,
                  [(label, os.path.relpath(path, ROOT), ref) for label, path, ref in refs], f)
    return skeleton.Outputs(base, tables={"front.csv": f, "convergence.csv": df, "summary.csv": s},
                            figures={"front.png": lambda p: plot_front(p, f, {label: ref for label, _, ref in refs}),
                                     "convergence.png": lambda p: plot(p, s, df)},
                            reports={"report.md": text}, echo=True, failed=failed,
                            keep=lambda dest: keep(prepared, study, a.study, base, dest), kept=kept)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
