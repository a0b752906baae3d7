"""One sphere swept along a triangle mesh in both solvers: the intruder contact, step by step.

    python -m studies.edgesweep --profile ci [--out DIR] [--velocity 1.0]

The cross-check's one part not written term by term in both solvers is the intruder's contact:
the project's single-surface contact (dragcore.intruder_contact, what the YADE runs use) against
LIGGGHTS' mesh contact (fix wall/gran on a mesh). Here a sphere of radius d_p/2 is held still (no
integration: it neither moves nor turns) while a mesh slides past it at the drive velocity, so
that the contact's springs are all that differs. Each case is a mesh and the sphere's place:

  flat2      a flat 3 d_p square of two triangles; the path crosses the diagonal edge once
  flatfine   the same square meshed at intruder.mesh_dp (the intruder's triangles): many edges
  sphere_<d>r  the sphere intruder's own mesh (shapegen, intruder.mesh_dp) sliding past a sphere
             beside its equator, overlapping it by d r at closest approach (SPHERE_DEPTHS): the
             contact runs along the curved surface across its triangles

Both sides use the cross-check's matched law (kn_wall, kt_wall, mu_s; no dashpot; the sphere does
not turn, so the rolling spring is idle). Per case: the force on the mesh at every step from each
side, and the tangential impulse (the drag's share of this contact): YADE / LIGGGHTS - 1, the
largest step difference, and the steps on which only one side has a contact. Writes sweep_<case>.csv
(every step), summary.csv, report.md, edgesweep.png and provenance.json (config, commit, LIGGGHTS
version) into the output folder (default results/<profile>/edgesweep/); a case's LIGGGHTS run is
redone only when its deck or mesh changes. Seconds per case: no bed, one sphere.
"""
import hashlib
import json
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd

from analysis.config import results_root
from analysis.plotting import save_figure
from dragcore.gitinfo import git_commit
from dragcore.intruder_contact import SurfaceContact, surface_law
from studies import skeleton

SPHERE_DEPTHS = (0.0005, 0.005, 0.05)   # the sphere case's overlaps at closest approach, of r (0.05 r: about the
#                                        deepest intruder contact of a ci run at 1 m/s, 0.058 r; 0.0005 r: Table 1's E)
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = ("flat2", "flatfine") + tuple(f"sphere_{d:g}r" for d in SPHERE_DEPTHS)
DEPTH_OF_R = 0.005      # the sphere's overlap with the flat plates, of its radius (Fn = kn_wall x 10 um at d_p 4 mm)
MULTIPLES = (1, 2, 3)    # LIGGGHTS' force over the single contact's: one, two or three contacts
PATH_Y_OF_SIDE = 0.09   # the flat path's offset from the square's centre line: it crosses the diagonal off-centre


def square(side, cells):
    """Triangles (F,3,3) of a side x side square at z = 0 centred at the origin, cells x cells squares
    each cut along its diagonal."""
    g = np.linspace(-side / 2, side / 2, cells + 1)
    tris = []
    for i in range(cells):
        for j in range(cells):
            a, b, c, d = ((g[i], g[j], 0), (g[i + 1], g[j], 0), (g[i + 1], g[j + 1], 0), (g[i], g[j + 1], 0))
            tris += [(a, b, c), (a, c, d)]
    return np.array(tris, float)


def case_geometry(cfg, case):
    """(triangles centred at the origin, the sphere's centre, the mesh's start and end x) of a case."""
    d_p = cfg["bed"]["d_p"]
    r = d_p / 2
    if case in ("flat2", "flatfine"):
        side = 3 * d_p
        cells = 1 if case == "flat2" else max(1, int(round(3 / cfg["intruder"]["mesh_dp"])))
        tris = square(side, cells)
        centre = np.array([0.0, PATH_Y_OF_SIDE * side, r * (1 - DEPTH_OF_R)])
        half = side / 2 - 1.2 * r           # the contact stays on the plate, clear of its outer edges
        return tris, centre, -half, half
    if case in CASES and case.startswith("sphere_"):
        depth = float(case[len("sphere_"):-1])
        from shapegen.mesh import make_shape
        i = cfg["intruder"]
        shape = make_shape(None, 0.0, 1, d_p, i["diameter_dp"], i["mesh_dp"], i["harmonic_degree"])
        tris = np.asarray(shape.mesh.triangles, float)
        tris = tris - tris.reshape(-1, 3).mean(0)
        R = cfg["derived"]["D"] / 2
        reach = 1.5 * math.sqrt(2 * (R + r) * depth * r) + r     # beyond the contact's ends at either side
        gap = R + r - depth * r
        for _ in range(3):   # the mesh is inscribed (its faces lie inside R): set the overlap with the mesh itself
            gap += mesh_overlap(tris, _side(gap), reach, r) - depth * r
        return tris, _side(gap), -reach, reach
    raise ValueError(f"case {case!r}: allowed {', '.join(CASES)}")


