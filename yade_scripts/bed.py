"""The shared granular bed: pour, compress at p along z, fix top and bottom layers, save.

Headless:  python3 yade_scripts/batch.py -jN yade_scripts/bed.py CONFIG.json OUT_DIR
           (make and the studies run it so: no network port; `yade -jN -n -x` runs the same scene
           with YADE's Python prompt and XML-RPC servers open)
Console:   yade yade_scripts/bed.py CONFIG.json OUT_DIR   (scene built; call prepare() to run)

Stages (docs/bed.md):
  1. pour    a seeded, jittered lattice of d_p +- psd spheres over a facet floor, in a cell periodic
             in x and y (and in z, made tall enough not to matter), under gravity;
  2. compact a facet plate servo-controlled to sigma_zz = p, at the preparation
             friction and stiffness, until the steady state (stress, unbalanced force,
             kinetic energy all within the profile's thresholds);
  3. stiffen if material.young > bed.prep_young: double E (every contact rescaled, dt
             scaled by 1/sqrt 2) until reached, then set the final friction and settle again;
  4. fix     spheres within bed.fixed_layer_dp of the floor and of the plate are fixed;
             the file gets positions, radii and the fixed flag (dragcore/bedfile.py).
Outputs: OUT_DIR/bed.txt, OUT_DIR/bed_summary.json (profiles of phi and sigma_zz).
"""
import math
import os
import sys
import time

# YADE execs the script (__file__ is not ours): the root from argv, the one path entry the scenes need
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0]))))
import numpy as np  # Debian's numpy (YADE's own)
from yade import utils, wrapper
from yade.minieigenHP import Vector3

from dragcore import bedfile
from dragcore.files import write_json_atomic
from dragcore.progress import Progress
from yade_scripts.common import O, critical_time, headless, law_functors, law_material, load_config, provenance

TILES = 4  # floor/plate facet tiles per side: a facet's bound must stay under half the cell


def _tiles(Lx, Ly, z, mat):
    fs = []
    for i in range(TILES):
        for j in range(TILES):
            x0, x1 = Lx * i / TILES, Lx * (i + 1) / TILES
            y0, y1 = Ly * j / TILES, Ly * (j + 1) / TILES
            a, b, c, d = Vector3(x0, y0, z), Vector3(x1, y0, z), Vector3(x1, y1, z), Vector3(x0, y1, z)
            fs += [utils.facet([a, b, c], fixed=True, material=mat), utils.facet([a, c, d], fixed=True, material=mat)]
    return fs


def n_spheres(cfg):
    """Sphere count that fills the final bed at the target phi (uniform diameters d_p(1 +- w))."""
    b = cfg["bed"]
    Lx, Ly, Lz = cfg["derived"]["cell"]
    return bedfile.sphere_count(b["phi"], Lx * Ly * Lz, b["d_p"], b["psd_halfwidth"])


def build_scene(cfg):
    """Pour stage scene. Returns a dict of handles used by prepare()."""
    b, d = cfg["bed"], cfg["derived"]
    Lx, Ly, H = d["cell"]
    d_p, r_max = b["d_p"], d["r_max"]
    O.reset()
    O.periodic = True
    N = n_spheres(cfg)
    z_floor = 2 * r_max
    # seeded jittered lattice (spacing 1.05 d_max): a dense start, so the pour falls a short way
    rng = np.random.default_rng(b["seed"])
    nx, ny = int(Lx / (2.1 * r_max)), int(Ly / (2.1 * r_max))
    if nx < 1 or ny < 1:
        sys.exit(f"error: bed footprint {Lx} x {Ly} m is smaller than one sphere")
    ax, ay, az = Lx / nx, Ly / ny, 2.1 * r_max
    layers = int(math.ceil(N / (nx * ny)))
    H0 = layers * az
    O.cell.setBox(Lx, Ly, z_floor + H0 + 8 * d_p + H)  # tall: no contact through the z period
    # compressed under the runs' own law (drag.law): the stress a fixed-volume bed keeps is its law's
    mat = O.materials.append(law_material(cfg, young=b["prep_young"], friction=b["prep_friction"]))
    sites = [(i, j, k) for k in range(layers) for j in range(ny) for i in range(nx)][:N]
    radii = 0.5 * d_p * (1 + b["psd_halfwidth"] * rng.uniform(-1, 1, N))
    jitter = rng.uniform(-1, 1, (N, 2)) * 0.5 * (min(ax, ay) - 2 * r_max)
    sp = [(((i + 0.5) * ax + jitter[n, 0], (j + 0.5) * ay + jitter[n, 1], z_floor + (k + 0.5) * az), float(radii[n]))
          for n, (i, j, k) in enumerate(sites)]
    sphere_ids = [O.bodies.append(utils.sphere(c, r, material=mat)) for c, r in sp]
    for i, v in zip(sphere_ids, rng.normal(0, 0.1, (N, 3))):  # seeded random velocities: no crystal
        O.bodies[i].state.vel = Vector3(*v)
    floor = O.bodies.append(_tiles(Lx, Ly, z_floor, mat))
    plate = O.bodies.append(_tiles(Lx, Ly, z_floor + H0 + 4 * r_max, mat))  # clear of the lattice
    O.engines = [
        wrapper.ForceResetter(),
        wrapper.InsertionSortCollider([wrapper.Bo1_Sphere_Aabb(), wrapper.Bo1_Facet_Aabb()], label="collider"),
        wrapper.InteractionLoop(
            [wrapper.Ig2_Sphere_Sphere_ScGeom6D(), wrapper.Ig2_Facet_Sphere_ScGeom6D()],
            *law_functors(cfg)),
        wrapper.PyRunner(iterPeriod=1, initRun=True, command="_bed_plate.step()", label="plate"),
        wrapper.NewtonIntegrator(damping=b["prep_damping"], gravity=(0, 0, -cfg["gravity"]), label="newton"),
    ]
    O.dt = b["prep_dt_fraction"] * critical_time(cfg, b["prep_young"])
    h = {"spheres": sphere_ids, "floor": floor, "plate": plate, "z_floor": z_floor, "young": b["prep_young"],
         "mat": mat, "N": N, "solid_volume": float(sum(4 / 3 * math.pi * r ** 3 for _, r in sp))}
    h["plate_ctl"] = Plate(h, cfg)
    import builtins  # PyRunner runs a string in YADE's global namespace: the plate is named there
    builtins._bed_plate = h["plate_ctl"]
    return h


