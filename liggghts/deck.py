"""LIGGGHTS 3.8.0 deck of one drag run, generated from the effective config, the bed file and the STL.

Never a hand-edited twin of the YADE scene: everything here is read from the same files the
YADE run reads (docs/validation.md). Three laws:

  matched        hooke/stiffness + tangential history + epsd, kn/kt from config `derived.matched`,
                 no dashpots: term by term the YADE run `drag.py --law matched` (comparison A)
  matched_damped the same springs plus Table 1's dashpots: normal and tangential viscous damping
                 for e (at the mean reduced mass) and the epsd rolling dashpot: what the missing
                 dashpot of CohFrictMat changes (comparison B)
  hertz, hooke   the paper's law (Table 1: e, mu_s, mu_r; rolling_friction epsd with a rolling
                 dashpot) at the profile's E and dt, on a bed prepared at that E (comparison B)
  hertz_table1,  the same at Table 1's E = validation.law_young and dt = validation.law_dt; on a
  hooke_table1   bed prepared at a softer E the bed's stress is then not the 1 kPa of the paper

Atom types: 1 free sphere, 2 fixed sphere (frozen), 3 the intruder mesh.

Boundary (drag.boundary): "fixed", the paper's frozen top and bottom layers; or "lid", the top
layer one rigid body free along z alone (fix rigid, its force's x and y and its torque off), loaded
by p Lx Ly, its inertia drag.lid_mass times the free bed's mass (the lid's spheres carry that mass
in their density) and its weight its own spheres' (an added force takes back the weight the
changed mass adds): drag.py's lid term by term. The lid's mass enters no contact of the matched
laws (their dashpots are absolute), so with the lid only those are allowed.

Intruder (intruder="mesh", the default): the STL as a moving mesh (fix mesh/surface/stress, move/mesh).
intruder="sphere": one atom of type 3 and diameter D instead (the cross-check's "is it the bed?"
piece, against drag.py --contact sphere): frozen with the fixed layers (no force, no spin) and set
moving at v when the drive starts, the force on it summed by a setforce NULL before the freeze; the
sphere-sphere rule of the pair (R* = r R / (r + R)) with the per-type-pair kn_wall, kt_wall of the mesh.
The spheres removed are the mesh's in both modes (as drag.py). No restarts in this mode.

Restarts (a long run spans sessions): with restart_every > 0 the drive writes LIGGGHTS restart
files drive.<step>.restart every that many steps (a multiple of the record interval); resume()
writes the deck that reads one back and drives on to the same last step, its force rows in
force.<step>.txt. The restart file carries the atoms, their contact histories and the mesh's node
positions (fix mesh/surface and fix wall/gran are re-specified with the same IDs and take their
state back from it); the deck re-imports the mesh at its start so that LIGGGHTS never imports it
across the periodic boundary.
"""
import math
import os

import numpy as np

from dragcore import bedfile
from dragcore.intruder_contact import overlapping, read_ascii_stl  # the same removal as drag.py

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

LAWS = ("matched", "matched_damped", "hertz", "hooke", "hertz_table1", "hooke_table1")
FORCE_FILE = "force.txt"
INTRUDERS = ("mesh", "sphere")
BOUNDARIES = ("fixed", "lid")


class DeckError(ValueError):
    """Inputs a deck cannot be made from."""