def _side(gap):
    return np.array([0.0, gap * math.cos(0.3), gap * math.sin(0.3)])   # off the equator: no symmetry line


def mesh_overlap(tris, centre, reach, r, samples=400):
    """The largest overlap r - distance of a still sphere at centre with the mesh passing along x
    from -reach to +reach (sampled)."""
    from dragcore.intruder_contact import closest_point_table, triangle_table
    T = triangle_table(tris[:, 0], tris[:, 1], tris[:, 2])
    best = math.inf
    for xi in np.linspace(-reach, reach, samples):
        p = np.repeat((centre - np.array([xi, 0.0, 0.0]))[None, :], len(tris), axis=0)
        best = min(best, float(np.linalg.norm(p - closest_point_table(p, T), axis=1).min()))
    return r - best


def steps_of(cfg, x0, x1, v):
    return int(math.ceil((x1 - x0) / (v * cfg["derived"]["dt"])))


def project_side(cfg, tris, centre, x0, v, n, kernel="c"):
    """(n,3) force on the mesh at steps 1..n from the single-surface contact, the mesh's centroid at
    x0 + k v dt along x at step k (where LIGGGHTS' move/mesh has it when the step's forces are made)."""
    dt, r = cfg["derived"]["dt"], cfg["bed"]["d_p"] / 2
    skin = cfg["drag"]["skin_dp"] * cfg["bed"]["d_p"]
    big = 1e3   # no periodic image within reach
    sc = SurfaceContact(tris, {0: r}, surface_law(cfg, "matched"), (big, big), skin, reach_limit=0.5 * (r + skin))
    sc.kernel = kernel
    zero = np.zeros((1, 3))
    out = np.zeros((n, 3))
    vint = np.array([v, 0.0, 0.0])
    rel = None
    for k in range(1, n + 1):
        xi = np.array([x0 + k * v * dt, 0.0, 0.0])
        rel = (centre - xi)[None, :]
        if k == 1 or sc.stale(rel):
            sc.watch([0], centre[None, :], xi, sc.r_bound + r + skin)
        _, _, _, Fint, _ = sc.forces(rel, zero, zero, vint, dt)
        out[k - 1] = Fint
    return out


def stl_text(tris):
    lines = ["solid sweep"]
    for t in np.asarray(tris, float).tolist():
        t = np.array(t)
        n = np.cross(t[1] - t[0], t[2] - t[0])
        n = n / (np.linalg.norm(n) or 1.0)
        lines += ["facet normal %r %r %r" % tuple(n.tolist()), "outer loop", *("vertex %r %r %r" % tuple(p) for p in t.tolist()),
                  "endloop", "endfacet"]
    return "\n".join(lines + ["endsolid sweep"]) + "\n"


def liggghts_side(cfg, tris, centre, x0, v, n, work, curvature=None):
    """(n,3) force on the mesh at steps 1..n from LIGGGHTS (liggghts/sweep.py, its own process; rerun only
    when the config, the sweep or the mesh changed), and the LIGGGHTS version that made it."""
    os.makedirs(work, exist_ok=True)
    pad = float(np.abs(tris).max() + abs(x0) + v * cfg["derived"]["dt"] * n + cfg["bed"]["d_p"])
    sweep = {"centre": [float(c) for c in centre], "x0": float(x0), "velocity": float(v), "steps": int(n), "pad": pad,
             "curvature": curvature}
    files = {"config.json": json.dumps(cfg, sort_keys=True, default=float), "sweep.json": json.dumps(sweep, sort_keys=True),
             "mesh.stl": stl_text(tris)}
    key = hashlib.sha1("".join(files[f] for f in sorted(files)).encode()).hexdigest()
    stamp = os.path.join(work, "done.json")
    if not (os.path.isfile(stamp) and json.load(open(stamp)).get("key") == key):
        for f in ("force.txt", "done.json"):
            if os.path.exists(os.path.join(work, f)):
                os.remove(os.path.join(work, f))
        for f, text in files.items():
            with open(os.path.join(work, f), "w") as fh:
                fh.write(text)
        p = subprocess.run([sys.executable, "-m", "liggghts.sweep", work, "--key", key], cwd=ROOT)
        if p.returncode != 0:
            sys.exit(f"error: the LIGGGHTS sweep failed (exit {p.returncode}) in {work}")
    done = json.load(open(stamp))
    data = np.loadtxt(os.path.join(work, "force.txt"), comments="#", ndmin=2)
    data = data[data[:, 0] >= 1]
    if len(data) != n:
        sys.exit(f"error: LIGGGHTS wrote {len(data)} force rows of {n} in {work}")
    return data[:, 1:4], done.get("liggghts", "unknown")


