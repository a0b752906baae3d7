"""The project's performance table: what one step costs, case by case, on the profile's bed and a
tiled bed several times larger, at 1 and 2 threads, median of repeats.

    python -m studies.benchmark --profile P [--repeats 3] [--steps N] [--tiles NX NY] [--tiny]

Cases (sphere intruder, v = 1 m/s, `drag.py --bench-steps`: settle, then N driven steps with
YADE's timing on; no result files):
  bed            the bed alone (same law, no intruder): YADE's kernel on this scene
  bed_vd<x>      the bed alone at other collider Verlet distances (drag.verlet_dist_dp = x)
  sphere         the intruder as one YADE sphere body
  single_m<h>    the single-surface contact on a sphere meshed at h d_p (0.2 / 0.1 / 0.05)
  single_m0.1_numpy  the same at 0.1 d_p with the contact's numpy step instead of the compiled one
  facets         raw YADE facets at the profile's mesh (the over-counting control)
  liggghts       LIGGGHTS 3.8.0, same bed, the cross-check's matched law, one process
                 (its own "Loop time" lines over settle + drive: reading the bed excluded)
  single_matched the YADE run of that law and length, for the ratio
Writes results/<p>/benchmark/: benchmark.csv (every repeat), table.csv and table.md (medians,
overhead against the bed alone), engines.csv (YADE's per-engine breakdown), profile_*.txt (a
Python profile of the intruder step), benchmark.png, machine.json. Speed is measured here,
never asserted in a test; `--tiny` (CI) runs one repeat of a few cases to keep it working.

`--verlet` (the neighbour distances against the speed), `--kernels` (the single contact's compiled
step against its numpy reference, 0.1/1/5 m/s) and `--interactions PROFILE[=BED] ...` (the
InteractionLoop's time against the bound and the real interactions, bed by bed: why a step costs
more on one bed or at one speed than another) write their own folders instead of the table.
"""
import json
import os
import subprocess
import sys

import pandas as pd

from analysis import solver
from analysis.config import resolve, results_root
from analysis.plotting import save_figure
from dragcore import bedfile
from dragcore.files import write_if_changed, write_text_atomic
from studies import skeleton
from studies.inputs import mesh_stl
from studies.machine import machine
from studies.pool import ROOT

VELOCITY = 1.0
MESHES = (0.2, 0.1, 0.05)
VERLET = (0.025, 0.1, 0.2375)   # besides the profile's own drag.verlet_dist_dp
# --verlet: the collider's Verlet distance and the contact's skin (d_p, set together) at each speed
VERLET_VELOCITIES = (0.1, 1.0, 5.0)
VERLET_DISTANCES = (0.0125, 0.025, 0.05, 0.1, 0.2)
# --interactions: where the InteractionLoop's time goes, bed by bed: the bed alone at 1 m/s and the
# sphere body at these speeds, one thread
INTERACTION_VELOCITIES = (0.1, 1.0, 5.0)


def sphere_stl(d, mesh_dp, cfg):
    """A sphere intruder meshed at h d_p, cached under d/shapes/ (inbed's helper)."""
    return mesh_stl(cfg, d, mesh_dp)


def tiled_bed(d, bed, nx, ny):
    path = os.path.join(d, f"bed_x{nx}x{ny}", "bed.txt")
    return path if os.path.isfile(path) else bedfile.tile_file(bed, path, nx, ny)


