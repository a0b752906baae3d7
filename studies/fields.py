"""Local fields around the intruder: `make fields PROFILE=P` (configs' profile P).

    python -m studies.fields --profile P [--shapes A B] [--velocities 0.1 1 3] [--every-D 0.05]
                             [--width-dp 0.5] [--jobs N] [--beside Q] [--report-only]

Runs the profile's first realisation (or --realisations N) of the sphere and its roughest shape (or --shapes) at 0.1, 1
and 3 m/s (those of them the profile has, or --velocities) with field snapshots every --every-D
of travel through the steady window (drag.py --fields-every-D; the physics and force.csv are the
sweep's own), under results/P/fields/runs/. Then, from the snapshots (analysis/coarsegrain.py), in the
intruder's frame and averaged over the window: the solid fraction, the velocity and the stress's
pressure and shear on the x-z plane through the intruder's centre and the x-y plane through it
(a Gaussian kernel of standard deviation --width-dp d_p), the disturbance's decay length ahead of
the intruder against Seguin et al.'s D/4 + 2 d, and the drag split by surface region (front, sides,
back) and by contact state (sliding, sticking). The box over the travel (the top layer's rise and
load, the floor's load: force.csv's box columns) is drawn for this profile and, with --beside Q,
for Q's fields runs beside it (the fixed-layer and the pressure-held scenes side by side).

Written under results/P/fields/: fields.csv (one row per run), fields.md, fields.png (the x-z
planes), split.png (the region split), box.png, cut_<run>.png (the bed cut through the intruder,
spheres coloured by speed), <run>_xz.vtk and <run>_xy.vtk (ParaView), <run>_planes.npz.
"""
import json
import math
import os
import sys

import numpy as np
import pandas as pd

from analysis import coarsegrain as F
from analysis import solver
from analysis.config import results_root, run_id
from analysis.plotting import save_figure, shape_style
from dragcore.files import write_if_changed
from dragcore.names import parse_shape_name
from dragcore.steady import box_means, confining_load, over_realisations
from studies import skeleton
from studies.pool import read_run, run_all

REGIMES = (0.1, 1.0, 3.0)
GRID_DP = 0.5      # grid spacing of the planes (d_p)


def choose(cfg, shapes, velocities):
    names = cfg["derived"]["shapes"]
    if shapes:
        bad = [s for s in shapes if s not in names]
        if bad:
            sys.exit(f"error: --shapes {bad} are not of this profile (it has {names})")
    else:
        rr = {s: (parse_shape_name(s)[1] or 0.0) for s in names}
        shapes = list(dict.fromkeys([min(names, key=rr.get), max(names, key=rr.get)]))
    have = cfg["drag"]["velocities"]
    vs = velocities or [v for v in REGIMES if v in have]
    bad = [v for v in vs if v not in have]
    if bad or not vs:
        sys.exit(f"error: velocities {bad or list(REGIMES)} are not of this profile (it has {have}); pass --velocities")
    return shapes, vs


def tasks(p, cfg, cfg_path, shapes, vs, every, n_real=1):
    R = os.path.join(results_root(), p)
    bed = os.path.join(R, "bed", "bed.txt")
    for f in [bed] + [os.path.join(R, "shapes", s + ".stl") for s in shapes]:
        if not os.path.isfile(f):
            sys.exit(f"error: {f} does not exist (make bed shapes PROFILE={p} builds it)")
    starts = starts_of(cfg)
    out = []
    for sx, sy in starts[:n_real]:   # realisation-major, as the sweep: a stopped study has every point once
        for s in shapes:
            for v in vs:
                d = os.path.join(R, "fields", "runs", run_id(s, v, sx, sy))
                cmd = solver.yade("yade_scripts/drag.py", [cfg_path, bed, os.path.join(R, "shapes", s + ".stl"), repr(v), d,
                                                           "--shift-dp", repr(sx), "--shift-y-dp", repr(sy),
                                                           "--fields-every-D", repr(every)], cfg["drag"]["threads"])
                out.append((s, v, d, cmd))
    return out


def starts_of(cfg):
    """The profile's realisations (bed shifts), in the sweep's order."""
    return [(sx, sy) for sx in cfg["drag"]["shifts_x_dp"] for sy in cfg["drag"]["shifts_y_dp"]]


