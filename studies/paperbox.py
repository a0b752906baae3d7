"""The paper box: the sphere (or another shape, the study's `shape`) in the paper's scene, computed by
LIGGGHTS (the paper's solver), or by YADE on the same bed for the tie between the two (`solver: yade`).

    python -m studies.paperbox [--study configs/studies/paperbox.yaml] [--report-only] [--keep]

Steps, each a file that is skipped when it exists (a killed study resumes, a finished run is never
redone): the study's config (the profile with the study's overrides, validated as a profile);
the base bed (yade_scripts/bed.py under that config); the base tiled to the paper's footprint
(bedfile.tile_file); the sphere meshed at the profile's mesh; one run per velocity and
realisation (the bed shifted in x): LIGGGHTS on `ranks` MPI processes, or YADE's drag.py with the
single contact on `threads` threads (it checkpoints every drag.checkpoint_s and resumes). Written under
results/<profile>/paperbox/<name>/: runs.csv (one row per run, window trend included), summary.csv
(per velocity: mean over realisations and its standard error), report.md, paperbox.png.

`--keep` copies what the studies compare against into the repository, reference/<name>/: the
summary, the runs, each run's force.csv and meta.json (config, solver version, git commit), the
base bed's summary and the study file; the base bed itself (a few hundred kB) once in
reference/beds/<bed key>/ (its key in reference/<name>/bed_key), after every run that finishes (a
study of hours stopped part-way, or moved to another machine, keeps what it finished; the run in
progress resumes from its restart files on the same machine). studies.convergence reads
reference/<name>/summary.csv.
"""
import json
import math
import os
import shutil
import sys

import pandas as pd

from analysis import solver
from analysis.config import ConfigError, bed_dir, bed_key, resolve, results_root
from analysis.plotting import save_figure
from dragcore import bedfile
from dragcore.files import write_if_changed
from dragcore.names import ShapeNameError, parse_shape_name
from dragcore.steady import CLIMB, CLIMB_T, box_means, confining_load, is_steady, over_realisations, window_trend
from kept import folder
from kept.bedseed import copy_kept_bed
from kept.identity import differs
from studies import skeleton, studyfile
from studies.inputs import mesh_stl
from studies.machine import machine
from studies.pool import KEPT, ROOT, read_run, run_all

STUDY = os.path.join(ROOT, "configs", "studies", "paperbox.yaml")
LAWS = ("matched", "matched_damped", "hertz", "hooke")     # liggghts.deck's
YADE_LAWS = ("matched", "cohfrict", "mindlin")             # drag.py's --law: matched is LIGGGHTS' matched term by term
RUN_FILES = {"liggghts": ("force.csv", "in.drag", "meta.json"), "yade": ("force.csv", "meta.json")}


SCHEMA = {"profile": ("name", None, None, "the profile the study's scene starts from"),
          "tiles": studyfile.TILES, "solver": ("str:liggghts|yade", None, None, "the solver of the runs"),
          "law": ("str:" + "|".join(dict.fromkeys(LAWS + YADE_LAWS)), None, None, "the solver's law (docs/validation.md)"),
          "velocities": studyfile.VELOCITIES, "realisations.shifts_x_dp": studyfile.SHIFTS,
          "realisations.velocities": ("floats", studyfile.VELOCITIES[1], studyfile.VELOCITIES[2],
                                      "the velocities the shifts after the first run at (default: every velocity)"),
          "ranks": ("int", 1, 1024, "MPI processes per LIGGGHTS run"),
          "threads": ("int", 1, 1024, "YADE threads per run (solver yade)"),
          "bed_threads": ("int", 1, 1024, "YADE threads of the base bed's build"),
          "restart_every_D": ("float", 0.0, 100.0, "LIGGGHTS restart files every this travel in D (0: none)")}