def write_cfg(d, name, cfg):
    path = os.path.join(d, "configs", name + ".json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_if_changed(path, json.dumps(cfg, indent=1, sort_keys=True))
    return path


def plan(profile, d, steps, tiles, tiny, verlet=False, kernels=False):
    """[(case, bed label, threads, command, out_dir, result file)] for one repeat."""
    cfg = resolve(profile)
    bed = os.path.join(results_root(), profile, "bed", "bed.txt")
    beds = {"default": bed} if tiny or verlet or kernels else {"default": bed, f"x{tiles[0]}x{tiles[1]}": tiled_bed(d, bed, *tiles)}
    base = write_cfg(d, "base", cfg)
    settle = "50" if tiny else "100"   # the cavity's first relaxation; the cost is measured after it
    cases = []

    def yade_case(case, bedl, threads, cfgp, stl, contact, profile_step=False, pair=False, v=VELOCITY):
        out = os.path.join(d, "runs", bedl, f"{case}_t{threads}")
        cmd = solver.yade("yade_scripts/drag.py", [cfgp, beds[bedl], stl, v, out, "--contact", contact,
                                                   "--bench-steps", steps[bedl], "--settle-steps", settle], threads)
        if profile_step:
            cmd.append("--bench-profile")
        if pair:   # two such processes at once (as `make -j2 runs` does): the throughput of the cores
            cmd = ("pair", cmd)
        cases.append((case, bedl, threads, cmd, out, "bench.json"))

    prof_mesh = cfg["intruder"]["mesh_dp"]
    if kernels:
        # the single contact's step compiled against numpy, at the profile's mesh, one thread
        for v in VERLET_VELOCITIES:
            for k in ("c", "numpy"):
                yade_case(f"single_v{v:g}_{k}", "default", 1, base, sphere_stl(d, prof_mesh, cfg), "single", v=v)
                cases[-1][3].extend(["--contact-kernel", k])
        return cfg, cases
    if verlet:
        # the neighbour distances against the speed: the collider's Verlet distance and the single
        # contact's skin together (both cost only, not physics), single contact at the profile's mesh
        for v in VERLET_VELOCITIES:
            for x in VERLET_DISTANCES:
                c = write_cfg(d, f"dist{x:g}", resolve(profile, overrides={"drag.verlet_dist_dp": x, "drag.skin_dp": x}))
                yade_case(f"single_v{v:g}_d{x:g}", "default", 1, c, sphere_stl(d, prof_mesh, cfg), "single", v=v)
        return cfg, cases
    meshes = (prof_mesh,) if tiny else MESHES
    for bedl in beds:
        big = bedl != "default"
        for threads in ((1,) if tiny else (1, 2)):
            yade_case("bed", bedl, threads, base, sphere_stl(d, prof_mesh, cfg), "none")
            yade_case("sphere", bedl, threads, base, sphere_stl(d, prof_mesh, cfg), "sphere")
            # every mesh at 1 thread on the profile's bed; the paper's 0.1 d_p everywhere
            for h in (meshes if threads == 1 and not big else (0.1,) if not tiny else meshes):
                yade_case(f"single_m{h:g}", bedl, threads, base, sphere_stl(d, h, cfg), "single")
            if not big and not tiny and threads == 1:
                # the single contact's numpy step, the compiled one's reference (the same numbers)
                yade_case("single_m0.1_numpy", bedl, threads, base, sphere_stl(d, 0.1, cfg), "single")
                cases[-1][3].extend(["--contact-kernel", "numpy"])
                yade_case("facets", bedl, threads, base, sphere_stl(d, prof_mesh, cfg), "facets")
                yade_case("bed_2procs", bedl, threads, base, sphere_stl(d, prof_mesh, cfg), "none", pair=True)
        if not big and not tiny:
            for vd in VERLET:
                if vd != cfg["drag"]["verlet_dist_dp"]:
                    c = write_cfg(d, f"vd{vd:g}", resolve(profile, overrides={"drag.verlet_dist_dp": vd}))
                    yade_case(f"bed_vd{vd:g}", bedl, 1, c, sphere_stl(d, prof_mesh, cfg), "none")
    if not tiny:
        # LIGGGHTS: a short run of the matched law (travel = the benchmark's steps), one process
        n = steps["default"]
        travel = n * VELOCITY * cfg["derived"]["dt"] / cfg["derived"]["D"]
        lc = resolve(profile, overrides={"drag.travel_D": round(travel, 4), "drag.window_D": [0.0, round(travel, 4)],
                                          "drag.record_interval_D": round(travel / 10, 5), "drag.settle_steps": int(settle),
                                          "drag.settle_damping": 0.0})
        lcp = write_cfg(d, "liggghts", lc)
        out = os.path.join(d, "runs", "default", "liggghts_t1")
        cases.append(("liggghts", "default", 1, solver.liggghts_run([lcp, bed, sphere_stl(d, prof_mesh, cfg), VELOCITY, out,
                                                                       "--law", "matched"]), out, "meta.json"))
        # the YADE run of the same law and length, for the ratio
        yade_case("single_matched", "default", 1, lcp, sphere_stl(d, prof_mesh, cfg), "single")
        cases[-1][3].extend(["--law", "matched"])
    # one Python profile of the intruder step at the paper's mesh (slower: not a timing row)
    yade_case("profile_single_m0.1" if not tiny else f"profile_single_m{prof_mesh:g}", "default", 1, base,
              sphere_stl(d, 0.1 if not tiny else prof_mesh, cfg), "single", profile_step=True)
    return cfg, cases


def plan_interactions(specs, d, steps):
    """[(case, bed label, threads, command, out_dir, result file)] of --interactions: per spec
    PROFILE or PROFILE=BEDFILE (default the profile's results/<p>/bed/bed.txt), one thread."""
    cases = []
    for spec in specs:
        prof, _, bed = spec.partition("=")
        bed = bed or os.path.join(results_root(), prof, "bed", "bed.txt")
        if not os.path.isfile(bed):
            sys.exit(f"error: --interactions {spec}: no bed file {bed} (run `make bed PROFILE={prof}` or give PROFILE=BEDFILE)")
        cfg = resolve(prof)
        cfgp = write_cfg(d, f"interactions_{prof}", cfg)
        stl = sphere_stl(d, cfg["intruder"]["mesh_dp"], cfg)
        for contact, v in [("none", 1.0)] + [("sphere", v) for v in INTERACTION_VELOCITIES]:
            case = f"{'bed' if contact == 'none' else 'sphere'}_v{v:g}"
            out = os.path.join(d, "runs", prof, case)
            cmd = solver.yade("yade_scripts/drag.py", [cfgp, bed, stl, v, out, "--contact", contact,
                                                       "--bench-steps", steps, "--settle-steps", "100"], 1)
            cases.append((case, prof, 1, cmd, out, "bench.json"))
    return cases


def write_interactions(d, rows, mach, repeats):
    """interactions.csv (every repeat), interactions.md and interactions.png: the InteractionLoop's
    time per step against the interactions it visits, the collider's bound pairs and the real
    (touching) ones apart, fitted as t = a N_pairs + b N_real over every bed and speed."""
    o = skeleton.Outputs(d, echo=True)
    import numpy as np
    t = pd.DataFrame(rows)
    t["pairs_only"] = t.interactions - t.interactions_real
    t["il_ms_per_step"] = 1e3 * t.interaction_loop_s / t.steps
    med = t.groupby(["bed", "case"], sort=False).agg(
        particles=("particles", "first"), interactions=("interactions", "median"),
        real=("interactions_real", "median"), pairs_only=("pairs_only", "median"), made_real=("made_real", "median"),
        il_ms=("il_ms_per_step", "median"), us_per_particle_step=("us_per_particle_step", "median"),
        repeats=("repeat", "count")).reset_index()
    A = np.column_stack([med.pairs_only, med.real])
    coef, *_ = np.linalg.lstsq(A, med.il_ms.to_numpy(), rcond=None)
    a_us, b_us = 1e3 * coef   # µs per bound pair, µs per real interaction, per step
    med["il_fit_ms"] = A @ coef
    med["us_per_interaction"] = 1e3 * med.il_ms / med.interactions
    r2 = 1 - ((med.il_ms - med.il_fit_ms) ** 2).sum() / ((med.il_ms - med.il_ms.mean()) ** 2).sum()
    o.tables["interactions.csv"] = t.to_csv(index=False)
    o.tables["interactions_table.csv"] = med.to_csv(index=False)
    L = ["# Where the InteractionLoop's time goes, bed by bed", "",
         f"Machine: {mach['cpu']}, {mach['cores']} cores; YADE {mach['yade']}. One thread, the first driven "
         f"steps after a 100-step settle, median of {repeats} repeat(s). `bound pairs` are interactions the "
         "collider lists whose spheres do not touch (geometry tested, nothing else); `real` ones touch "
         "(geometry, CohFrictPhys and the moment law); `formed` are the real ones that began touching during "
         "the driven steps and still touch at their end. Fit over every row: "
         f"t = {a_us:.3f} µs x bound pairs + {b_us:.3f} µs x real, R^2 = {r2:.3f}.", "",
         "| bed | case | spheres | interactions | real | bound pairs | real share | formed in the steps | InteractionLoop ms / step | "
         "fit | µs per interaction |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in med.itertuples():
        L.append(f"| {r.bed} | {r.case} | {r.particles} | {r.interactions:.0f} | {r.real:.0f} | {r.pairs_only:.0f} | "
                 f"{r.real / r.interactions:.0%} | {r.made_real:.0f} | {r.il_ms:.3g} | {r.il_fit_ms:.3g} | {r.us_per_interaction:.3f} |")
    o.reports["interactions.md"] = "\n".join(L) + "\n"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for bedl, g in med.groupby("bed", sort=False):
        axes[0].plot(g.real / g.interactions, g.us_per_interaction, "o", label=bedl)
        axes[1].plot(g.il_fit_ms, g.il_ms, "o", label=bedl)
    axes[0].set_xlabel("real share of the interactions"); axes[0].set_ylabel("µs per interaction-step")
    lim = [0, 1.05 * med.il_ms.max()]
    axes[1].plot(lim, lim, "k:", lw=1)
    axes[1].set_xlabel(f"fit: {a_us:.3f} µs x bound + {b_us:.3f} µs x real (ms)"); axes[1].set_ylabel("InteractionLoop ms per step")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.tight_layout()
    o.figures["interactions.png"] = lambda p, fig=fig: save_figure(fig, p)
    return o


def run_case(cmd, out, result):
    """One benchmark process, or ("pair", cmd): the same process twice at once (out, out + "_b")."""
    pair = isinstance(cmd, tuple)
    outs = [out, out + "_b"] if pair else [out]
    cmds = [[c if c != out else o for c in cmd[1]] for o in outs] if pair else [cmd]
    # a finished case is reused only if it ran this very command (other steps or config: rerun)
    said = [" ".join(map(str, c)) for c in cmds]
    if all(os.path.isfile(os.path.join(o, result)) and os.path.isfile(o + ".cmd") and open(o + ".cmd").read() == t
           for o, t in zip(outs, said)):
        return True
    os.makedirs(os.path.dirname(out), exist_ok=True)
    for o in outs:
        if os.path.isfile(os.path.join(o, result)):
            os.remove(os.path.join(o, result))   # a stale result must not be read if this run fails
    logs = [open(o + ".log", "w") for o in outs]
    procs = [subprocess.Popen(c, cwd=ROOT, stdout=lg, stderr=subprocess.STDOUT) for c, lg in zip(cmds, logs)]
    codes = [p.wait() for p in procs]
    for lg in logs:
        lg.close()
    for c, o, code, t in zip(cmds, outs, codes, said):
        if code:
            print(f"[benchmark] FAILED: {' '.join(map(str, c))} (log {o}.log)", file=sys.stderr)
        else:
            write_text_atomic(o + ".cmd", t)
    return not any(codes)


def read_case(case, bedl, threads, out, result, rep):
    m = json.load(open(os.path.join(out, result)))
    if result == "meta.json":   # LIGGGHTS: its own loop times ("Loop time of T on P procs for S steps with N atoms")
        loops = [l.split() for l in open(os.path.join(out, "log.liggghts")) if l.startswith("Loop time of")]
        wall = sum(float(l[3]) for l in loops)
        steps = sum(int(l[8]) for l in loops)
        atoms = int(loops[-1][11]) if loops else m["particles"]
        return {"case": case, "bed": bedl, "threads": threads, "repeat": rep, "particles": atoms,
                "steps": steps, "wall_s": wall, "us_per_particle_step": 1e6 * wall / max(steps * atoms, 1),
                "maxrss_MiB": float("nan"), "intruder_s": float("nan"), "interaction_loop_s": float("nan"),
                "collider_s": float("nan"), "collider_runs": float("nan"), "pairs": float("nan")}
    eng = {e["engine"]: e for e in m["engines"]}
    return {"case": case, "bed": bedl, "threads": threads, "repeat": rep, "particles": m["particles"],
            "steps": m["steps"], "wall_s": m["wall_s"], "us_per_particle_step": m["us_per_particle_step"],
            "maxrss_MiB": m.get("peak_rss_MiB") or float("nan"), "intruder_s": eng["intruder"]["s"],
            "interaction_loop_s": eng["InteractionLoop"]["s"], "collider_s": eng["collider"]["s"],
            "collider_runs": eng["collider"]["count"], "pairs": m["pairs"],
            "rebuilds": m.get("rebuilds"), "interactions": m.get("interactions"),
            "interactions_real": m.get("interactions_real", float("nan")),
            "made_real": m.get("interactions_made_real", float("nan"))}


def table(rows):
    t = pd.DataFrame(rows)
    med = t.groupby(["bed", "case", "threads"], sort=False).agg(
        particles=("particles", "first"), steps=("steps", "first"), repeats=("repeat", "count"),
        us_per_particle_step=("us_per_particle_step", "median"),
        us_min=("us_per_particle_step", "min"), us_max=("us_per_particle_step", "max"),
        ms_per_step=("wall_s", "median"), intruder_ms_per_step=("intruder_s", "median"),
        maxrss_MiB=("maxrss_MiB", "median")).reset_index()
    med["ms_per_step"] = 1e3 * med["ms_per_step"] / med["steps"]
    med["intruder_ms_per_step"] = 1e3 * med["intruder_ms_per_step"] / med["steps"]
    ref = med[med.case == "bed"].set_index(["bed", "threads"])["ms_per_step"]
    med["overhead_vs_bed"] = [row.ms_per_step / ref.get((row.bed, row.threads), float("nan")) - 1
                              if row.case != "liggghts" else float("nan") for row in med.itertuples()]
    # the intruder's own engine time over the bed-alone step: the same quantity, without the
    # repeat-to-repeat noise of two whole-step medians (±20 % on this machine)
    med["intruder_share"] = [row.intruder_ms_per_step / ref.get((row.bed, row.threads), float("nan"))
                             if row.case != "liggghts" else float("nan") for row in med.itertuples()]
    return t, med


def table_md(med, mach, profile):
    lines = [f"# Benchmark, profile `{profile}`", "",
             f"Machine: {mach['cpu']}, {mach['cores']} cores, {mach['memory_GiB']} GiB; YADE {mach['yade']}, "
             f"LIGGGHTS {mach['liggghts']}. Sphere intruder at v = {VELOCITY:g} m/s, first driven steps after "
             "a short settle; medians over the repeats (min-max in brackets). `overhead` is the step time "
             "against the bed alone on the same bed and threads; `intruder share` is the intruder's own engine "
             "time (YADE's timing of its PyRunner) over the bed-alone step, the sharper number.", "",
             "| bed | case | threads | spheres | steps | µs / particle-step | ms / step | intruder ms / step | overhead | intruder "
             "share | peak RSS MiB |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in med.itertuples():
        lines.append(f"| {r.bed} | {r.case} | {r.threads} | {r.particles} | {r.steps} | {r.us_per_particle_step:.3g} "
                     f"[{r.us_min:.3g}-{r.us_max:.3g}] | {r.ms_per_step:.3g} | {r.intruder_ms_per_step:.3g} | "
                     f"{r.overhead_vs_bed:+.0%} | {r.intruder_share:.0%} | {r.maxrss_MiB:.0f} |")
    return "\n".join(lines).replace("+nan%", "–").replace("nan%", "–").replace("nan", "–") + "\n"


def plot(path, med):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, bedl in zip(axes, med.bed.unique()):
        s = med[med.bed == bedl]
        labels = s.case.unique().tolist()
        for k, th in enumerate(sorted(s.threads.unique())):
            v = s[s.threads == th].set_index("case").reindex(labels)["us_per_particle_step"]
            ax.bar([i + 0.4 * k for i in range(len(labels))], v, width=0.4, label=f"{th} thread(s)")
        ax.set_xticks([i + 0.2 for i in range(len(labels))]); ax.set_xticklabels(labels, rotation=45, ha="right")
        ax.set_ylabel("µs per particle-step"); ax.set_title(f"bed {bedl} ({int(s.particles.max())} spheres)")
        ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def write_verlet(d, t, mach, profile, own, repeats):
    """verlet.csv (every repeat), verlet_table.csv / .md (medians), verlet.png: the step's cost at each
    speed against the neighbour distance, and the collider runs and contact-list rebuilds behind it."""
    o = skeleton.Outputs(d, echo=True)
    t["v"] = [float(c.split("_v")[1].split("_d")[0]) for c in t.case]
    t["distance_dp"] = [float(c.split("_d")[-1]) for c in t.case]
    med = t.groupby(["v", "distance_dp"]).agg(
        us_per_particle_step=("us_per_particle_step", "median"), us_min=("us_per_particle_step", "min"),
        us_max=("us_per_particle_step", "max"), collider_runs=("collider_runs", "median"),
        rebuilds=("rebuilds", "median"), interactions=("interactions", "median"), pairs=("pairs", "median"),
        steps=("steps", "first"), repeats=("repeat", "count")).reset_index()
    ref = med[med.distance_dp == own].set_index("v").us_per_particle_step
    med["cost_vs_own"] = [r.us_per_particle_step / ref.get(r.v, float("nan")) - 1 for r in med.itertuples()]
    o.tables["verlet.csv"] = t.to_csv(index=False)
    o.tables["verlet_table.csv"] = med.to_csv(index=False)
    L = [f"# Neighbour distances against the speed, profile `{profile}`", "",
         f"Machine: {mach['cpu']}, {mach['cores']} cores; YADE {mach['yade']}. Sphere intruder, single contact at "
         f"the profile's mesh, one thread, {int(med.steps.iloc[0])} driven steps after a short settle, median of "
         f"{repeats} repeat(s) (min-max). The distance is the collider's Verlet distance and the contact's skin "
         f"together (d_p); the profile's own is {own:g}. Both are cost only: the lists are exact at any distance.", "",
         "| v (m/s) | distance (d_p) | µs / particle-step | against the profile's | collider runs | list rebuilds | interactions | "
         "contact pairs listed |",
         "|---|---|---|---|---|---|---|---|"]
    for r in med.itertuples():
        L.append(f"| {r.v:g} | {r.distance_dp:g} | {r.us_per_particle_step:.3g} [{r.us_min:.3g}-{r.us_max:.3g}] | "
                 f"{r.cost_vs_own:+.0%} | {r.collider_runs:.0f} | {r.rebuilds:.0f} | {r.interactions:.0f} | {r.pairs:.0f} |")
    best = med.loc[med.groupby("v").us_per_particle_step.idxmin()]
    L += ["", "Cheapest distance per speed: " + "; ".join(
        f"{r.v:g} m/s: {r.distance_dp:g} d_p ({r.cost_vs_own:+.0%} against {own:g})" for r in best.itertuples()) + ".", ""]
    o.reports["verlet.md"] = "\n".join(L)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for v, g in med.groupby("v"):
        ax.errorbar(g.distance_dp, g.us_per_particle_step, yerr=[g.us_per_particle_step - g.us_min, g.us_max - g.us_per_particle_step],
                    fmt="o-", capsize=3, label=f"{v:g} m/s")
    ax.axvline(own, color="grey", ls=":", label="profile's")
    ax.set_xscale("log"); ax.set_xlabel("Verlet distance = skin (d_p)"); ax.set_ylabel("µs per particle-step")
    ax.legend(fontsize=8); fig.tight_layout()
    o.figures["verlet.png"] = lambda p, fig=fig: save_figure(fig, p)
    return o


def write_kernels(d, t, mach, profile, repeats):
    """kernels.csv (every repeat), kernels.md: the single contact's compiled step against numpy's."""
    o = skeleton.Outputs(d, echo=True)
    t["v"] = [float(c.split("_v")[1].split("_")[0]) for c in t.case]
    t["kernel"] = [c.rsplit("_", 1)[1] for c in t.case]
    t["intruder_ms"] = 1e3 * t.intruder_s / t.steps
    med = t.groupby(["v", "kernel"]).agg(us=("us_per_particle_step", "median"), us_min=("us_per_particle_step", "min"),
                                          us_max=("us_per_particle_step", "max"), intruder_ms=("intruder_ms", "median"),
                                          steps=("steps", "first")).reset_index()
    o.tables["kernels.csv"] = t.to_csv(index=False)
    L = [f"# The single contact's step: compiled against numpy, profile `{profile}`", "",
         f"Machine: {mach['cpu']}, {mach['cores']} cores; YADE {mach['yade']}. Sphere intruder at the profile's mesh, "
         f"one thread, {int(med.steps.iloc[0])} driven steps after a short settle, median of {repeats} repeat(s) (min-max); "
         "`intruder` is YADE's timing of the intruder's PyRunner (the contact and the run's bookkeeping).", "",
         "| v (m/s) | µs / particle-step, c | numpy | change | intruder ms / step, c | numpy | change |", "|---|---|---|---|---|---|---|"]
    for v, g in med.groupby("v"):
        c, n = g.set_index("kernel").loc["c"], g.set_index("kernel").loc["numpy"]
        L.append(f"| {v:g} | {c.us:.3g} [{c.us_min:.3g}-{c.us_max:.3g}] | {n.us:.3g} [{n.us_min:.3g}-{n.us_max:.3g}] | "
                 f"{c.us / n.us - 1:+.0%} | {c.intruder_ms:.3g} | {n.intruder_ms:.3g} | {c.intruder_ms / n.intruder_ms - 1:+.0%} |")
    o.reports["kernels.md"] = "\n".join(L) + "\n"
    return o


NAME, FLAGS = "benchmark", ("profile", "out")


def arguments(ap):
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1000, help="driven steps on the profile's bed")
    ap.add_argument("--big-steps", type=int, default=300, help="driven steps on the tiled bed")
    ap.add_argument("--tiles", type=int, nargs=2, default=[2, 3], metavar=("NX", "NY"))
    ap.add_argument("--tiny", action="store_true", help="CI: one repeat of a few cases on the profile's bed")
    ap.add_argument("--verlet", action="store_true",
                    help="instead of the table: the neighbour distances (Verlet, skin) against the speed -> <out>/verlet/")
    ap.add_argument("--kernels", action="store_true",
                    help="instead of the table: the single contact's compiled step against numpy's -> <out>/kernels/")
    ap.add_argument("--interactions", nargs="+", metavar="PROFILE[=BED]",
                    help="instead of the table: the InteractionLoop's cost against bound and real interactions on "
                         "these profiles' beds -> <out>/interactions/")


def run(a):
    for k in ("repeats", "steps", "big_steps"):
        if getattr(a, k) < 1:
            sys.exit(f"error: --{k.replace('_', '-')} {getattr(a, k)} is out of range (allowed: an integer >= 1)")
    if min(a.tiles) < 1 or a.tiles[0] * a.tiles[1] < 2:
        sys.exit(f"error: --tiles {a.tiles} out of range (allowed: integers >= 1, at least 2 tiles)")
    d = a.out or os.path.join(results_root(), a.profile, "benchmark")
    if a.verlet or a.interactions or a.kernels:
        d = os.path.join(d, "verlet" if a.verlet else "interactions" if a.interactions else "kernels")
    os.makedirs(d, exist_ok=True)
    repeats = 1 if a.tiny else a.repeats
    steps = {"default": a.steps, f"x{a.tiles[0]}x{a.tiles[1]}": a.big_steps}
    if a.interactions:
        cfg, cases = None, plan_interactions(a.interactions, d, a.steps)
    else:
        cfg, cases = plan(a.profile, d, steps, a.tiles, a.tiny, a.verlet, a.kernels)
    rows, failed = [], 0
    total = len(cases) * repeats
    for rep in range(repeats):   # repeats outermost: a slow spell of the machine spreads over cases
        for k, (case, bedl, threads, cmd, out, result) in enumerate(cases):
            if (case.startswith("profile_") or case == "facets") and rep:
                continue   # the profile is not a timing row; raw facets cost ~20x a step: one repeat
            o = f"{out}_r{rep}" if not case.startswith("profile_") else out
            cmd = ("pair", [c if c != out else o for c in cmd[1]]) if isinstance(cmd, tuple) else [c if c != out else o for c in cmd]
            print(f"[benchmark] {rep * len(cases) + k + 1}/{total}: {bedl} {case} {threads} thread(s), repeat {rep + 1}",
                  flush=True)
            if not run_case(cmd, o, result):
                failed += 1
                continue
            if isinstance(cmd, tuple):   # both processes of a pair are rows (their mean is the pair's cost)
                rows += [read_case(case, bedl, threads, oo, result, rep) for oo in (o, o + "_b")]
            elif not case.startswith("profile_"):
                rows.append(read_case(case, bedl, threads, o, result, rep))
            else:
                with open(os.path.join(o, "bench_profile.txt")) as fh, \
                        open(os.path.join(d, f"{case}.txt"), "w") as g:
                    g.write(fh.read())
    if failed:
        sys.exit(f"error: {failed} benchmark runs failed (logs beside their folders under {d}/runs); "
                 "the table is not written")
    mach = machine()
    if a.interactions:
        return write_interactions(d, rows, mach, repeats)
    if a.kernels:
        return write_kernels(d, pd.DataFrame(rows), mach, a.profile, repeats)
    if a.verlet:
        return write_verlet(d, pd.DataFrame(rows), mach, a.profile, cfg["drag"]["verlet_dist_dp"], repeats)
    t, med = table(rows)
    eng = []
    for case, bedl, threads, cmd, out, result in cases:
        if result == "bench.json" and not case.startswith("profile_"):
            m = json.load(open(os.path.join(f"{out}_r0", "bench.json")))
            eng += [{"bed": bedl, "case": case, "threads": threads, "engine": e["engine"], "s": e["s"],
                     "ms_per_step": 1e3 * e["s"] / m["steps"], "count": e["count"]} for e in m["engines"]]
    return skeleton.Outputs(d, tables={"benchmark.csv": t, "table.csv": med, "engines.csv": pd.DataFrame(eng)},
                            json={"machine.json": json.dumps(dict(mach, profile=a.profile, repeats=repeats, steps=steps), indent=1)},
                            figures={"benchmark.png": lambda p: plot(p, med)},
                            reports={"table.md": table_md(med, mach, a.profile)}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