def collision_time(cfg):
    """A mean sphere's binary collision time against the intruder's surface (a wall to it):
    pi sqrt(m / kn), kn = 2 E r (CohFrictMat's pair stiffness as the other radius grows large)."""
    r = 0.5 * cfg["bed"]["d_p"]
    m = cfg["material"]["density"] * 4.0 / 3.0 * math.pi * r ** 3
    return math.pi * math.sqrt(m / (2 * cfg["material"]["young"] * r))


def centreline(zz, z_c):
    """Index of the x-z plane's row (heights zz) at the intruder's depth."""
    return int(np.argmin(np.abs(zz - z_c)))


def analyse_point(s, v, dirs, cfg, w):
    """The row of fields.csv and the plane fields of one (shape, v): every snapshot of its
    realisations (dirs), each in its own intruder frame, averaged alike (equal snapshots a run)."""
    snaps, metas = [], []
    for d in dirs:
        got = F.load_snapshots(d)
        if not got:
            sys.exit(f"error: {d} has no field snapshots (fields/snap-*.npz): was it run with --fields-every-D?")
        snaps += got
        metas.append(read_run(d))
    meta, hist = metas[0]
    d_p, D = cfg["bed"]["d_p"], cfg["derived"]["D"]
    s0 = snaps[0]
    z_range = (float(s0["pos"][:, 2].min()), float(s0["pos"][:, 2].max()))   # the whole bed, layers included
    h = GRID_DP * d_p
    xz, ax_xz = F.averaged_plane(snaps, "xz", h, w * d_p, z_range)
    xy, ax_xy = F.averaged_plane(snaps, "xy", h, w * d_p, z_range)
    z_c = float(s0["x_int"][2])
    u, zz = ax_xz
    row = centreline(zz, z_c)
    speed = np.sqrt(xz["Vx"] ** 2 + xz["Vy"] ** 2 + xz["Vz"] ** 2)
    R = 0.5 * D
    ahead = u > R
    lam = F.decay_length(u[ahead], speed[ahead, row], R, d_p, v)
    # far: the band at the cell's edge in x (halfway to the intruder's periodic image), the middle
    # third in z; the front and the wake: one D ahead of and behind the surface
    U, Z = np.meshgrid(u, zz, indexing="ij")
    mid = np.abs(Z - z_c) < (z_range[1] - z_range[0]) / 6
    far = (np.abs(U) >= 0.4 * s0["cell"][0]) & mid
    front = (U > R) & (U < R + D) & (np.abs(Z - z_c) < R)
    wake = (U < -R) & (U > -R - D) & (np.abs(Z - z_c) < R)
    p0 = cfg["bed"]["pressure"]
    split = F.region_split(snaps, collision_time(cfg))
    boxes = [box_means(m) for m, _ in metas]   # NaN where a run recorded no box
    box = {k: float(np.mean([b[k] for b in boxes])) for k in boxes[0]}
    Fd, se, _, _ = over_realisations([m["F_d_mean"] for m, _ in metas], [m["F_d_stderr"] for m, _ in metas])
    out = {"shape": s, "v": v, "realisations": len(dirs), "snapshots": len(snaps), "F_d": Fd, "F_d_se": se,
           "phi_far": float(xz["phi"][far].mean()) if far.any() else math.nan,
           "phi_front": float(xz["phi"][front].mean()), "phi_wake": float(xz["phi"][wake].mean()),
           "p_far_over_p0": float(xz["p"][far].mean() / p0) if far.any() else math.nan,
           "p_front_over_p0": float(xz["p"][front].mean() / p0), "p_wake_over_p0": float(xz["p"][wake].mean() / p0),
           "decay_length_dp": lam / d_p, "seguin_dp": (D / 4 + 2 * d_p) / d_p,
           **{f"drag_{k}": split[k] for k in ("front", "sides", "back", "sliding", "sticking", "long")},
           "age_median_tc": split["age_median_tc"],
           "contacts_drag_N": split["drag_per_snapshot"],
           "lid_rise_dp": box["lid_rise_dp"], "F_top_over_pA": box["F_top_over_pA"],
           "F_bottom_over_pA": box["F_bottom_over_pA"], "width_dp": w}
    return out, (xz, ax_xz, xy, ax_xy, z_c), snaps, (hist, confining_load(meta))


def name_of(s, v):
    return f"{s}_v{v:g}"