def load_study(path):
    s = studyfile.load(path, SCHEMA, free=("name", "shape", "overrides"),
                       required=("name", "profile", "tiles", "law", "velocities", "realisations.shifts_x_dp", "bed_threads"))
    if not (isinstance(s["name"], str) and s["name"] and "/" not in s["name"]):
        studyfile.refuse(path, f"name = {s['name']!r} (allowed: a folder name, without '/')")
    # the intruder: the sphere unless the study names another shape of the grid's convention
    try:
        parse_shape_name(s.setdefault("shape", "sphere"))
    except ShapeNameError as e:
        studyfile.refuse(path, str(e))
    s.setdefault("restart_every_D", 0.0)
    bad = not_study_velocity(s, s["realisations"].get("velocities"), "realisations.velocities[{i}] = {v!r}")
    if bad:
        studyfile.refuse(path, bad)
    solver_name = s.setdefault("solver", "liggghts")
    laws, each = (LAWS, "ranks") if solver_name == "liggghts" else (YADE_LAWS, "threads")
    if s["law"] not in laws:
        studyfile.refuse(path, f"law = {s['law']!r} is not a {solver_name} law (allowed with solver {solver_name}: {', '.join(laws)})")
    if each not in s:
        what = "MPI processes" if each == "ranks" else "YADE threads"
        studyfile.refuse(path, f"missing key {each!r} (solver {solver_name}: its {what} per run)")
    return s


def not_study_velocity(study, vs, name):
    """Why the first of vs that is none of the study's velocities is refused (name: how to call it,
    formatted with i and v), or None."""
    for i, v in enumerate(vs or ()):
        if v not in study["velocities"]:
            return (name.format(i=i, v=v) + " m/s is not one of the study's velocities "
                    f"(allowed: {', '.join(f'{u:g}' for u in study['velocities'])})")
    return None


def run_solver(m):
    """The solver a finished run's meta.json is of (LIGGGHTS' runs name its version)."""
    return "liggghts" if (m.get("provenance") or {}).get("liggghts") else "yade"


def paths(study, base, cfg, beds_root):
    nx, ny = study["tiles"]
    # the base bed from the cache the studies share (config.bed_dir), its tiles beside it
    return {"config": os.path.join(base, "config.json"), "base_bed": bed_dir(study["profile"], cfg, beds_root),
            "bed": os.path.join(beds_root, bed_key(cfg), f"tiled_{nx}x{ny}", "bed.txt"), "runs": os.path.join(base, "runs")}


def prepare(study, base, beds_root):
    try:
        cfg = resolve(study["profile"], overrides=study.get("overrides") or {})
    except ConfigError as e:
        sys.exit(f"error: paperbox study: {e}")
    p = paths(study, base, cfg, beds_root)
    os.makedirs(base, exist_ok=True)
    write_if_changed(p["config"], json.dumps(cfg, indent=1, sort_keys=True))
    return cfg, p


def kept_beds(kept):
    """The kept beds beside a kept study (reference/<name>/ -> reference/beds/)."""
    return os.path.join(os.path.dirname(os.path.abspath(kept)), "beds")


def seed_from_kept(study, cfg, p, kept):
    """What the repository keeps is not recomputed on a new machine: the kept base bed of this
    config's bed key (kept_beds), and each kept run of this study (kept: its kept folder) whose config
    and law are this study's, are copied in (meta.json last: it marks a run done). A kept run of
    another config is left alone and said."""
    if not os.path.isfile(os.path.join(p["base_bed"], "bed.txt")):
        src = copy_kept_bed(cfg, p["base_bed"], kept_beds(kept))
        if src:
            print(f"[paperbox] base bed {bed_key(cfg)} from {os.path.relpath(src, ROOT)} (kept, not rebuilt)")
    runs = os.path.join(kept, "runs")
    for sx, v in points(study):
        d, k = run_dir(p, v, sx), os.path.join(runs, os.path.basename(run_dir(p, v, sx)))
        if os.path.isfile(os.path.join(d, "meta.json")) or not os.path.isfile(os.path.join(k, "meta.json")):
            continue
        with open(os.path.join(k, "meta.json")) as fh:
            m = json.load(fh)
        why = differs(m, cfg, law=study["law"]) or (None if run_solver(m) == study["solver"] else f"another solver ({run_solver(m)})")
        if why:
            print(f"[paperbox] kept run {os.path.relpath(k, ROOT)} is of {why}: rerun")
            continue
        folder.copy_run(k, d, RUN_FILES[study["solver"]])
        print(f"[paperbox] run {os.path.basename(d)} from {os.path.relpath(k, ROOT)} (kept, not rerun)")