def compare(cfg, yade, lig, v):
    """The case's numbers: tangential impulse ratio (the force along the drive, over the sweep), the
    normal part's, the largest step difference of the force along the drive over its peak, and the
    steps with a contact on one side only."""
    dt = cfg["derived"]["dt"]
    on_y, on_l = np.linalg.norm(yade, axis=1) > 0, np.linalg.norm(lig, axis=1) > 0
    Jx_y, Jx_l = yade[:, 0].sum() * dt, lig[:, 0].sum() * dt
    nrm = lambda F: np.linalg.norm(F[:, 1:], axis=1)   # the force across the drive (the normal's share here)
    Jn_y, Jn_l = nrm(yade).sum() * dt, nrm(lig).sum() * dt
    peak = max(np.abs(lig[:, 0]).max(), 1e-300)
    # LIGGGHTS' force across the drive over the single contact's, step by step: 1 where both make one
    # contact, near 2 or 3 where LIGGGHTS makes a contact with each of several triangles
    both = on_y & on_l
    ratio = nrm(lig)[both] / np.where(nrm(yade)[both] > 0, nrm(yade)[both], 1.0)
    share = {f"share_x{m}": float(np.mean(np.abs(ratio - m) < 0.02 * m)) if both.any() else math.nan for m in MULTIPLES}
    return {"steps": len(yade), "contact_steps_project": int(on_y.sum()), "contact_steps_liggghts": int(on_l.sum()),
            "one_side_only_steps": int((on_y ^ on_l).sum()),
            "Jx_project": Jx_y, "Jx_liggghts": Jx_l, "Jx_ratio_minus_1": Jx_y / Jx_l - 1 if Jx_l else math.nan,
            "Jn_ratio_minus_1": Jn_y / Jn_l - 1 if Jn_l else math.nan,
            "max_step_diff_x_of_peak": float(np.abs(yade[:, 0] - lig[:, 0]).max() / peak), **share,
            "ratio_max": float(ratio.max()) if both.any() else math.nan}