def removal(cfg, bed_path, stl_path, shift_dp=0.0):
    """Bed spheres (shifted along x by shift_dp, periodic, as drag.py --shift-dp), the intruder
    start and the mask of spheres the intruder overlaps (drag.py's own function)."""
    try:
        (Lx, Ly, z0, z1), spheres = bedfile.read_bed(bed_path)
    except bedfile.BedFileError as e:
        raise DeckError(str(e)) from None
    d_p = cfg["bed"]["d_p"]
    tris = read_ascii_stl(stl_path)
    x0 = np.array([cfg["drag"]["start_x_dp"] * d_p, 0.5 * Ly, 0.5 * (z0 + z1)])
    arr = np.array(spheres, float).reshape(-1, 5)
    arr[:, 0] = (arr[:, 0] + shift_dp * d_p) % Lx
    rel = arr[:, :3] - x0
    rel[:, :2] -= np.array([Lx, Ly]) * np.round(rel[:, :2] / np.array([Lx, Ly]))
    gone = overlapping(tris, rel, arr[:, 3])
    if np.any(gone & (arr[:, 4] > 0)):
        raise DeckError("the intruder overlaps fixed spheres: the bed is too thin for it")
    r_bound = float(np.linalg.norm(tris.reshape(-1, 3), axis=1).max())
    if x0[0] - r_bound < 0 or x0[0] + r_bound > Lx:
        # LIGGGHTS loses mesh elements imported across a periodic boundary (solver notes)
        raise DeckError(f"drag.start_x_dp = {cfg['drag']['start_x_dp']}: the mesh must start inside the cell "
                        f"(allowed: {r_bound / d_p:.3g} <= start_x_dp <= {(Lx - r_bound) / d_p:.3g})")
    return (Lx, Ly, z0, z1), arr, x0, gone


def data_file(cell, arr, keep, density, intruder_at=None, intruder_d=None, lid=None):
    """read_data text: free spheres first (type 1), fixed ones (type 2), then (intruder_at: its centre)
    the intruder sphere (type 3, diameter intruder_d). lid: (z_split, its density): the fixed spheres
    above z_split carry that density (the lid's inertia)."""
    Lx, Ly, z0, z1 = (float(v) for v in cell)
    pad = 2 * float(arr[:, 3].max())
    rows = [k for k in keep if arr[k, 4] == 0] + [k for k in keep if arr[k, 4] > 0]
    n = len(rows) + (intruder_at is not None)
    out = ["LIGGGHTS data file: intruder-drag bed (generated by liggghts/deck.py)", "",
           f"{n} atoms", "3 atom types", "",
           f"0 {Lx!r} xlo xhi", f"0 {Ly!r} ylo yhi", f"{z0 - pad!r} {z1 + pad!r} zlo zhi", "", "Atoms", ""]
    for i, k in enumerate(rows, 1):
        x, y, z, r, f = (float(v) for v in arr[k])
        rho = lid[1] if lid is not None and f and z > lid[0] else density
        out.append(f"{i} {2 if f else 1} {2 * r!r} {rho!r} {x!r} {y!r} {z!r}")
    if intruder_at is not None:
        x, y, z = (float(v) for v in intruder_at)
        out.append(f"{n} 3 {float(intruder_d)!r} {density!r} {x!r} {y!r} {z!r}")
    return "\n".join(out) + "\n", rows


def _pairs(v_pp, v_pw):
    """A 3x3 per-type-pair table: sphere-sphere v_pp, sphere-mesh v_pw (mesh-mesh unused)."""
    t = [[v_pp, v_pp, v_pw], [v_pp, v_pp, v_pw], [v_pw, v_pw, v_pw]]
    return " ".join(repr(float(x)) for row in t for x in row)