def plane_figure(results, cfg, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d_p, D, p0 = cfg["bed"]["d_p"], cfg["derived"]["D"], cfg["bed"]["pressure"]
    n = len(results)
    fig, axes = plt.subplots(n, 3, figsize=(13, 2.6 * n + 0.6), squeeze=False)
    for k, (row, (xz, (u, zz), _, _, z_c)) in enumerate(results):
        ext = [u[0] / d_p, u[-1] / d_p, (zz[0] - z_c) / d_p, (zz[-1] - z_c) / d_p]
        speed = np.sqrt(xz["Vx"] ** 2 + xz["Vz"] ** 2) / row["v"]
        panels = [(xz["phi"], "solid fraction", "viridis"), (speed, "|V| / v (x-z)", "magma"),
                  (xz["p"] / p0, "pressure / p0", "cividis")]
        for j, (f, title, cmap) in enumerate(panels):
            ax = axes[k, j]
            im = ax.imshow(f.T, origin="lower", extent=ext, cmap=cmap, aspect="equal",
                           norm=matplotlib.colors.LogNorm(vmin=1e-3, vmax=1.5) if j == 1 else
                           (matplotlib.colors.LogNorm(vmin=0.1, vmax=max(np.nanmax(f), 1.0)) if j == 2 else None),
                           vmin=(0.45 if j == 0 else None), vmax=(0.7 if j == 0 else None))
            ax.add_patch(plt.Circle((0, 0), 0.5 * D / d_p, color="w", fill=True, alpha=0.8))
            if j == 1:
                q = 4
                U, Z = np.meshgrid(u[::q] / d_p, (zz[::q] - z_c) / d_p, indexing="ij")
                ax.quiver(U, Z, xz["Vx"][::q, ::q], xz["Vz"][::q, ::q], color="c", scale=3 * row["v"], width=0.003)
            fig.colorbar(im, ax=ax, shrink=0.8)
            ax.set_title(f"{shape_style(row['shape'])['label']}, {row['v']:g} m/s: {title}", fontsize=8)
            ax.set_xlabel("x - x_int (d_p)"); ax.set_ylabel("z - z_int (d_p)")
    fig.tight_layout()
    save_figure(fig, path)


def split_figure(table, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(14, 3.8))
    for s, g in table.groupby("shape", sort=False):
        st = shape_style(s)
        for col, ls in (("drag_front", "-"), ("drag_sides", "--"), ("drag_back", ":")):
            ax[0].plot(g.v, g[col], ls=ls, marker=st["marker"], color=st["color"],
                       label=f"{st['label']}: {col.split('_')[1]}")
        ax[1].plot(g.v, g.drag_sliding, marker=st["marker"], color=st["color"], label=st["label"])
        ax[2].plot(g.v, g.drag_long, marker=st["marker"], color=st["color"], label=st["label"])
    ax[2].set_ylabel(f"share of the drag from contacts older than {F.LONG:g} t_c")
    ax[2].set_title("(c) long-term contacts against collisions"); ax[2].legend(fontsize=7)
    ax[2].set_xscale("log"); ax[2].set_xlabel("v (m/s)")
    for a in ax:
        a.set_xscale("log"); a.set_xlabel("v (m/s)")
    ax[0].set_ylabel("share of the drag"); ax[0].set_title("(a) by surface region (normal vs +x, 45 deg cones)")
    ax[1].set_ylabel("share of the drag from sliding contacts"); ax[1].set_title("(b) sliding against sticking")
    ax[0].legend(fontsize=6); ax[1].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def box_figure(groups, cfg, path):
    """groups: [(label, [(shape, v, history DataFrame)])]: the top layer's load and the floor's over p A."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 3.8), squeeze=False, sharey=True)
    D = cfg["derived"]["D"]
    for ax, (label, runs) in zip(axes[0], groups):
        for s, v, h, pA in runs:
            st = shape_style(s)
            ax.plot(h.x / D, h.F_top / pA, color=st["color"], lw=0.8 + 0.6 * math.log10(v * 10),
                    label=f"{st['label']} {v:g} m/s: top")
            ax.plot(h.x / D, h.F_bottom / pA, color=st["color"], ls=":", lw=0.8 + 0.6 * math.log10(v * 10))
        ax.axhline(1.0, color="grey", lw=0.5)
        ax.set_yscale("log"); ax.set_xlabel("x / D"); ax.set_title(f"{label}: F_top (solid), F_bottom (dotted)", fontsize=9)
        ax.legend(fontsize=6)
    axes[0][0].set_ylabel("force on the layer / p Lx Ly")
    fig.tight_layout()
    save_figure(fig, path)


def cut_figure(snap, row, cfg, path):
    """The bed cut through the intruder's centre (y = y_int): spheres crossing the plane as discs of
    their section, coloured by speed over v."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    d_p = cfg["bed"]["d_p"]
    Lx = snap["cell"][0]
    rel = snap["pos"] - snap["x_int"]
    rel[:, 0] -= Lx * np.round(rel[:, 0] / Lx)
    dy = rel[:, 1] - snap["cell"][1] * np.round(rel[:, 1] / snap["cell"][1])
    cut = np.abs(dy) < snap["radius"]
    sec = np.sqrt(snap["radius"][cut] ** 2 - dy[cut] ** 2)
    speed = np.linalg.norm(snap["vel"][cut], axis=1) / row["v"]
    fig, ax = plt.subplots(figsize=(7, 5))
    pc = PatchCollection([plt.Circle((x / d_p, z / d_p), r / d_p) for x, z, r in zip(rel[cut, 0], rel[cut, 2], sec)],
                         cmap="magma", norm=matplotlib.colors.LogNorm(vmin=1e-3, vmax=1.5))
    pc.set_array(np.clip(speed, 1e-3, None))
    ax.add_collection(pc)
    ax.add_patch(plt.Circle((0, 0), 0.5 * cfg["derived"]["D"] / d_p, color="c", alpha=0.5))
    ax.set_xlim(-0.5 * Lx / d_p, 0.5 * Lx / d_p); ax.set_ylim(rel[:, 2].min() / d_p - 1, rel[:, 2].max() / d_p + 1)
    ax.set_aspect("equal"); fig.colorbar(pc, ax=ax, label="speed / v")
    x_D = float(snap['x']) / cfg['derived']['D']
    ax.set_title(f"{shape_style(row['shape'])['label']}, {row['v']:g} m/s: the bed cut at y = y_int, x = {x_D:.2f} D", fontsize=9)
    ax.set_xlabel("x - x_int (d_p)"); ax.set_ylabel("z - z_int (d_p)")
    fig.tight_layout()
    save_figure(fig, path)


def report(table, p, w, every):
    L = [f"# Local fields, profile `{p}`", "",
         f"Fields in the intruder's frame, averaged over the steady window's snapshots (every {every:g} D), "
         f"Gaussian kernel of standard deviation {w:g} d_p (analysis/coarsegrain.py), and over the realisations (column n; "
         "F_d's SE is over them when n > 1, else the run's block SE). "
         "φ far: the band at the cell's edge in x (|x - x_int| ≥ 0.4 Lx, halfway to the intruder's periodic image), the middle third of "
         "the bed's depth; front and wake: "
         "one D ahead of and behind the surface within its radius of the centre's depth. p is the coarse-grained "
         "pressure (contact and kinetic) over the confining p0. λ: the e-folding length of the bed's speed ahead "
         "of the intruder on its centreline, against Seguin et al.'s D/4 + 2 d. The drag split sums the "
         "intruder's contacts over the snapshots (front / back: outward normal within 45° of ±x); long-term: "
         "the share from contacts older than 10 binary collision times t_c = π √(m / 2 E r) of a mean sphere on "
         "the surface, beside the drag-weighted median contact age.", "",
         "| shape | v (m/s) | n | F_d (N) | φ far | φ front | φ wake | p far / p0 | p front / p0 | p wake / p0 | λ (d_p) | D/4 + 2d | "
         "front | sides | back | sliding | long-term | median age (t_c) | top rise (d_p) | F_top / pA |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        L.append(f"| {r.shape} | {r.v:g} | {r.realisations} | {r.F_d:.4g} | {r.phi_far:.3f} | {r.phi_front:.3f} | {r.phi_wake:.3f} | "
                 f"{r.p_far_over_p0:.3g} | {r.p_front_over_p0:.3g} | {r.p_wake_over_p0:.3g} | {r.decay_length_dp:.2f} | "
                 f"{r.seguin_dp:.2f} | {r.drag_front:.2f} | {r.drag_sides:.2f} | {r.drag_back:.2f} | {r.drag_sliding:.2f} | "
                 f"{r.drag_long:.2f} | {r.age_median_tc:.3g} | "
                 f"{r.lid_rise_dp:.3f} | {r.F_top_over_pA:.3g} |")
    L += ["", "Figures: fields.png (x-z planes), split.png, box.png, cut_*.png; ParaView: *_xz.vtk, *_xy.vtk.", ""]
    return "\n".join(L).replace("nan", "–")


NAME, FLAGS = "fields", ("profile", "jobs", "report-only")


def arguments(ap):
    ap.add_argument("--shapes", nargs="*")
    ap.add_argument("--velocities", nargs="*", type=float)
    ap.add_argument("--every-D", type=float, default=0.05)
    ap.add_argument("--width-dp", type=float, default=0.5)
    ap.add_argument("--realisations", type=int, default=1, help="the profile's first N starts, averaged")
    ap.add_argument("--beside", help="another profile whose fields runs exist: its box drawn beside")


def run(a):
    if not (0 < a.every_D <= 1):
        sys.exit(f"error: --every-D {a.every_D} is out of range (allowed: 0 < x <= 1)")
    if not (0.1 <= a.width_dp <= 5):
        sys.exit(f"error: --width-dp {a.width_dp} is out of range (allowed: 0.1 to 5 d_p)")
    cfg = skeleton.profile(a.profile)
    shapes, vs = choose(cfg, a.shapes, a.velocities)
    if not 1 <= a.realisations <= len(starts_of(cfg)):
        sys.exit(f"error: --realisations {a.realisations} is out of range (allowed: 1 to {len(starts_of(cfg))}, the profile's starts)")
    out = os.path.join(results_root(), a.profile, "fields")
    os.makedirs(out, exist_ok=True)
    cfg_path = os.path.join(out, "config.json")
    write_if_changed(cfg_path, json.dumps(cfg, indent=1, sort_keys=True))
    todo = tasks(a.profile, cfg, cfg_path, shapes, vs, a.every_D, a.realisations)
    if not a.report_only:
        failed = run_all([(f"{s} v={v:g}", cmd, d) for s, v, d, cmd in todo], a.jobs, "fields")
        if failed:
            sys.exit(f"error: {failed} fields runs failed (logs beside their folders under {out}/runs); nothing analysed")
    rows, planes, hists = [], [], []
    points = {}
    for s, v, d, _ in todo:
        if read_run(d) is None:
            sys.exit(f"error: {d} is not finished (run without --report-only)")
        points.setdefault((s, v), []).append(d)
    for (s, v), dirs in points.items():
        print(f"[fields] coarse-graining {s} at {v:g} m/s ({len(dirs)} realisation(s))", flush=True)
        row, pl, snaps, (hist, load) = analyse_point(s, v, dirs, cfg, a.width_dp)
        rows.append(row); planes.append((row, pl)); hists.append((s, v, hist, load))
        nm = name_of(s, v)
        xz, ax_xz, xy, ax_xy, z_c = pl
        F.write_vtk(os.path.join(out, f"{nm}_xz.vtk"), xz, ax_xz, "xz")
        F.write_vtk(os.path.join(out, f"{nm}_xy.vtk"), xy, ax_xy, "xy", origin_z=z_c)
        np.savez_compressed(os.path.join(out, f"{nm}_planes.npz"), **{f"xz_{k}": x for k, x in xz.items()},
                            **{f"xy_{k}": x for k, x in xy.items()}, xz_u=ax_xz[0], xz_z=ax_xz[1], xy_u=ax_xy[0], xy_y=ax_xy[1], z_c=z_c)
        cut_figure(snaps[len(snaps) // 2], row, cfg, os.path.join(out, f"cut_{nm}.png"))
    table = pd.DataFrame(rows)
    groups = [(a.profile, hists)]
    if a.beside:
        cb = skeleton.profile(a.beside)
        other = []
        for s, v in points:
            r = read_run(os.path.join(results_root(), a.beside, "fields", "runs",
                                      run_id(s, v, cb["drag"]["shifts_x_dp"][0], cb["drag"]["shifts_y_dp"][0])))
            if r is not None:
                other.append((s, v, r[1], confining_load(r[0])))
        if not other:
            sys.exit(f"error: --beside {a.beside}: no fields run of it exists (make fields PROFILE={a.beside})")
        groups.append((a.beside, other))
    return skeleton.Outputs(out, tables={"fields.csv": table},
                            figures={"fields.png": lambda p: plane_figure(planes, cfg, p), "split.png": lambda p: split_figure(table, p),
                                     "box.png": lambda p: box_figure(groups, cfg, p)},
                            reports={"fields.md": report(table, a.profile, a.width_dp, a.every_D)}, echo=True)


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