def figure(cfg, cases, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 3.6), squeeze=False)
    d_p = cfg["bed"]["d_p"]
    for ax, (case, t) in zip(axes[0], cases):
        ax.plot(t.x / d_p, t.Fx_liggghts, color="k", lw=1.6, label="LIGGGHTS mesh contact")
        ax.plot(t.x / d_p, t.Fx_project, color="tab:red", lw=0.9, label="single-surface contact (YADE runs)")
        ax.set_title(case)
        ax.set_xlabel("mesh travel (d_p)")
        ax.set_ylabel("force on the mesh along the drive (N)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def report(cfg, summ, v, curvature):
    L = ["# One sphere swept along a mesh: the intruder contact in both solvers", "",
         f"A still sphere (r = {cfg['bed']['d_p'] / 2 * 1e3:g} mm) and a mesh sliding past it at {v:g} m/s, dt = "
         f"{cfg['derived']['dt']:.3g} s, the matched law (kn_wall = {cfg['derived']['matched']['kn_wall']:.4g} N/m, "
         f"kt_wall = {cfg['derived']['matched']['kt_wall']:.4g} N/m, mu_s = {cfg['material']['friction']:g}, no dashpot). "
         "J_x: the impulse along the drive over the sweep (this contact's share of the drag); J_n: of the force across it. "
         f"LIGGGHTS' mesh curvature: {f'{curvature:g} deg' if curvature else 'its default'}; intruder mesh "
         f"{cfg['intruder']['mesh_dp']:g} d_p (profile {cfg['profile']}). Written by studies/edgesweep.py.", "",
         "| case | triangles | steps | contact steps (single / LIGGGHTS) | one side only | J_x single / LIGGGHTS − 1 | "
         "J_n single / LIGGGHTS − 1 | largest step difference along the drive (of its peak) | "
         "contact steps where LIGGGHTS' force across the drive is 1 / 2 / 3 × the single contact's (±2 %) | largest ratio |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in summ.itertuples():
        L.append(f"| {r.case} | {r.triangles} | {r.steps} | {r.contact_steps_project} / {r.contact_steps_liggghts} | "
                 f"{r.one_side_only_steps} | {100 * r.Jx_ratio_minus_1:+.2f} % | {100 * r.Jn_ratio_minus_1:+.2f} % | "
                 f"{100 * r.max_step_diff_x_of_peak:.2f} % | {100 * r.share_x1:.0f} / {100 * r.share_x2:.0f} / "
                 f"{100 * r.share_x3:.0f} % | {r.ratio_max:.2f} |")
    return "\n".join(L) + "\n"


NAME, FLAGS = "edgesweep", ("profile", "out")


def arguments(ap):
    ap.add_argument("--velocity", type=float, default=1.0, help="the mesh's speed (m/s), > 0")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    ap.add_argument("--curvature", type=float, help="LIGGGHTS' mesh curvature keyword (deg, 0-60): faces closer in angle are one "
                    "surface, their shared edges inactive (default: LIGGGHTS' own, a small fraction of a degree)")


def run(a):
    if not (math.isfinite(a.velocity) and 0 < a.velocity <= 100):
        sys.exit(f"error: --velocity {a.velocity}: allowed 0 < v <= 100 m/s")
    if a.curvature is not None and not (0 < a.curvature <= 60):
        sys.exit(f"error: --curvature {a.curvature}: allowed 0 < curvature <= 60 degrees (LIGGGHTS' range)")
    cfg = skeleton.profile(a.profile, overrides={"drag.settle_damping": 0.0})
    out = os.path.abspath(a.out) if a.out else os.path.join(results_root(), a.profile, "edgesweep")
    os.makedirs(out, exist_ok=True)
    rows, frames, tables = [], [], {}
    for case in a.cases:
        tris, centre, x0, x1 = case_geometry(cfg, case)
        n = steps_of(cfg, x0, x1, a.velocity)
        yade = project_side(cfg, tris, centre, x0, a.velocity, n)
        lig, version = liggghts_side(cfg, tris, centre, x0, a.velocity, n, os.path.join(out, f"{case}.work"), a.curvature)
        k = np.arange(1, n + 1)
        t = pd.DataFrame({"step": k, "x": k * a.velocity * cfg["derived"]["dt"],
                          **{f"F{c}_project": yade[:, i] for i, c in enumerate("xyz")},
                          **{f"F{c}_liggghts": lig[:, i] for i, c in enumerate("xyz")}})
        tables[f"sweep_{case}.csv"] = t.to_csv(index=False, float_format="%.9g")
        rows.append({"case": case, "triangles": len(tris), **compare(cfg, yade, lig, a.velocity)})
        frames.append((case, t))
        print(f"[edgesweep] {case}: J_x single / LIGGGHTS - 1 = {100 * rows[-1]['Jx_ratio_minus_1']:+.2f} %", flush=True)
    summ = pd.DataFrame(rows)
    tables["summary.csv"] = summ.to_csv(index=False, float_format="%.6g")
    commit, dirty = git_commit()
    prov = json.dumps({"profile": a.profile, "velocity": a.velocity, "cases": a.cases, "curvature": a.curvature, "git_commit": commit,
                       "git_dirty": dirty, "liggghts": version, "config": cfg}, indent=1, sort_keys=True, default=float)
    return skeleton.Outputs(out, tables=tables, json={"provenance.json": prov},
                            figures={"edgesweep.png": lambda p: figure(cfg, frames, p)},
                            reports={"report.md": report(cfg, summ, a.velocity, a.curvature)},
                            message=f"wrote {out}/report.md, summary.csv, edgesweep.png")


if __name__ == "__main__":
    sys.exit(skeleton.main(sys.modules[__name__]))