def law_block(cfg, law):
    """pair_style, material properties and the model string shared by the pair and the wall."""
    m, val = cfg["material"], cfg["validation"]
    mu, mur = m["friction"], m["rolling_friction"]
    lines = [f"fix pf all property/global coefficientFriction peratomtypepair 3 {_pairs(mu, mu)}",
             f"fix prf all property/global coefficientRollingFriction peratomtypepair 3 {_pairs(mur, mur)}"]
    if law.startswith("matched"):
        mt = cfg["derived"]["matched"]
        model = "model hooke/stiffness tangential history rolling_friction epsd"
        settings = " absolute_damping on"
        g_pp = g_pw = rv = 0.0
        if law == "matched_damped":
            # linear spring-dashpot: c = 2 beta sqrt(k m*), beta = -ln e / sqrt(pi^2 + ln^2 e), at the
            # mean sphere mass (m* = m/2 for two spheres, m against the rigid mesh); gammat = gamman
            # as LIGGGHTS' own hooke model; the spread of m* (+-15 %) moves e by well under 1 %
            le = math.log(m["restitution"])
            beta = -le / math.sqrt(math.pi ** 2 + le ** 2)
            mass = m["density"] * math.pi / 6 * cfg["bed"]["d_p"] ** 3
            g_pp = 2 * beta * math.sqrt(mt["kn"] * mass / 2)
            g_pw = 2 * beta * math.sqrt(mt["kn_wall"] * mass)
            rv = val["rolling_damping"]
        lines += [f"fix pkn all property/global kn peratomtypepair 3 {_pairs(mt['kn'], mt['kn_wall'])}",
                  f"fix pkt all property/global kt peratomtypepair 3 {_pairs(mt['kt'], mt['kt_wall'])}",
                  f"fix pgn all property/global gamman_abs peratomtypepair 3 {_pairs(g_pp, g_pw)}",
                  f"fix pgt all property/global gammat_abs peratomtypepair 3 {_pairs(g_pp, g_pw)}",
                  f"fix prv all property/global coefficientRollingViscousDamping peratomtypepair 3 {_pairs(rv, rv)}"]
    else:
        E = val["law_young"] if law.endswith("_table1") else m["young"]
        nu, e = m["poisson"], m["restitution"]
        model = f"model {law.split('_')[0]} tangential history rolling_friction epsd"
        settings = ""
        lines += [f"fix pE all property/global youngsModulus peratomtype {E!r} {E!r} {E!r}",
                  f"fix pnu all property/global poissonsRatio peratomtype {nu!r} {nu!r} {nu!r}",
                  f"fix pe all property/global coefficientRestitution peratomtypepair 3 {_pairs(e, e)}",
                  f"fix prv all property/global coefficientRollingViscousDamping peratomtypepair 3 "
                  f"{_pairs(val['rolling_damping'], val['rolling_damping'])}"]
        if law.startswith("hooke"):
            lines.append(f"fix pvc all property/global characteristicVelocity scalar {val['characteristic_velocity']!r}")
    return model, settings, lines


def lid_of(cfg, cell, arr, keep, z_split):
    """The lid as drag.py makes it: the fixed spheres above z_split (the deck's upper group), their
    density scaled so that they weigh drag.lid_mass times the free bed, the added force on each that
    loads the lid by p Lx Ly and keeps its weight its own spheres', and its centre's height at the
    start (the lid's rise is measured from it, as drag.py's)."""
    Lx, Ly = float(cell[0]), float(cell[1])
    rho, g = cfg["material"]["density"], cfg["gravity"]
    k = np.asarray(keep)
    vol = 4.0 / 3.0 * math.pi * arr[k, 3] ** 3
    top = (arr[k, 4] > 0) & (arr[k, 2] > z_split)
    free = arr[k, 4] == 0
    m_own, m_free = rho * float(vol[top].sum()), rho * float(vol[free].sum())
    m_lid = cfg["drag"]["lid_mass"] * m_free
    load = cfg["bed"]["pressure"] * Lx * Ly
    return {"z_split": z_split, "density": rho * m_lid / m_own, "mass": m_lid, "own_mass": m_own, "spheres": int(top.sum()),
            "force_each": (-load + (m_lid - m_own) * g) / int(top.sum()),
            "z0": float((vol[top] * arr[k, 2][top]).sum() / vol[top].sum())}