def build_bed(study, p):
    """The base bed (bed.py), then its tiles: the paper's footprint at the base's equilibrium."""
    if not os.path.isfile(os.path.join(p["base_bed"], "bed.txt")):
        cmd = solver.yade("yade_scripts/bed.py", [p["config"], p["base_bed"]], study["bed_threads"])
        if run_all([("paper box base bed", cmd, p["base_bed"])], 1, "paperbox bed", done_file="bed.txt"):
            sys.exit(f"error: the paper box's base bed failed (log {p['base_bed']}.log)")
    summ = json.load(open(os.path.join(p["base_bed"], "bed_summary.json")))
    if summ.get("problems"):
        sys.exit(f"error: the paper box's base bed has problems: {summ['problems']}")
    if not os.path.isfile(p["bed"]):
        bedfile.tile_file(os.path.join(p["base_bed"], "bed.txt"), p["bed"], *study["tiles"])
    return summ


def points(study):
    """(shift, velocity) of every run, realisation-major (a stopped study has every velocity once):
    the first shift at every velocity, the later ones at realisations.velocities when it is given."""
    shifts = study["realisations"]["shifts_x_dp"]
    later = study["realisations"].get("velocities") or study["velocities"]
    return [(sx, v) for i, sx in enumerate(shifts) for v in study["velocities"] if i == 0 or v in later]


def run_dir(p, v, sx):
    return os.path.join(p["runs"], f"v{v:g}_x{sx:g}")


def tasks(study, cfg, p, stl, only=None):
    """The runs' commands, in points' order; with `only` those at these velocities."""
    out = []
    for sx, v in points(study):
        if only and v not in only:
            continue
        d = run_dir(p, v, sx)
        if study["solver"] == "yade":    # the facet intruder as the YADE runs have it (the validation's command)
            cmd = solver.yade("yade_scripts/drag.py", [p["config"], p["bed"], stl, repr(float(v)), d, "--contact", "single",
                                                       "--law", study["law"], "--shift-dp", repr(float(sx))], study["threads"])
        else:
            # restart files every restart_every_D of travel: a run cut off part-way resumes
            every = int(math.ceil(study.get("restart_every_D", 0.0) * cfg["derived"]["D"] / (v * cfg["derived"]["dt"])))
            cmd = solver.liggghts_run([p["config"], p["bed"], stl, repr(float(v)), d, "--law", study["law"],
                                       "--shift-dp", repr(float(sx)), "--ranks", study["ranks"],
                                       "--restart-every", every])
        out.append((f"paperbox v={v:g} shift {sx:g} d_p", cmd, d))
    return out


def collect(study, p):
    rows = []
    for sx, v in points(study):
        done = read_run(run_dir(p, v, sx))
        if done is None:
            continue
        m, h = done
        rel, t = window_trend(h.x, h.F_d, h.steps, m["window"])
        steps = m["steps_driven"] + m["config"]["drag"]["settle_steps"]
        rows.append({"shape": study.get("shape", "sphere"), "velocity": float(v), "shift_x_dp": float(sx),
                     "F_d": m["F_d_mean"], "F_d_block_se": m["F_d_stderr"],
                     "trend_rel": rel, "trend_t": t, "steady": is_steady(rel, t), "law": m["law"],
                     "particles": m["particles"], "removed": m["removed"], "dt": m["dt"], "steps": steps,
                     "ranks": m.get("ranks", 1), "threads": m["provenance"].get("threads", 1), "wall_time_s": m["wall_time_s"],
                     "us_per_particle_step": m["us_per_particle_step"], "solver": run_solver(m),
                     "liggghts": m["provenance"].get("liggghts", ""), "yade": m["provenance"].get("yade", ""),
                     "git_commit": m["provenance"]["git_commit"],
                     "run": os.path.relpath(run_dir(p, v, sx), p["runs"]), **box_means(m)})
    return pd.DataFrame(rows)


