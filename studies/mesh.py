"""The mesh knob: the intruder meshed at several edge lengths, on the profile's bed.

    python -m studies.mesh --profile <p> [--study configs/studies/mesh.yaml] [--out DIR] [--jobs N]

For each shape, mesh edge, velocity and realisation of the study file one YADE run (single-surface
contact, one thread) of the profile with intruder.mesh_dp and the study's row interval (and its
travel_D and window_D when it gives them: the config validates them as a profile's). Each run
is read three ways: the loading ramp (rows up to 0.1 D), the early window 0.1-0.2 D (in the ramp,
before two starts 4 um apart part: reproducible, so a mesh effect there is not chaos) and the
profile's own window; each is compared with the finest mesh of the same shape, velocity and
realisation (paired), and the shape effect (each rough shape minus the sphere) is given per mesh.
The stability side (the hard case "the roughest shape at the finest mesh"): the largest
intruder-sphere overlap, spheres missed by the search, and the largest row-to-row jump of F_d.

Outputs under results/<p>/mesh/ (resumable: a run is done when its meta.json exists): mesh.csv
(one row per run), summary.csv (per shape, mesh and velocity, with the paired change against the
finest mesh), report.md, mesh.png.
"""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd

from analysis import solver
from analysis.config import POS, ConfigError, bed_key, resolve, results_root
from analysis.plotting import save_figure, shape_style
from dragcore.files import write_if_changed
from dragcore.names import parse_shape_name
from dragcore.steady import loading_mean, mean_se, steady_mean
from studies import skeleton, studyfile
from studies.machine import machine
from studies.pool import ROOT, read_run, run_all

STUDY = os.path.join(ROOT, "configs", "studies", "mesh.yaml")
EARLY_D = (0.1, 0.2)


SCHEMA = {"meshes_dp": ("floats", 0.01, 1.0, "intruder mesh edges, in d_p"), "velocities": studyfile.VELOCITIES,
          "shifts_x_dp": studyfile.SHIFTS, "travel_D": ("float", EARLY_D[1], 100.0, "travel in D, to the early window's end at least"),
          "window_D": ("floats2", 0.0, 100.0, "steady window [start, end] in D"),
          "record_interval_D": ("float", POS, 1.0, "force.csv interval in D")}


def load_study(path, cfg):
    """The study, each value checked; a bad one exits naming it and the allowed range."""
    s = studyfile.load(path, SCHEMA, required=("shapes", "meshes_dp", "velocities", "shifts_x_dp"), free=("shapes",))
    for name in s["shapes"]:
        try:
            parse_shape_name(name)
        except Exception:
            studyfile.refuse(path, f"shape {name!r} (allowed: 'sphere' or df<D_f>_rr<R_r>_s<seed>, e.g. df2.6_rr0.2_s1)")
    Lx = cfg["bed"]["size_dp"][0]
    for i, sx in enumerate(s["shifts_x_dp"]):
        if sx >= Lx:
            studyfile.refuse(path, f"shifts_x_dp[{i}] = {sx!r} d_p (allowed: 0 <= shift < the bed's Lx = {Lx:g} d_p)")
    if "travel_D" not in s:     # the profile's travel, when the study keeps it, must reach the early window too
        studyfile.check(path, "drag.travel_D of the profile", cfg["drag"]["travel_D"], SCHEMA["travel_D"])
    s["meshes_dp"] = sorted(float(m) for m in s["meshes_dp"])[::-1]     # coarse to fine
    return s


def mesh_tag(m):
    return f"m{m:g}"


def prepare(profile, study, base):
    """Per mesh: (mesh, cfg, cfg path, shapes dir); the shapes are generated when missing."""
    out = []
    for m in study["meshes_dp"]:
        over = {"intruder.mesh_dp": m, "drag.threads": 1}
        for key in ("record_interval_D", "travel_D", "window_D"):     # optional: the profile's otherwise
            if study.get(key) is not None:
                over["drag." + key] = study[key]
        try:
            cfg = resolve(profile, overrides=over)
        except ConfigError as e:
            sys.exit(f"error: mesh {m:g} d_p: {e}")
        cfgp = os.path.join(base, "configs", mesh_tag(m) + ".json")
        os.makedirs(os.path.dirname(cfgp), exist_ok=True)
        write_if_changed(cfgp, json.dumps(cfg, indent=1, sort_keys=True))
        shapes = os.path.join(base, "shapes", mesh_tag(m))
        for name in study["shapes"]:
            if not os.path.isfile(os.path.join(shapes, name + ".stl")):      # shapegen writes the STL last, atomically
                print(f"[mesh] shape {name} at {m:g} d_p", flush=True)
                subprocess.run([sys.executable, "-m", "shapegen", "--config", cfgp, "--name", name, "--out", shapes],
                               cwd=ROOT, check=True)
        out.append((m, cfg, cfgp, shapes))
    return out


def run_dir(base, shape, m, v, sx):
    return os.path.join(base, "runs", shape, mesh_tag(m), f"v{v:g}_x{sx:g}")