def make(cfg, bed_path, stl_path, velocity, law, out_dir, shift_dp=0.0, restart_every=0, intruder="mesh"):
    """Write data.bed and in.drag into out_dir; return a dict describing the run. restart_every:
    steps between the drive's restart files (0: none; rounded up to whole record intervals);
    intruder: "mesh" (the STL) or "sphere" (one atom of diameter D)."""
    if law not in LAWS:
        raise DeckError(f"law {law!r}: allowed {', '.join(LAWS)}")
    if intruder not in INTRUDERS:
        raise DeckError(f"intruder {intruder!r}: allowed {', '.join(INTRUDERS)}")
    if intruder == "sphere" and restart_every:
        raise DeckError(f"restart_every = {restart_every} with the sphere intruder: allowed 0 (no restarts in this mode)")
    if cfg["drag"]["settle_damping"] != 0:  # the YADE run it is compared with must settle undamped too
        raise DeckError(f"drag.settle_damping = {cfg['drag']['settle_damping']}: LIGGGHTS has no Cundall damping; "
                        "the cross-check config sets it to 0 for both solvers (allowed: 0)")
    if cfg["drag"].get("ramp_D", 0.0) != 0:
        raise DeckError(f"drag.ramp_D = {cfg['drag']['ramp_D']}: the LIGGGHTS deck drives the mesh at constant "
                        "velocity from the start (allowed: 0)")
    boundary = cfg["drag"].get("boundary", "fixed")
    if boundary not in BOUNDARIES:
        raise DeckError(f"drag.boundary = {boundary!r}: the LIGGGHTS deck holds the top layer fixed or as a lid "
                        f"(allowed: {', '.join(BOUNDARIES)})")
    if boundary == "lid" and not law.startswith("matched"):
        raise DeckError(f"law {law!r} with drag.boundary = 'lid': the lid's spheres carry its mass, which this law's "
                        "dashpot would see (allowed with the lid: matched, matched_damped)")
    d, m = cfg["derived"], cfg["material"]
    cell, arr, x0, gone = removal(cfg, bed_path, stl_path, shift_dp)
    keep = np.nonzero(~gone)[0]
    os.makedirs(out_dir, exist_ok=True)
    sphere = intruder == "sphere"
    lid = lid_of(cfg, cell, arr, keep, float(x0[2])) if boundary == "lid" else None
    text, rows = data_file(cell, arr, keep, m["density"], x0 if sphere else None, d["D"] if sphere else None,
                           (lid["z_split"], lid["density"]) if lid else None)
    with open(os.path.join(out_dir, "data.bed"), "w") as fh:
        fh.write(text)
    dt = cfg["validation"]["law_dt"] if law.endswith("_table1") else d["dt"]
    settle = cfg["drag"]["settle_steps"]
    travel, interval = d["travel"], d["record_interval"]
    n_rec = int(round(interval / (velocity * dt)))             # steps per force.csv row
    n_rows = int(math.ceil(travel / interval - 1e-9))
    if restart_every:
        restart_every = n_rec * int(math.ceil(restart_every / n_rec))
    info = {"law": law, "dt": dt, "steps_per_row": n_rec, "interval": interval, "rows": n_rows, "settle_steps": settle,
            "particles": len(rows), "removed": int(gone.sum()), "x0": x0.tolist(),
            "drive_steps": n_rows * n_rec, "restart_every": restart_every, "stl": os.path.abspath(stl_path),
            "velocity": velocity, "skin": cfg["drag"]["skin_dp"] * cfg["bed"]["d_p"],
            "cell": [float(c) for c in cell[:2]], "intruder": intruder,   # Lx, Ly, as drag.py's meta.json
            "boundary": boundary, "lid": lid}
    deck = [
        "# generated by liggghts/deck.py: do not edit, regenerate",
        "atom_style granular", "atom_modify map array", "boundary p p f", "newton off",
        "communicate single vel yes", "units si", "",
        "read_data data.bed",
        *_physics(cfg, law, info),
        f"run {settle}" if settle else "# no settle phase",
        "reset_timestep 0",  # drive rows at steps k * steps_per_row, as the YADE rows
        *_drive(info, FORCE_FILE),
    ]
    with open(os.path.join(out_dir, "in.drag"), "w") as fh:
        fh.write("\n".join(deck) + "\n")
    return info