# ---------------------------------------------------------------------------- measurements
def plate_z(h):
    return O.bodies[h["plate"][0]].state.pos[2]


def plate_stress(h, cfg):
    Lx, Ly, _ = cfg["derived"]["cell"]
    return sum(O.forces.f(i)[2] for i in h["plate"]) / (Lx * Ly)


def move_plate(h, z):
    for i in h["plate"]:
        p = O.bodies[i].state.pos
        O.bodies[i].state.pos = Vector3(p[0], p[1], z)


def set_plate_velocity(h, vz):
    for i in h["plate"]:
        O.bodies[i].state.vel = Vector3(0, 0, vz)


def state_arrays(h):
    P = np.array([tuple(O.bodies[i].state.pos) for i in h["spheres"]])
    R = np.array([O.bodies[i].shape.radius for i in h["spheres"]])
    return P, R


def slab_volume(zc, r, a, b):
    """Volume of spheres (centres zc, radii r) inside the slab a < z < b (exact)."""
    lo = np.clip(a - zc, -r, r)
    hi = np.clip(b - zc, -r, r)
    return np.pi * (r * r * (hi - lo) - (hi ** 3 - lo ** 3) / 3.0)


def kinetic_relative(h, cfg):
    d_p, rho = cfg["bed"]["d_p"], cfg["material"]["density"]
    m = rho * math.pi / 6 * d_p ** 3
    return utils.kineticEnergy() / (h["N"] * m * max(cfg["gravity"], 1e-9) * d_p)


def profiles(h, cfg, z0, z1):
    """phi(z) and sigma_zz(z) in slabs of one d_p between z0 and z1; coordination; max overlap."""
    Lx, Ly, _ = cfg["derived"]["cell"]
    d_p = cfg["bed"]["d_p"]
    P, R = state_arrays(h)
    nsl = max(1, int(round((z1 - z0) / d_p)))
    edges = np.linspace(z0, z1, nsl + 1)
    phi = [float(slab_volume(P[:, 2], R, a, b).sum() / (Lx * Ly * (b - a))) for a, b in zip(edges[:-1], edges[1:])]
    sig = np.zeros(nsl)
    ncont = np.zeros(len(h["spheres"]))
    first = h["spheres"][0]
    max_ov = 0.0
    for i in O.interactions:
        if not i.isReal or i.id1 >= first + len(h["spheres"]) or i.id2 >= first + len(h["spheres"]):
            continue  # facet contacts: not sphere-sphere
        f = i.phys.normalForce + i.phys.shearForce
        if i.phys.normalForce.norm() <= 0:
            continue
        ncont[i.id1 - first] += 1
        ncont[i.id2 - first] += 1
        max_ov = max(max_ov, i.geom.penetrationDepth)
        zc = i.geom.contactPoint[2]
        k = int((zc - z0) / d_p)
        if 0 <= k < nsl:
            # Love-Weber: sigma_zz = (1/V) sum f_z l_z over contacts in the slab, l = branch vector
            l = O.cell.shearPt(O.bodies[i.id2].state.pos) - O.bodies[i.id1].state.pos + O.cell.hSize * i.cellDist
            sig[k] += abs(f[2] * l[2]) / (Lx * Ly * d_p)
    return edges, phi, sig.tolist(), ncont, max_ov