def tasks(prepared, study, base, bed):
    out = []
    for sx in study["shifts_x_dp"]:          # realisation-major: a study stopped early has every point once
        for v in study["velocities"]:
            for m, cfg, cfgp, shapes in prepared:
                for name in study["shapes"]:
                    cmd = solver.yade("yade_scripts/drag.py", [cfgp, bed, os.path.join(shapes, name + ".stl"), repr(v),
                                                               run_dir(base, name, m, v, sx), "--shift-dp", repr(sx)], 1)
                    out.append((f"{name} {m:g} d_p v={v:g} x{sx:g}", cmd, run_dir(base, name, m, v, sx)))
    return out


def max_jump(F):
    """The largest row-to-row change of F_d, and it over the median change (a spike stands out)."""
    d = np.abs(np.diff(np.asarray(F, float)))
    if not len(d):
        return float("nan"), float("nan")
    med = float(np.median(d))
    return float(d.max()), float(d.max() / med) if med > 0 else float("inf")


def collect(prepared, study, base):
    rows = []
    for m, cfg, cfgp, shapes in prepared:
        D, d_p = cfg["derived"]["D"], cfg["bed"]["d_p"]
        for name in study["shapes"]:
            side = json.load(open(os.path.join(shapes, name + ".json")))
            for v in study["velocities"]:
                for sx in study["shifts_x_dp"]:
                    r = read_run(run_dir(base, name, m, v, sx))
                    if r is None:
                        continue
                    meta, h = r
                    ic = meta.get("intruder_contact") or {}
                    jump, jump_rel = max_jump(h.F_d)
                    rows.append({
                        "shape": name, "R_r": parse_shape_name(name)[1], "mesh_dp": m, "faces": side.get("faces"),
                        "A_p": side.get("A_p"), "v": v, "shift_x_dp": sx,
                        "F_load": loading_mean(h.x, h.F_d, D),
                        "F_early": steady_mean(h.x, h.F_d, h.steps, [EARLY_D[0] * D, EARLY_D[1] * D])[0],
                        "F_window": meta["F_d_mean"], "F_window_se": meta["F_d_stderr"],
                        "max_jump_N": jump, "max_jump_rel": jump_rel,
                        "max_overlap_dp": ic.get("max_overlap", float("nan")) / d_p, "missed": ic.get("missed"),
                        "dropped_pairs": ic.get("dropped_pairs"), "multi_patch_steps": ic.get("multi_patch_contact_steps"),
                        "wall_time_s": meta.get("wall_time_s"), "us_per_particle_step": meta.get("us_per_particle_step"),
                        "finite": bool(np.isfinite(h[["F_d", "Fx", "Fy", "Fz"]].to_numpy()).all()),
                    })
    return pd.DataFrame(rows)


QUANTITIES = ("F_load", "F_early", "F_window")


def summarise(df, finest):
    """Per (shape, mesh, v): mean over realisations and SE; the paired relative change against the
    finest mesh (mean over realisations ± SE); the shape effect (minus the sphere, paired)."""
    out = []
    key = df.set_index(["shape", "mesh_dp", "v", "shift_x_dp"])
    for (shape, m, v), g in df.groupby(["shape", "mesh_dp", "v"], sort=False):
        row = {"shape": shape, "mesh_dp": m, "v": v, "n": len(g), "faces": g.faces.iloc[0],
               "max_overlap_dp": g.max_overlap_dp.max(), "missed": int(g.missed.sum()), "max_jump_rel": g.max_jump_rel.max(),
               "multi_patch_steps": g.multi_patch_steps.mean(), "us_per_particle_step": g.us_per_particle_step.mean()}
        for q in QUANTITIES:
            row[q], row[q + "_se"] = mean_se(g[q])
            rel = []
            for sx, val in zip(g.shift_x_dp, g[q]):
                if (shape, finest, v, sx) in key.index:
                    rel.append(val / key.loc[(shape, finest, v, sx), q] - 1)
            row[q + "_vs_finest"], row[q + "_vs_finest_se"] = mean_se(rel)
            if shape != "sphere":
                eff = [val - key.loc[("sphere", m, v, sx), q] for sx, val in zip(g.shift_x_dp, g[q])
                       if ("sphere", m, v, sx) in key.index]
                row[q + "_minus_sphere"], row[q + "_minus_sphere_se"] = mean_se(eff)
        out.append(row)
    return pd.DataFrame(out)


def pm(x, se, fmt="{:.3g}"):
    if x is None or not np.isfinite(x):
        return "–"
    return fmt.format(x) + ("" if se is None or not np.isfinite(se) else " ± " + fmt.format(se))