def _physics(cfg, law, info):
    """Everything a fresh start and a restart share: law, mesh, fixes, outputs."""
    model, settings, props = law_block(cfg, law)
    x0 = info["x0"]
    sphere = info.get("intruder", "mesh") == "sphere"
    lid = info.get("lid")
    # with the lid the bottom layer alone is frozen; the lid is one body, integrated by fix rigid
    # alone (after the added force that loads it), along z alone
    held = "fbot" if lid else "fixed"
    lid_fixes = ([f"fix lidload ftop addforce 0.0 0.0 {lid['force_each']!r}", "group integ subtract all ftop",
                  "fix integr integ nve/sphere", "fix lid ftop rigid single force * off off on torque * off off off"]
                 if lid else ["fix integr all nve/sphere"])
    if sphere:   # the atom: its force summed before the freeze zeroes it; frozen with the layers
        body = ["group intr type 3", "fix fint intr setforce NULL NULL NULL",
                f"fix grav all gravity {cfg['gravity']!r} vector 0.0 0.0 -1.0", "",
                f"group frozen union {held} intr", "fix frz frozen freeze", *lid_fixes, ""]
        force = ["variable Fx equal f_fint[1]", "variable Fy equal f_fint[2]", "variable Fz equal f_fint[3]",
                 "variable Tx equal 0.0", "variable Ty equal 0.0", "variable Tz equal 0.0"]
    else:
        body = [f"fix grav all gravity {cfg['gravity']!r} vector 0.0 0.0 -1.0",
                f"fix cad all mesh/surface/stress file {info['stl']} type 3 "
                "move %r %r %r reference_point %r %r %r" % (tuple(float(v) for v in x0) * 2),
                f"fix walls all wall/gran {model} mesh n_meshes 1 meshes cad{settings}", "",
                f"fix frz {held} freeze", *lid_fixes, ""]
        force = ["variable Fx equal f_cad[1]", "variable Fy equal f_cad[2]", "variable Fz equal f_cad[3]",
                 "variable Tx equal f_cad[4]", "variable Ty equal f_cad[5]", "variable Tz equal f_cad[6]"]
    return [
        f"neighbor {info['skin']!r} bin", "neigh_modify delay 0", "",
        *(["hard_particles yes"] if law != "matched" else []),
        *props,
        f"pair_style gran {model}{settings}", "pair_coeff * *", f"timestep {info['dt']!r}", "",
        # the box: the z force the bed exerts on each fixed layer (split at the intruder's start
        # plane, the cell's middle), summed by setforce NULL (which changes nothing) before gravity
        # and the mesh add theirs and freeze zeroes it. Groups are in the restart file; defining
        # them again adds the same atoms.
        "group free type 1", "group fixed type 2",
        f"region upper block INF INF INF INF {float(x0[2])!r} INF units box", "group upper region upper",
        "group ftop intersect fixed upper", "group fbot subtract fixed ftop",
        "fix ftop ftop setforce NULL NULL NULL", "fix fbot fbot setforce NULL NULL NULL",
        *body,
        "compute ke free ke", "compute rke free erotate/sphere",
        *force,
        "variable KE equal c_ke+c_rke",
        "variable Ftop equal f_ftop[3]", "variable Fbot equal -f_fbot[3]",   # up on the top, down on the bottom
        *([f"variable Zlid equal xcm(ftop,z)-{lid['z0']!r}"] if lid else []),     # the lid's rise
        f"thermo {max(info['steps_per_row'], 1)}", "thermo_style custom step atoms v_Fx cpu",
        "thermo_modify lost error norm no", "",
    ]


def _drive(info, force_file):
    n_rec = info["steps_per_row"]
    v = info["velocity"]
    return [
        f"velocity intr set {v!r} 0.0 0.0 units box" if info.get("intruder", "mesh") == "sphere"
        else f"fix mv all move/mesh mesh cad linear {v!r} 0.0 0.0",
        *([f"restart {info['restart_every']} drive.*.restart"] if info["restart_every"] else []),
        # every step of each interval is averaged, as force.csv of the YADE runs
        f"fix fout all ave/time 1 {n_rec} {n_rec} v_Fx v_Fy v_Fz v_Tx v_Ty v_Tz v_KE v_Ftop v_Fbot"
        + (" v_Zlid" if info.get("lid") else "") + f" file {force_file}",
        f"run {info['drive_steps']} upto",
    ]


def resume(cfg, info, out_dir, restart_file):
    """Write in.resume into out_dir: read restart_file (a drive.<step>.restart of this run) and drive on
    to the run's last step; the rows go to force.<step>.txt. Returns that file's name."""
    step = int(os.path.basename(restart_file).split(".")[1])
    force_file = f"force.{step}.txt"
    deck = [
        "# generated by liggghts/deck.py: do not edit, regenerate",
        "atom_modify map array",
        f"read_restart {os.path.basename(restart_file)}",
        "newton off", "communicate single vel yes",   # not carried by the restart file
        *_physics(cfg, info["law"], info),
        *_drive(info, force_file),
    ]
    with open(os.path.join(out_dir, "in.resume"), "w") as fh:
        fh.write("\n".join(deck) + "\n")
    return force_file