# ---------------------------------------------------------------------------- stages
class Plate:
    """The loading plate as a heavy lid: a virtual mass M (the bed's own mass) driven by
    (F_bed - p A), with the same Cundall damping as the spheres. Called every step by a
    PyRunner after the InteractionLoop; it converges like the bed does, without a gain to tune."""

    def __init__(self, h, cfg):
        b = cfg["bed"]
        Lx, Ly, _ = cfg["derived"]["cell"]
        self.h, self.target = h, b["pressure"] * Lx * Ly
        self.mass = sum(O.bodies[i].state.mass for i in h["spheres"])
        self.damping = b["prep_damping"]
        self.v = 0.0
        self.active = False

    def step(self):
        if not self.active:
            return
        F = sum(O.forces.f(i)[2] for i in self.h["plate"])
        f = F - self.target
        if self.v * f > 0:  # Cundall: damp the net force when it drives the motion
            f *= 1 - self.damping
        else:
            f *= 1 + self.damping
        self.v += O.dt * f / self.mass
        set_plate_velocity(self.h, self.v)


COMPACT_RELAX = 10.0  # the low-friction compaction keeps creeping: it ends at 10x looser thresholds


def servo_run(h, cfg, label, max_steps, chunk=100, relax=1.0):
    """Run with the plate loading the bed at p until the steady state; returns (steps, converged).

    Steady: |sigma - p|/p < pressure_tolerance, unbalanced < relax * unbalanced_max and
    KE < relax * kinetic_max, on 10 consecutive checks."""
    b = cfg["bed"]
    p = b["pressure"]
    Lx, Ly, H = cfg["derived"]["cell"]
    prog = Progress(f"bed {label}", known_end=False)
    h["plate_ctl"].active = True
    steps = 0
    ok_count = 0
    while steps < max_steps:
        O.run(chunk, True)
        steps += chunk
        sig = plate_stress(h, cfg)
        err = (sig - p) / p
        height = plate_z(h) - h["z_floor"]
        phi_bulk = h["solid_volume"] / (Lx * Ly * height)
        unb = utils.unbalancedForce()
        ke = kinetic_relative(h, cfg)
        steady = abs(err) < b["pressure_tolerance"] and unb < relax * b["unbalanced_max"] and ke < relax * b["kinetic_max"]
        ok_count = ok_count + 1 if steady else 0
        prog(steps / max_steps, f"sigma_zz {sig:8.1f} Pa  phi~{phi_bulk:.3f}  height {height / b['d_p']:5.2f} d_p  "
             f"unbalanced {unb:.3g}  KE {ke:.2g}  (step limit {max_steps})", force=ok_count >= 10)
        if ok_count >= 10:  # steady over 10 consecutive checks
            return steps, True
    return steps, False


def pour(h, cfg, max_steps, chunk=200):
    """Let the cloud settle under gravity without the plate, then bring the plate down onto it."""
    b = cfg["bed"]
    prog = Progress("bed pour", known_end=False)
    steps = 0
    while steps < max_steps:
        O.run(chunk, True)
        steps += chunk
        ke = kinetic_relative(h, cfg)
        prog(steps / max_steps, f"KE {ke:.3g} (settled below {100 * b['kinetic_max']:.3g})")
        if steps > 20 * chunk and ke < 100 * b["kinetic_max"]:
            break
    tops = np.array([O.bodies[i].state.pos[2] + O.bodies[i].shape.radius for i in h["spheres"]])
    move_plate(h, float(tops.max()) + 0.05 * b["d_p"])
    return steps


def stiffen(h, cfg):
    """Double E until material.young, rescaling every contact, then settle (once per doubling)."""
    target = cfg["material"]["young"]
    if cfg["drag"]["law"] == "mindlin" and h["young"] < target * (1 - 1e-12):
        # Mindlin recomputes kn, ks from kno, kso every step: rescaling contacts would not stiffen it
        sys.exit(f"error: bed.prep_young = {h['young']:g} Pa < material.young = {target:g} Pa: stiffening is "
                 "implemented for drag.law cohfrict only (allowed for mindlin: bed.prep_young = material.young)")
    while h["young"] < target * (1 - 1e-12):
        f = min(2.0, target / h["young"])
        for i in O.interactions:
            if i.isReal:
                i.phys.kn *= f
                i.phys.ks *= f
                i.phys.kr *= f
        O.materials[h["mat"]].young *= f
        h["young"] *= f
        O.dt /= math.sqrt(f)
        print(f"[bed stiffen] E = {h['young']:.3g} Pa, dt = {O.dt:.3g} s", flush=True)
        servo_run(h, cfg, "stiffen", 20000)