def report(s, df, profile, study_path, finest, mach):
    L = [f"# Mesh study - profile `{profile}`", "",
         f"Study: `{os.path.relpath(study_path, ROOT)}`. Machine: {mach}. Single-surface contact, one thread per run, "
         f"{df.shift_x_dp.nunique()} realisation(s) (bed shifts {', '.join(f'{x:g}' for x in sorted(df.shift_x_dp.unique()))} d_p). "
         f"Changes are paired against the finest mesh ({finest:g} d_p) on the same realisation; ± is the SE over realisations.", "",
         "| shape | mesh (d_p) | faces | v (m/s) | n | loading 0-0.1 D (N) | vs finest | early 0.1-0.2 D (N) | vs finest | window (N) | "
         "vs finest | "
         "max overlap (d_p) | missed | largest row jump / median | µs / particle-step |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in s.itertuples():
        L.append(f"| {r.shape} | {r.mesh_dp:g} | {r.faces} | {r.v:g} | {r.n} | {pm(r.F_load, r.F_load_se)} | "
                 f"{pm(100 * r.F_load_vs_finest, 100 * r.F_load_vs_finest_se, '{:+.1f}')} % | {pm(r.F_early, r.F_early_se)} | "
                 f"{pm(100 * r.F_early_vs_finest, 100 * r.F_early_vs_finest_se, '{:+.1f}')} % | {pm(r.F_window, r.F_window_se)} | "
                 f"{pm(100 * r.F_window_vs_finest, 100 * r.F_window_vs_finest_se, '{:+.1f}')} % | {r.max_overlap_dp:.4f} | {r.missed} | "
                 f"{r.max_jump_rel:.2g} | {r.us_per_particle_step:.3g} |")
    rough = s[s["shape"] != "sphere"]
    if len(rough) and "F_early_minus_sphere" in s and (s["shape"] == "sphere").any():
        L += ["", "Shape effect (rough shape minus the sphere, paired on the realisation):", "",
              "| shape | mesh (d_p) | v (m/s) | loading (N) | early (N) | window (N) |", "|---|---|---|---|---|---|"]
        for r in rough.itertuples():
            L.append(f"| {r.shape} | {r.mesh_dp:g} | {r.v:g} | {pm(r.F_load_minus_sphere, r.F_load_minus_sphere_se)} | "
                     f"{pm(r.F_early_minus_sphere, r.F_early_minus_sphere_se)} | "
                     f"{pm(r.F_window_minus_sphere, r.F_window_minus_sphere_se)} |")
    bad = df[(~df.finite) | (df.missed > 0) | (df.dropped_pairs > 0)]
    L += ["", f"Stability: {len(df)} runs, {len(bad)} with a non-finite force, a missed sphere or a dropped pair"
          + (": " + ", ".join(f"{r.shape} {r.mesh_dp:g} v={r.v:g}" for r in bad.itertuples()) if len(bad) else "") + "."]
    return "\n".join(L) + "\n"


def plot(path, s):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    vs = sorted(s.v.unique())
    fig, axes = plt.subplots(len(vs), 3, figsize=(11, 3.2 * len(vs)), squeeze=False)
    for i, v in enumerate(vs):
        for j, (q, title) in enumerate(zip(QUANTITIES, ("loading 0-0.1 D", "early 0.1-0.2 D", "profile's window"))):
            ax = axes[i, j]
            names = list(dict.fromkeys(s["shape"]))
            for shape, g in s[s.v == v].groupby("shape", sort=False):
                g = g.sort_values("mesh_dp")
                ax.errorbar(g.mesh_dp, g[q], yerr=g[q + "_se"].fillna(0), capsize=3, **shape_style(shape, names))
            ax.set_xscale("log"); ax.set_xlabel("mesh edge (d_p)"); ax.set_ylabel("F_d (N)")
            ax.set_title(f"{title}, v = {v:g} m/s", fontsize=9)
            ax.axvline(0.1, color="0.7", lw=0.8, ls=":")
            if i == 0 and j == 0:
                ax.legend(fontsize=7)
    fig.suptitle("Mesh study: F_d against the intruder's mesh edge (dotted: Table 1's 0.1 d_p)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


NAME, FLAGS, JOBS = "mesh", ("profile", "study", "out", "jobs"), os.cpu_count() or 1


def run(a):
    base_cfg = skeleton.profile(a.profile)
    study = load_study(a.study, base_cfg)
    base = a.out or os.path.join(results_root(), a.profile, "mesh")
    bed = skeleton.need(os.path.join(results_root(), a.profile, "bed", "bed.txt"), f"make bed PROFILE={a.profile}")
    prepared = prepare(a.profile, study, base)
    assert all(bed_key(cfg) == bed_key(base_cfg) for _, cfg, _, _ in prepared)   # the mesh is not a bed key
    failed = run_all(tasks(prepared, study, base, bed), a.jobs, "mesh")
    df = collect(prepared, study, base)
    if df.empty:
        sys.exit("error: no finished mesh run")
    finest = min(study["meshes_dp"])
    s = summarise(df, finest)
    mach = machine()
    return skeleton.Outputs(base, tables={"mesh.csv": df, "summary.csv": s}, figures={"mesh.png": lambda p: plot(p, s)},
                            reports={"report.md": report(s, df, a.profile, a.study, finest, f"{mach['cpu']}, {mach['cores']} cores")},
                            failed=failed, message=f"{len(df)} runs; report {os.path.relpath(os.path.join(base, 'report.md'), ROOT)}")


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