def summarise(df):
    """Per velocity: the mean over realisations and its SE; with one realisation its block SE,
    marked, as one run's SE understates the realisation spread (docs/record/convergence.md)."""
    out = []
    for v, g in df.groupby("velocity", sort=True):
        mean, se, _, many = over_realisations(g.F_d, g.F_d_block_se)
        kind = "realisations" if many else "one run's block SE (understates the spread)"
        out.append({"velocity": v, "n": len(g), "F_d": mean, "F_d_se": se, "se_kind": kind,
                    "not_steady": int((~g.steady).sum()), "particles": int(g.particles.iloc[0]),
                    "wall_time_s": float(g.wall_time_s.mean()), "us_per_particle_step": float(g.us_per_particle_step.mean())})
    return pd.DataFrame(out)


def plot(path, study, p, df):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    vs = sorted(df.velocity.unique())
    fig, axes = plt.subplots(2, len(vs), figsize=(5 * len(vs), 6.6), squeeze=False, sharex="col")
    for ax, box, v in zip(axes[0], axes[1], vs):
        for _, r in df[df.velocity == v].iterrows():
            m, h = read_run(os.path.join(p["runs"], r.run))
            D = m["config"]["intruder"]["diameter_dp"] * m["config"]["bed"]["d_p"]
            ax.plot(h.x / D, h.F_d, lw=0.8, label=f"shift {r.shift_x_dp:g} d_p: {r.F_d:.3g} N")
            w0, w1 = m["window"]
            # the box: the bed's push on each fixed layer over the 1 kPa load it was built at
            if "F_top" in h and h.F_top.notna().any():
                load = confining_load(m)
                box.plot(h.x / D, h.F_top / load, lw=0.8, label=f"top, shift {r.shift_x_dp:g}")
                box.plot(h.x / D, h.F_bottom / load, lw=0.8, ls="--", label=f"bottom, shift {r.shift_x_dp:g}")
        for a in (ax, box):
            a.axvspan(w0 / D, w1 / D, color="g", alpha=0.12, label="window" if a is ax else None)
        box.axhline(1.0, color="k", lw=0.5)
        box.set_xlabel("x / D")
        box.set_ylabel("layer force / (p Lx Ly)")
        box.legend(fontsize=7)
        ax.set_ylabel("F_d (N)")
        ax.set_title(f"paper box, {study.get('shape', 'sphere')}, v = {v:g} m/s")
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def report(study, study_path, cfg, summ_bed, df, s, mach):
    Lx, Ly = cfg["derived"]["cell"][0] * study["tiles"][0], cfg["derived"]["cell"][1] * study["tiles"][1]
    d_p = cfg["bed"]["d_p"]
    who = "LIGGGHTS" if study["solver"] == "liggghts" else "YADE (single contact)"
    lines = [f"# Reference study `{study['name']}`: {study.get('shape', 'sphere')}, {who}, "
             f"profile `{study['profile']}` with the study's overrides", "",
             f"Study: `{os.path.relpath(study_path, ROOT)}`. Machine: {mach}. Law `{study['law']}` "
             f"(E = {cfg['material']['young']:g} Pa, e = {cfg['material']['restitution']:g}, "
             f"mu_s = {cfg['material']['friction']:g}, mu_r = {cfg['material']['rolling_friction']:g}), "
             f"dt = {cfg['derived']['dt']:g} s, mesh {cfg['intruder']['mesh_dp']:g} d_p, travel "
             f"{cfg['drag']['travel_D']:g} D, window {cfg['drag']['window_D'][0]:g}-{cfg['drag']['window_D'][1]:g} D.", "",
             f"Bed: a base of {cfg['bed']['size_dp'][0]:g} x {cfg['bed']['size_dp'][1]:g} x {cfg['bed']['size_dp'][2]:g} d_p "
             f"({summ_bed['particles']} spheres, phi_interior {summ_bed['phi_interior']:.4f}, sigma_zz "
             f"{summ_bed['sigma_zz_plate']:.4g} Pa, max overlap {summ_bed['max_overlap_dp']:.2g} d_p, "
             f"height {summ_bed['height_dp']:.2f} d_p) tiled {study['tiles'][0]} x {study['tiles'][1]}: "
             f"{Lx / d_p:g} x {Ly / d_p:g} d_p footprint.", "",
             "Per velocity: the mean over realisations (the bed shifted in x) and its SE. A run is `not steady` "
             f"when its F_d changes by more than {CLIMB:.0%} over the window at more than {CLIMB_T:g} SE of the trend.", "",
             "| v (m/s) | n | F_d (N) | SE (N) | SE from | not steady | spheres | wall per run (s) | µs / particle-step (wall, all "
             "ranks or threads) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, r in s.iterrows():
        lines.append(f"| {r.velocity:g} | {r.n} | {r.F_d:.4g} | {r.F_d_se:.2g} | {r.se_kind} | {r.not_steady} | "
                     f"{r.particles} | {r.wall_time_s:.0f} | {r.us_per_particle_step:.3g} |")
    lines += ["", "Runs (the box: the window means of the z force the bed exerts on the top and the bottom fixed layer, "
              "over the load p Lx Ly the bed was built at; blank for runs recorded before the box was):", "",
              "| v (m/s) | shift (d_p) | F_d (N) | block SE (N) | trend over window | steady | ranks / threads | wall (s) | F_top / pA "
              "| F_bottom / pA |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in df.iterrows():
        box = " | ".join("" if math.isnan(x) else f"{x:.3g}" for x in (r.F_top_over_pA, r.F_bottom_over_pA))
        lines.append(f"| {r.velocity:g} | {r.shift_x_dp:g} | {r.F_d:.4g} | {r.F_d_block_se:.2g} | {r.trend_rel:+.1%} "
                     f"(t = {r.trend_t:.1f}) | {'yes' if r.steady else 'no'} | {r.ranks if r.solver == 'liggghts' else r.threads} | "
                     f"{r.wall_time_s:.0f} | {box} |")
    lines += ["", "Figure: paperbox.png (F_d against displacement, window shaded; below, the layers' forces over p Lx Ly)."]
    return "\n".join(lines) + "\n"


def keep(study, study_path, cfg, p, base, dest):
    """Copy the comparable results, with their provenance, into dest (reference/<name>/, tracked) by
    the kept-result protocol (kept/folder.py), the base bed beside it (kept_beds); False (said) when
    dest holds runs this study has not finished."""
    runs = list(pd.read_csv(os.path.join(base, "runs.csv")).run)
    gone = sorted(set(os.listdir(os.path.join(dest, "runs"))) - set(runs)) if os.path.isdir(os.path.join(dest, "runs")) else []
    if gone:
        # a kept run this study did not redo (another config not rerun yet, a velocity dropped):
        # rewriting the folder would lose it
        print(f"[paperbox] not kept: {os.path.relpath(dest, ROOT)} holds runs this study has not finished "
              f"({', '.join(gone)}); run them (or remove them from the kept folder) and keep again")
        return False
    # the base bed itself, once for every kept study on it (reference/beds/<bed key>/): the paper box
    # reruns without its build (copy it to results/beds/<key>/)
    key = bed_key(cfg)
    beds = os.path.join(kept_beds(dest), key)
    if not os.path.isfile(os.path.join(beds, "bed.txt")):
        folder.copy_run(p["base_bed"], beds, ("bed_summary.json", "bed.txt"), last="bed.txt")
    with folder.rewritten(dest) as tmp:
        for f in ("summary.csv", "runs.csv", "report.md", "paperbox.png"):
            shutil.copy(os.path.join(base, f), os.path.join(tmp, f))
        shutil.copy(os.path.join(p["base_bed"], "bed_summary.json"), os.path.join(tmp, "bed_summary.json"))
        with open(os.path.join(tmp, "bed_key"), "w") as fh:
            fh.write(key + "\n")
        shutil.copy(study_path, os.path.join(tmp, "study.yaml"))
        for run in runs:
            folder.copy_run(os.path.join(p["runs"], run), os.path.join(tmp, "runs", run), RUN_FILES[study["solver"]])
    print(f"[paperbox] kept in {os.path.relpath(dest, ROOT)}")
    return True


def load_kept(name="paper_sphere", kept=KEPT):
    """The kept paper-box study's summary (velocity, n, F_d, F_d_se, ...), or None if none is kept."""
    path = os.path.join(kept, name, "summary.csv")
    return pd.read_csv(path) if os.path.isfile(path) else None


NAME, FLAGS = "paperbox", ("study", "report-only", "keep", "out")


def arguments(ap):
    ap.add_argument("--kept", metavar="DIR", help="the kept study (default reference/<name>/): its runs, and the kept bed beside it "
                                                  "(reference/beds/), copied in before running; --keep without a folder writes it")
    ap.add_argument("--velocities", type=float, nargs="+", metavar="V",
                    help="run only the study's points at these velocities this time (the report and --keep "
                         "still cover every finished run of the study)")


def outputs(study, a, cfg, p, base, kept, failed=0):
    """The report of the finished runs (runs.csv, summary.csv, report.md, paperbox.png) and how to keep it."""
    summ_bed = json.load(open(os.path.join(p["base_bed"], "bed_summary.json")))
    df = collect(study, p)
    if df.empty:
        sys.exit("error: no finished paper-box runs yet: nothing to report (run without --report-only)")
    s = summarise(df)
    mach = machine()

    def keep_or_exit(dest):
        if not keep(study, a.study, cfg, p, base, dest):
            sys.exit("error: --keep kept nothing (above: why)")
    return skeleton.Outputs(base, tables={"runs.csv": df, "summary.csv": s},
                            figures={"paperbox.png": lambda path: plot(path, study, p, df)},
                            reports={"report.md": report(study, a.study, cfg, summ_bed, df, s, f"{mach['cpu']}, {mach['cores']} cores")},
                            echo=True, failed=failed, keep=keep_or_exit, kept=kept)


def run(a):
    study = load_study(a.study)
    bad = not_study_velocity(study, a.velocities, "--velocities {v:g}")
    if bad:
        sys.exit("error: " + bad)
    base = a.out or os.path.join(results_root(), study["profile"], "paperbox", study["name"])
    beds_root = os.path.join(a.out, "beds") if a.out else os.path.join(results_root(), "beds")
    cfg, p = prepare(study, base, beds_root)
    kept = a.kept or os.path.join(KEPT, study["name"])
    failed = 0
    if not a.report_only:
        seed_from_kept(study, cfg, p, kept)
        build_bed(study, p)
        stl = mesh_stl(cfg, base, cfg["intruder"]["mesh_dp"], study["shape"])
        for task in tasks(study, cfg, p, stl, a.velocities):     # one run at a time: each has every core
            ran = not os.path.isfile(os.path.join(task[2], "meta.json"))
            bad = run_all([task], 1, "paperbox")
            failed += bad
            if a.keep is not None and ran and not bad:
                # kept as it finishes: a study of hours stopped part-way, or moved to another
                # machine, loses at most the run in progress (its restart files are results/'s)
                now = outputs(study, a, cfg, p, base, kept)
                skeleton.write(now)
                keep(study, a.study, cfg, p, base, skeleton.keep_folder(a, kept))
    elif not os.path.isfile(os.path.join(p["base_bed"], "bed_summary.json")):
        sys.exit("error: no paper-box bed yet: nothing to report (run without --report-only)")
    return outputs(study, a, cfg, p, base, kept, failed)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