def set_friction(h, mu):
    O.materials[h["mat"]].frictionAngle = math.atan(mu)
    for i in O.interactions:
        if i.isReal:
            i.phys.tangensOfFrictionAngle = mu


def prepare(cfg, h, out_dir):
    b = cfg["bed"]
    t0 = time.time()
    os.makedirs(out_dir, exist_ok=True)
    steps_p = pour(h, cfg, b["max_prep_steps"])
    steps_c, ok = servo_run(h, cfg, "compact", b["max_prep_steps"], relax=COMPACT_RELAX)
    if not ok:
        sys.exit(f"error: compaction did not reach the steady state in bed.max_prep_steps = {b['max_prep_steps']} steps")
    stiffen(h, cfg)
    set_friction(h, cfg["material"]["friction"])
    steps_s, ok = servo_run(h, cfg, "settle", b["max_prep_steps"])
    if not ok:
        sys.exit(f"error: the bed did not settle at the final friction in {b['max_prep_steps']} steps")
    z0, z1 = h["z_floor"], plate_z(h)
    fixed_t = b["fixed_layer_dp"] * b["d_p"]
    P, R = state_arrays(h)
    fixed = (P[:, 2] < z0 + fixed_t) | (P[:, 2] > z1 - fixed_t)
    edges, phi, sig, ncont, max_ov = profiles(h, cfg, z0, z1)
    Lx, Ly, _ = cfg["derived"]["cell"]
    interior = slab_volume(P[:, 2], R, z0 + fixed_t, z1 - fixed_t).sum() / (Lx * Ly * (z1 - z0 - 2 * fixed_t))
    summary = {
        "profile": cfg["profile"], "particles": int(len(R)), "fixed": int(fixed.sum()),
        "cell": [Lx, Ly, z0, z1], "height_dp": (z1 - z0) / b["d_p"],
        "phi_interior": float(interior), "phi_target": b["phi"],
        "sigma_zz_plate": plate_stress(h, cfg), "pressure_target": b["pressure"],
        "unbalanced": utils.unbalancedForce(), "kinetic_relative": kinetic_relative(h, cfg),
        "coordination_free": float(ncont[~fixed].mean()), "max_overlap_dp": max_ov / b["d_p"],
        "z_edges": edges.tolist(), "phi_profile": phi, "sigma_zz_profile": sig,
        "steps": {"pour": steps_p, "compact": steps_c, "settle": steps_s, "total": O.iter}, "dt_final": O.dt,
        "young_final": h["young"], "wall_time_s": time.time() - t0, "provenance": provenance(),
        # the code that built it: a kept bed is reused only by the same code (kept/bedseed.py)
        "bed_code": bedfile.bed_code_fingerprint(os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0])))),
    }
    problems = []
    if abs(interior - b["phi"]) > b["phi_tolerance"]:
        problems.append(f"interior phi = {interior:.4f}, target bed.phi = {b['phi']} +- {b['phi_tolerance']} "
                        f"(change bed.prep_friction = {b['prep_friction']} to move it)")
    if max_ov / b["d_p"] > b["overlap_max"]:
        problems.append(f"max overlap {max_ov / b['d_p']:.3g} d_p > bed.overlap_max = {b['overlap_max']}")
    summary["problems"] = problems
    write_json_atomic(os.path.join(out_dir, "bed_summary.json"), summary)
    if problems:
        sys.exit("error: bed rejected: " + "; ".join(problems))
    spheres = [(x % Lx, y % Ly, z, r, f) for (x, y, z), r, f in zip(P, R, fixed)]
    bedfile.write_bed(os.path.join(out_dir, "bed.txt"), (Lx, Ly, z0, z1), spheres, cfg["profile"])
    print(f"[bed] wrote {out_dir}/bed.txt: {len(R)} spheres ({int(fixed.sum())} fixed), phi_interior {interior:.4f}, "
          f"sigma_zz {summary['sigma_zz_plate']:.1f} Pa, {O.iter} steps, {summary['wall_time_s']:.0f} s", flush=True)
    return summary


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: yade [-jN] [-n -x] yade_scripts/bed.py CONFIG.json OUT_DIR")
    CFG = load_config(sys.argv[1])
    OUT = sys.argv[2]
    HANDLES = build_scene(CFG)
    if headless():
        prepare(CFG, HANDLES, OUT)
    else:
        print("bed scene built (pour stage). Run everything with: prepare(CFG, HANDLES, OUT)")
