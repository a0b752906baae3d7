"""One drag run: a rigid intruder pushed along +x at constant velocity through the shared bed.

Headless:  python3 yade_scripts/batch.py -jN yade_scripts/drag.py CONFIG.json BED.txt SHAPE.stl VELOCITY OUT_DIR [options]
           (make and the studies run it so: no network port; `yade -jN -n -x` runs the same scene
           with YADE's Python prompt and XML-RPC servers open)
Console:   yade yade_scripts/drag.py CONFIG.json BED.txt SHAPE.stl VELOCITY OUT_DIR
           (scene built and ready to step: O.step(), O.run(); RUN.finish() writes the results)
Options:   --contact single|facets|sphere|none   override drag.intruder_contact (facets = raw YADE
                                            facets, sphere = one YADE sphere body of radius D/2,
                                            none = the bed alone, for benchmarks)
           --x0-dp X                        start x of the centroid in d_p (drag.start_x_dp)
           --shift-dp S                     shift the bed along x by S d_p (periodic; realisations)
           --shift-y-dp S                   shift the bed along y by S d_p (periodic; realisations)
           --law cohfrict|mindlin|matched   override drag.law (the bed must have been compressed
                                            under the same law); matched = the cross-check's law (docs/validation.md):
                                            constant kn, kt as LIGGGHTS hooke/stiffness, EPSD
                                            rolling with LIGGGHTS' R*, the mesh a flat wall
           --bench-steps N                  benchmark: drive N steps with YADE's timing on and write
                                            OUT_DIR/bench.json (cost, engine breakdown, memory) only;
                                            no force.csv/meta.json (not a result)
           --bench-profile                  with --bench-steps: also a Python profile of the intruder
                                            step (OUT_DIR/bench_profile.txt; slows the run)
           --settle-steps N                 override drag.settle_steps
           --contact-kernel c|numpy         the single contact's step compiled (c, the default) or in
                                            numpy (the reference: the same numbers, slower)
           --engine-timing                  YADE's per-engine timing on while driven: meta.json's
                                            row_cost gains each engine's seconds per row (diagnosis)

The intruder's contact is one strategy per mode (yade_scripts/contacts.py); the default is
dragcore/intruder_contact.py's single contact per sphere against the true surface, with a
zero-stiffness "proxy" sphere of radius R_max + r_max + skin moving with the intruder so that
YADE's collider lists the spheres near it. This file builds the scene and does what every mode
shares: drive, records, watchdogs, checkpoints. Results (docs/runs.md): OUT_DIR/force.csv (window
averages over every step of each record interval) and OUT_DIR/meta.json, both
written under temporary names and renamed; meta.json last, so its presence
means the run is complete.

Checkpoints (drag.checkpoint_s > 0): while driven, every checkpoint_s wall seconds (at a record
row) the run writes OUT_DIR/checkpoint/ (YADE's scene, the Python side: rows so far, the single
contact's spring history, counters), swapped in atomically. The same command started again on a
killed run resumes from it; a checkpoint of another config, bed, shape or velocity is discarded.
The finished run removes it.
"""
import argparse
import hashlib
import json
import math
import os
import pickle
import shutil
import sys
import time

# YADE execs the script (__file__ is not ours): the root from argv, the one path entry the scenes need
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0]))))
import numpy as np  # Debian's numpy (YADE's own)
from yade import _utils, utils, wrapper
from yade.minieigenHP import Vector3

from dragcore import bedfile
from dragcore.bands import for_velocity
from dragcore.files import write_json_atomic
from dragcore.intruder_contact import overlapping, read_ascii_stl
from dragcore.progress import Progress
from dragcore.steady import BOX_COLUMNS, FORCE_COLUMNS, box_window_means, steady_mean
from yade_scripts.common import O, bed_material, headless, law_functors, law_material, load_config, provenance
from yade_scripts.contacts import MODES

V_MAX = 100.0  # m/s: allowed velocity range is (0, V_MAX]
# Collision masks. YADE pairs two bodies when their masks share a bit, except bodies of equal
# masks sharing a bit with avoidSelfInteractionMask (AVOID_SELF): free spheres meet every sphere,
# facets and the proxy; fixed spheres meet all but fixed spheres (two fixed spheres exert forces
# that move nothing: 13 % of quick's pairs, computed every step for nothing); facets never meet
# facets (the candidate pairs would triple the cost, solver notes) nor the proxy.
MASK_SPHERE, MASK_FIXED, MASK_FACET, MASK_PROXY = 0b0101, 0b1101, 0b0011, 0b0100
AVOID_SELF = 0b1010
# bookkeeping that needs no per-step value (bed kinetic energy, the sphere body's contact count,
# the top layer's height and phi_bed) is sampled every SAMPLE_EVERY steps; the forces (the
# intruder's, the layers') are summed every step
SAMPLE_EVERY = 10
# watchdog: the bed's kinetic energy can only come from the intruder's work (and the little elastic
# energy of a bed at rest); far more than that, or a non-finite force, is an unstable integration
ENERGY_WATCHDOG = 10.0




# the Python side of a driven run that a checkpoint carries (YADE's scene carries the rest)
PY_STATE = ("phase", "t_drive", "acc", "acc_n", "acc_s", "acc_c", "acc_ke", "acc_box", "rows", "next_record", "vtk_at", "fields_at",
            "work", "ke0", "iter0", "end_iter", "wall_before", "drive_wall_before", "resumed", "row_cost")


def parse(argv):
    ap = argparse.ArgumentParser(prog="drag.py")
    ap.add_argument("config"); ap.add_argument("bed"); ap.add_argument("stl")
    ap.add_argument("velocity"); ap.add_argument("out")
    ap.add_argument("--contact", choices=["single", "facets", "sphere", "none"])
    ap.add_argument("--x0-dp", type=float)
    ap.add_argument("--shift-dp", type=float, default=0.0)
    ap.add_argument("--shift-y-dp", type=float, default=0.0)
    ap.add_argument("--law", choices=["cohfrict", "mindlin", "matched"])
    ap.add_argument("--bench-steps", type=int)
    ap.add_argument("--settle-steps", type=int)
    ap.add_argument("--bench-profile", action="store_true")
    ap.add_argument("--fields-every-D", type=float, default=0.0)
    ap.add_argument("--contact-kernel", choices=["c", "numpy"], default="c")
    ap.add_argument("--engine-timing", action="store_true")
    a = ap.parse_args(argv)
    if not (math.isfinite(a.fields_every_D) and 0 <= a.fields_every_D <= 10):
        sys.exit(f"error: --fields-every-D {a.fields_every_D!r} is out of range (allowed: 0 < x <= 10 D; 0 = no field snapshots)")
    try:
        a.velocity = float(a.velocity)
    except ValueError:
        sys.exit(f"error: velocity {a.velocity!r} is not a number (allowed: 0 < v <= {V_MAX} m/s)")
    if not (math.isfinite(a.velocity) and 0 < a.velocity <= V_MAX):
        sys.exit(f"error: velocity {a.velocity!r} m/s is out of range (allowed: 0 < v <= {V_MAX} m/s)")
    for k in ("bench_steps", "settle_steps"):
        n = getattr(a, k)
        if n is not None and not (n >= (1 if k == "bench_steps" else 0)):
            sys.exit(f"error: --{k.replace('_', '-')} {n} is out of range (allowed: an integer >= {1 if k == 'bench_steps' else 0})")
    if not os.path.isfile(a.stl):
        sys.exit(f"error: intruder STL {a.stl!r} does not exist (build it with `make shapes`)")
    return a


def peak_rss_mib():
    """This process's peak resident memory (VmHWM; getrusage's ru_maxrss read the same 912 MiB for
    every run here, whatever the bed)."""
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


class DragRun:
    """Scene and bookkeeping of one run. build() makes the scene; run() drives it to the end."""

    def __init__(self, cfg, args):
        self.cfg, self.a = cfg, args
        self.contact = args.contact or cfg["drag"]["intruder_contact"]
        self.law_name = args.law or cfg["drag"]["law"]
        if self.law_name == "matched" and self.contact not in ("single", "sphere"):
            sys.exit(f"error: --law matched needs --contact single or sphere (got {self.contact!r})")
        self.mode = MODES[self.contact](self)   # the intruder's contact (yade_scripts/contacts.py)
        self.v = args.velocity
        d = cfg["derived"]
        self.D, self.dt = d["D"], d["dt"]
        self.travel, self.window = d["travel"], d["window"]
        # start-up ramp (drag.ramp_D; 0 = impulsive, the paper's constant velocity): its duration
        self.ramp_t = 2.0 * cfg["drag"]["ramp_D"] * self.D / self.v
        self.interval = d["record_interval"]
        self.out = args.out

    # ------------------------------------------------------------------------- scene
    def build(self):
        cfg, a = self.cfg, self.a
        d_p = cfg["bed"]["d_p"]
        try:
            (Lx, Ly, z0, z1), spheres = bedfile.read_bed(a.bed)
        except bedfile.BedFileError as e:
            sys.exit(f"error: {e}")
        self.cell = (Lx, Ly)
        tris = read_ascii_stl(a.stl)
        sidecar = os.path.splitext(a.stl)[0] + ".json"
        self.shape_info = json.load(open(sidecar)) if os.path.isfile(sidecar) else None
        x0 = (a.x0_dp if a.x0_dp is not None else cfg["drag"]["start_x_dp"]) * d_p
        self.x0 = np.array([x0, 0.5 * Ly, 0.5 * (z0 + z1) + cfg["drag"].get("start_dz_dp", 0.0) * d_p])
        pos = np.array([s[:3] for s in spheres]).reshape(-1, 3)
        pos[:, 0] = (pos[:, 0] + a.shift_dp * d_p) % Lx
        pos[:, 1] = (pos[:, 1] + a.shift_y_dp * d_p) % Ly
        rad = np.array([s[3] for s in spheres])
        fixed = np.array([s[4] for s in spheres], bool)
        # remove the spheres the intruder overlaps (before the first step: no erase in a live periodic scene)
        rel = pos - self.x0
        rel[:, :2] -= np.array([Lx, Ly]) * np.round(rel[:, :2] / np.array([Lx, Ly]))
        gone = overlapping(tris, rel, rad) if self.mode.removes_spheres else np.zeros(len(rad), bool)
        self.removed = int(gone.sum())
        if np.any(gone & fixed):
            sys.exit(f"error: the intruder overlaps {int((gone & fixed).sum())} fixed spheres: the bed is too thin for it")
        O.reset()
        O.periodic = True
        O.cell.setBox(Lx, Ly, z1 + 4 * d_p)
        mat = O.materials.append(law_material(cfg, law=self.law_name))
        keep = np.nonzero(~gone)[0]
        self.sphere_ids = []
        # drag.boundary "lid": the top fixed layer is one rigid body free along z only, loaded by
        # p Lx Ly (a measured alternative to the paper's fixed layers: the bed may dilate);
        # "pistons": each top-layer sphere free along z alone and loaded by its share of p Lx Ly, so
        # the pressure is held locally, not by a rigid body over the whole footprint; "free": no top
        # layer, the bed held by gravity alone (the limit without the confining pressure); "layer":
        # each top-layer sphere free in every direction and loaded by its share, the layer's spheres
        # touching each other and the bed (a granular top layer under local loads, not a brush)
        lid = cfg["drag"]["boundary"] in ("lid", "pistons", "layer")
        granular_top = cfg["drag"]["boundary"] == "layer"
        top = fixed & (pos[:, 2] > 0.5 * (z0 + z1))
        if cfg["drag"]["boundary"] == "free":
            keep = keep[~top[keep]]
        lid_ids = []
        self.top_ids, self.bottom_ids = [], []
        for k in keep:
            b = utils.sphere(tuple(pos[k]), float(rad[k]), material=self._sphere_material(mat, rad[k]),
                             fixed=bool(fixed[k]) and not (lid and top[k]),
                             mask=MASK_FIXED if fixed[k] and not (granular_top and top[k]) else MASK_SPHERE)
            self.sphere_ids.append(O.bodies.append(b))
            if fixed[k]:
                (self.top_ids if top[k] else self.bottom_ids).append(self.sphere_ids[-1])
            if lid and top[k]:
                lid_ids.append(self.sphere_ids[-1])
        self.free_ids = [i for i, k in zip(self.sphere_ids, keep) if not fixed[k]]
        self._box_geometry(pos, rad, fixed, top, keep, tris, Lx * Ly)
        self.lid = None
        self.pistons, self.piston_force = [], None
        if cfg["drag"]["boundary"] in ("pistons", "layer"):
            # the same inertia in all as the lid's (drag.lid_mass times the free bed's mass), shared
            # equally; each piston's weight stays its own sphere's, as the lid's. A layer sphere
            # rotates too: its moment of inertia follows its mass.
            self.pistons = list(lid_ids)
            m_each = cfg["drag"]["lid_mass"] * sum(O.bodies[i].state.mass for i in self.free_ids) / len(lid_ids)
            load = cfg["bed"]["pressure"] * Lx * Ly / len(lid_ids)
            self.piston_force, self.piston_z0 = {}, {}
            for i in lid_ids:
                st = O.bodies[i].state
                st.blockedDOFs = "" if granular_top else "xyXYZ"
                own = st.mass
                st.mass = m_each
                st.inertia = st.inertia * (m_each / own)
                self.piston_force[i] = Vector3(0, 0, -load + (m_each - own) * cfg["gravity"])
                O.forces.setPermF(i, self.piston_force[i])
                self.piston_z0[i] = st.pos[2]
            # their sum, once: the same float the per-step sum in this order gave, without a Python
            # loop over the layer every step
            self.piston_load_z = sum(f[2] for f in self.piston_force.values())
        elif lid:
            self.lid = O.bodies.clump(lid_ids)
            st = O.bodies[self.lid].state
            st.blockedDOFs = "xyXYZ"
            # the lid's inertia is drag.lid_mass times the free bed's mass (paper.yaml: 1, as bed.py's
            # plate; a lid as light as its own spheres was launched by the start-up shock of the jammed
            # ci bed; quick-held: 0.1, since a heavy lid resists the dilation by its inertia,
            # docs/pressure-held.md). Its weight stays its own spheres': the permanent force takes back
            # the weight the changed mass would add or remove under gravity.
            m_own = self.lid_own_mass = st.mass
            st.mass = cfg["drag"]["lid_mass"] * sum(O.bodies[i].state.mass for i in self.free_ids)
            self.lid_force = Vector3(0, 0, -cfg["bed"]["pressure"] * Lx * Ly + (st.mass - m_own) * cfg["gravity"])
            O.forces.setPermF(self.lid, self.lid_force)
            self.lid_z0 = st.pos[2]
        self.radius = {i: float(rad[k]) for i, k in zip(self.sphere_ids, keep)}
        r_bound = float(np.linalg.norm(tris.reshape(-1, 3), axis=1).max())
        self.skin = cfg["drag"]["skin_dp"] * d_p
        pm, self.proxy_r = self.mode.proxy(cfg, self.law_name, r_bound)
        pmat = O.materials.append(pm)
        mask = MASK_PROXY if self.mode.proxy_collides else 0
        if self.mode.proxy_listing_only:
            # a box has no Ig2 functor with a sphere here: its pairs stay potential (listed by the
            # collider, no geometry, physics or law each step); its bound is the sphere's, a cube
            self.proxy = O.bodies.append(utils.box(tuple(self.x0), (self.proxy_r,) * 3, material=pmat, fixed=True,
                                                   wire=True, mask=mask))
        else:
            self.proxy = O.bodies.append(utils.sphere(tuple(self.x0), self.proxy_r, material=pmat, fixed=True,
                                                      wire=True, mask=mask))
        self.facets = []
        if self.mode.facets_collide or not headless():
            # facet bodies: the contact surface in "facets" mode, the picture otherwise
            fs = [utils.facet([Vector3(*(self.x0 + v)) for v in t], fixed=True, material=mat) for t in tris]
            for f in fs:
                f.groupMask = MASK_FACET
                if not self.mode.facets_collide:
                    f.bounded = False  # display only: no collision, no cost in the collider
            self.facets = list(O.bodies.append(fs))
        self.mode.attach(tris)
        O.engines = [
            wrapper.ForceResetter(),
            wrapper.InsertionSortCollider([wrapper.Bo1_Sphere_Aabb(), wrapper.Bo1_Facet_Aabb(), wrapper.Bo1_Box_Aabb()],
                                          # the proxy can span half the cell
                                          avoidSelfInteractionMask=AVOID_SELF, allowBiggerThanPeriod=True,
                                          verletDist=cfg["drag"]["verlet_dist_dp"] * d_p, label="collider"),
            wrapper.InteractionLoop(
                [wrapper.Ig2_Sphere_Sphere_ScGeom6D(), wrapper.Ig2_Facet_Sphere_ScGeom6D()],
                *law_functors(cfg, law=self.law_name)),
            wrapper.PyRunner(iterPeriod=1, initRun=True, command="_drag_run.step()", label="intruder",
                             dead=not self.mode.runs_per_step),
            wrapper.NewtonIntegrator(damping=cfg["drag"]["settle_damping"], gravity=(0, 0, -cfg["gravity"]),
                                     label="newton"),
        ]
        # PyRunner executes a string in YADE's global namespace: that is the one place this run is named
        import builtins
        builtins._drag_run = self
        O.dt = self.dt
        self.phase = "settle"
        self.t_drive = None
        self.acc = np.zeros(9); self.acc_n = 0; self.acc_s = 0; self.acc_c = 0; self.acc_ke = 0.0
        self.acc_box = np.zeros(4)   # BOX_COLUMNS but the momentum, which is the row end's
        self.rows = []
        self.row_cost = []   # per row: wall s of its steps, of them in step(), interactions, real ones
        self.step_s = 0.0
        self.next_record = self.interval
        self.vtk_at = sorted(x * self.D for x in cfg["drag"]["vtk_at_D"])  # snapshots for ParaView
        # field snapshots (--fields-every-D): evenly through the steady window, its ends included
        self.fields_at = []
        if self.a.fields_every_D > 0:
            w0, w1 = self.window
            n = int(math.floor((w1 - w0) / (self.a.fields_every_D * self.D) + 1e-9))
            self.fields_at = [w0 + k * self.a.fields_every_D * self.D for k in range(n + 1)]
        self.tris = tris
        self.wall0 = None
        self.failed = None
        self.checkpoint_s = cfg["drag"]["checkpoint_s"]
        self.want_checkpoint = False
        self.done = False
        self.wall_before = self.drive_wall_before = 0.0   # wall time of earlier legs of a resumed run
        self.resumed = 0
        # energy scale of a bed at rest: lifting every sphere by one diameter
        self.ke_scale = sum(O.bodies[i].state.mass for i in self.free_ids) * 9.81 * d_p  # Earth g even if gravity is off
        return self

    def _box_geometry(self, pos, rad, fixed, top, keep, tris, area):
        """What the box records need: the layers' centre planes (H0 apart) and the solid volume
        between them (the free spheres, half of each layer sphere, the intruder), so that the bed's
        mean solid fraction is phi_bed = V / (A (H0 + lid rise))."""
        vol = 4.0 / 3.0 * math.pi * rad[keep] ** 3
        fk, tk = fixed[keep], top[keep]
        z = pos[keep, 2]
        bottom = fk & ~tk
        z_top = z[fk & tk].mean() if np.any(fk & tk) else float("nan")
        self.box_h0 = z_top - z[bottom].mean()
        v_int = abs(float(np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum())) / 6.0
        self.box_volume = float(vol[~fk].sum() + 0.5 * vol[fk].sum()) + (v_int if self.mode.removes_spheres else 0.0)
        self.box_area = area

    def box_sample(self, geometry=True):
        """(lid rise m, F_top N, F_bottom N, phi_bed) now: the top layer's rise, the z force the bed
        exerts on the top layer (upwards) and on the bottom layer (downwards), the mean solid
        fraction between the layers' centre planes (rise and phi_bed NaN unless `geometry`). The
        forces are summed (in C++) over the layer spheres, which meet no fixed sphere (masks): they
        are the bed's, and the intruder's where it touches a layer."""
        F_bottom = -_utils.sumForces(self.bottom_ids, Vector3(0, 0, 1))
        if not self.top_ids:     # free surface: no top layer, no height
            return float("nan"), 0.0, F_bottom, float("nan")
        F_top = _utils.sumForces(self.top_ids, Vector3(0, 0, 1))
        if self.pistons:
            # the permanent loads are part of each piston's force: the bed's push is the rest
            F_top -= self.piston_load_z
        if not geometry:
            return float("nan"), F_top, F_bottom, float("nan")
        rise = self.top_rise()
        return rise, F_top, F_bottom, self.box_volume / (self.box_area * (self.box_h0 + rise))

    def top_rise(self):
        """The top layer's rise (m): the lid's, the pistons' (or layer spheres') mean, 0 with a fixed layer."""
        if self.pistons:
            return float(np.mean([O.bodies[i].state.pos[2] - self.piston_z0[i] for i in self.pistons]))
        return 0.0 if self.lid is None else O.bodies[self.lid].state.pos[2] - self.lid_z0

    def bed_momentum_z(self):
        """The free bed's z momentum. YADE's momentum() counts a clump and its members, both moving
        with the lid: their share is taken out."""
        pz = _utils.momentum()[2]
        if self.lid is not None:
            st = O.bodies[self.lid].state
            pz -= (st.mass + self.lid_own_mass) * st.vel[2]
        for i in self.pistons:
            pz -= O.bodies[i].state.mass * O.bodies[i].state.vel[2]
        return pz

    @property
    def surface(self):
        """The single contact's SurfaceContact (None in the other modes)."""
        return self.mode.surface

    def _sphere_material(self, shared, r):
        """The bed's material; under the matched law one per sphere, E_i = kn / r_i, so that
        CohFrictMat's kn = 2 E1 r1 E2 r2 / (E1 r1 + E2 r2) is the same kn for every pair (and
        ks = (ks/kn) kn), as LIGGGHTS hooke/stiffness; etaRoll = mu_r / 2 makes the rolling cap
        mu_r min(r1, r2) / 2 Fn, LIGGGHTS' mu_r R* Fn for equal radii (within 5 % over the spread)."""
        if self.law_name != "matched":
            return shared
        mt = bed_material(self.cfg, young=self.cfg["derived"]["matched"]["kn"] / float(r))
        mt.etaRoll = 0.5 * self.cfg["material"]["rolling_friction"]
        return O.materials.append(mt)

    # ------------------------------------------------------------------------- per step
    def travelled(self):
        """The intruder's displacement since the drive began: v t, or with a start-up ramp (drag.ramp_D)
        the speed rising linearly in time over ramp_t = 2 ramp_D D / v, then v."""
        s = O.time - self.t_drive
        if s < self.ramp_t:
            return 0.5 * self.v * s * s / self.ramp_t
        return self.v * (s - 0.5 * self.ramp_t)

    def drive_speed(self):
        s = O.time - self.t_drive
        return self.v * s / self.ramp_t if s < self.ramp_t else self.v

    def intruder_x(self):
        return self.x0 + (np.array([self.travelled(), 0, 0]) if self.t_drive is not None else 0.0)

    def set_velocity(self, v):
        for i in [self.proxy] + self.facets:
            O.bodies[i].state.vel = Vector3(v, 0, 0)

    def step(self):
        """Called by the PyRunner after the InteractionLoop: intruder forces, bookkeeping (timed: the
        row's share of the step that is this Python, not YADE's C++)."""
        t0 = time.perf_counter()
        try:
            self._step()
        finally:
            self.step_s += time.perf_counter() - t0

    def _step(self):
        xi = self.intruder_x()
        u = self.drive_speed() if self.phase == "drive" else 0.0
        if self.phase == "drive" and self.ramp_t and O.time - self.t_drive < self.ramp_t + 2 * O.dt:
            self.set_velocity(u)   # the bodies' speed (the collider's proxy, raw facets) follows the ramp
        vi = np.array([u, 0, 0])
        sample = self.acc_n % SAMPLE_EVERY == 0  # the first step of every row is sampled
        got = self.mode.forces(xi, vi, sample, self.phase == "drive")
        if got is None:   # a step this mode does not sum (raw facets: every FACET_SUM_EVERY-th only)
            return
        F, T, nc, sample = got
        self._last_F = F
        if not np.all(np.isfinite(F)):
            return self.abort(f"non-finite intruder force {F.tolist()} at step {O.iter}")
        if self.phase != "drive":
            if O.iter % SAMPLE_EVERY == 0:
                ke = utils.kineticEnergy()
                if not math.isfinite(ke) or ke > ENERGY_WATCHDOG * self.ke_scale:
                    self.abort(f"bed kinetic energy {ke:.3g} J at step {O.iter} of the settle (intruder at rest) exceeds "
                               f"{ENERGY_WATCHDOG:g} N m g d_p = {ENERGY_WATCHDOG * self.ke_scale:.3g} J: {self._dt_text()}")
            return
        self.acc[:3] += F; self.acc[3:6] += T; self.acc_n += 1
        # the layers' forces every step, as the intruder's: their row mean is an impulse; the top
        # layer's height and phi_bed (slow, and a Python loop over a granular layer) at the samples
        b = self.box_sample(sample)
        self.acc_box[1] += b[1]; self.acc_box[2] += b[2]
        # the intruder's work on the bed (drag times its travel; a sample may stand for several steps)
        self.work += -F[0] * u * O.dt * self.mode.work_every
        if sample:
            ke = utils.kineticEnergy()
            bound = ENERGY_WATCHDOG * (self.ke0 + max(self.work, 0.0) + self.ke_scale)
            if not math.isfinite(ke) or ke > bound:
                return self.abort(f"bed kinetic energy {ke:.3g} J at step {O.iter} exceeds {ENERGY_WATCHDOG:g}x the "
                                  f"intruder's work ({self.work:.3g} J) plus the start's ({self.ke0:.3g} J) and "
                                  f"N m g d_p ({self.ke_scale:.3g} J): {self._dt_text()}")
            self.acc_s += 1; self.acc_c += nc; self.acc_ke += ke; self.acc_box[0] += b[0]; self.acc_box[3] += b[3]
        x = self.travelled()
        # snapshots before the row: the last row pauses the scene, and the run's end must not
        # race a file still being written from this step
        while self.vtk_at and x >= self.vtk_at[0] - 1e-12:
            self.write_vtk(self.vtk_at.pop(0), xi)
        if self.fields_at and x >= self.fields_at[0] - 1e-12:
            self.fields_at.pop(0)
            from yade_scripts import snapshots
            d = os.path.join(self.out, "fields")
            os.makedirs(d, exist_ok=True)
            snapshots.write(os.path.join(d, f"snap-{int(round(1000 * x / self.D)):05d}.npz"), self, xi, x, u, F)
        if x >= self.next_record - 1e-12:
            n, ns = self.acc_n, self.acc_s
            Fm, Tm = self.acc[:3] / n, self.acc[3:6] / n
            # contacts and KE_bed: means over the row's samples (every SAMPLE_EVERY steps)
            self.rows.append([O.time - self.t_drive, x, -Fm[0], *Fm, *Tm, self.acc_c / ns, self.acc_ke / ns, n,
                              self.acc_box[0] / ns, self.acc_box[1] / n, self.acc_box[2] / n, self.acc_box[3] / ns,
                              self.bed_momentum_z()])
            self.csv.write(",".join("%.9g" % v for v in self.rows[-1]) + "\n"); self.csv.flush()
            now = time.time()
            self.row_cost.append([now - self.row_wall, self.step_s, len(O.interactions), O.interactions.countReal()])
            if self.a.engine_timing:   # each engine's seconds in this row (YADE's timing, ns)
                t_now = [e.execTime for e in O.engines]
                self.row_cost[-1] += [1e-9 * (b - a) for a, b in zip(self.engine_s, t_now)]
                self.engine_s = t_now
            self.row_wall, self.step_s = now, 0.0
            self.acc[:] = 0; self.acc_n = 0; self.acc_s = 0; self.acc_c = 0; self.acc_ke = 0.0; self.acc_box[:] = 0
            self.next_record += self.interval
            self.progress(min(x / self.travel, 1.0), f"x {x / self.D:5.2f} D  F_d {-Fm[0]:9.4g} N  contacts {self.rows[-1][9]:5.1f}")
            if x >= self.travel - 1e-12:
                self.done = True
                O.pause()
            elif self.checkpoint_s and time.time() - self.last_checkpoint > self.checkpoint_s:
                self.want_checkpoint = True   # written by run() once this step is complete
                O.pause()

    def profiled_step(self):
        self._prof.enable()
        try:
            self.step()
        finally:
            self._prof.disable()

    def write_vtk(self, x_at, xi):
        """OUT/vtk/bed-spheres-<k>.vtk (YADE's VTKExporter: radius, velocity, fixed) and
        intruder-<k>.vtk (the mesh where it is), k = the displacement in D x 1000, for ParaView."""
        from yade import export
        d = os.path.join(self.out, "vtk")
        os.makedirs(d, exist_ok=True)
        k = int(round(1000 * x_at / self.D))
        export.VTKExporter(os.path.join(d, "bed")).exportSpheres(
            ids=self.sphere_ids, what={"vel": "b.state.vel", "fixed": "0 if b.dynamic else 1"}, numLabel=k)
        pts = (self.tris + xi).reshape(-1, 3)
        with open(os.path.join(d, f"intruder-{k:05d}.vtk"), "w") as fh:
            fh.write(f"# vtk DataFile Version 3.0\nintruder at x = {x_at:.6g} m\nASCII\nDATASET POLYDATA\n")
            fh.write(f"POINTS {len(pts)} double\n" + "\n".join("%.9g %.9g %.9g" % tuple(p) for p in pts) + "\n")
            n = len(self.tris)
            fh.write(f"POLYGONS {n} {4 * n}\n" + "\n".join(f"3 {3 * i} {3 * i + 1} {3 * i + 2}" for i in range(n)) + "\n")
        print(f"[drag] VTK snapshot at x = {x_at / self.D:.3g} D in {d}", flush=True)

    # ------------------------------------------------------------------------- phases
    def start_leg(self):
        """The clocks of a driven leg (the drive's start, or a resume): wall, the row's cost record
        and, with --engine-timing, YADE's per-engine timing."""
        self.wall0 = self.last_checkpoint = self.row_wall = time.time()
        self.step_s = 0.0
        if self.a.engine_timing:
            O.timingEnabled = True
            self.engine_s = [e.execTime for e in O.engines]

    def start_drive(self):
        O.engines[-1].damping = 0.0  # no numerical damping while the intruder is driven
        self.phase = "drive"
        self.t_drive = O.time
        self.set_velocity(self.drive_speed())
        os.makedirs(self.out, exist_ok=True)
        self.csv = open(os.path.join(self.out, "force.csv.part"), "w")
        self.csv.write(",".join(FORCE_COLUMNS + BOX_COLUMNS) + "\n")
        self.progress = Progress(f"drag v={self.v:g}")
        self.start_leg()
        self.iter0 = O.iter
        self.end_iter = O.iter + int(math.ceil((self.travel + 0.5 * self.v * self.ramp_t) / (self.v * O.dt))) + 10
        self.work, self.ke0 = 0.0, utils.kineticEnergy()

    # ------------------------------------------------------------------------- checkpoints
    def fingerprint(self):
        """What a checkpoint must share with this run to be resumed: config, bed, shape, velocity, options."""
        a = self.a
        keys = {"bed": os.path.abspath(a.bed), "stl": os.path.abspath(a.stl), "v": self.v,
                "contact": self.contact, "law": self.law_name, "x0_dp": a.x0_dp, "shift": [a.shift_dp, a.shift_y_dp],
                "settle": self.settle_steps()}
        keys["config"] = {k: v for k, v in self.cfg.items() if k != "drag"}
        keys["drag"] = {k: v for k, v in self.cfg["drag"].items() if k not in ("checkpoint_s", "threads")}
        return hashlib.sha1(json.dumps(keys, sort_keys=True, default=str).encode()).hexdigest()

    def checkpoint_dir(self):
        return os.path.join(self.out, "checkpoint")

    def save_checkpoint(self):
        """OUT/checkpoint/: scene.yade.gz, python.pickle, checkpoint.json (written last: the marker)."""
        t0 = time.time()
        d = self.checkpoint_dir()
        tmp, old = d + ".part", d + ".old"
        shutil.rmtree(tmp, ignore_errors=True)
        os.makedirs(tmp)
        O.save(os.path.join(tmp, "scene.yade.gz"))
        state = {k: getattr(self, k) for k in PY_STATE}
        state["wall_before"] = self.wall_before + (time.time() - self.wall_t0)
        state["drive_wall_before"] = self.drive_wall_before + (time.time() - self.wall0)
        state["contact"] = self.mode.checkpoint_state()
        with open(os.path.join(tmp, "python.pickle"), "wb") as fh:
            pickle.dump(state, fh, protocol=pickle.HIGHEST_PROTOCOL)
        x = self.travelled()
        write_json_atomic(os.path.join(tmp, "checkpoint.json"),
                          {"fingerprint": self.fingerprint(), "iter": O.iter, "x": x, "rows": len(self.rows)})
        # swap: a kill at any point leaves checkpoint/ or checkpoint.old/ complete
        if os.path.isdir(d):
            shutil.rmtree(old, ignore_errors=True)
            os.rename(d, old)
        os.rename(tmp, d)
        shutil.rmtree(old, ignore_errors=True)
        self.last_checkpoint = time.time()
        self.want_checkpoint = False
        print(f"[drag] checkpoint at x = {x / self.D:.3f} D ({len(self.rows)} rows, {time.time() - t0:.1f} s) in {d}", flush=True)

    def remove_checkpoints(self):
        for d in (self.checkpoint_dir(), self.checkpoint_dir() + ".old", self.checkpoint_dir() + ".part"):
            shutil.rmtree(d, ignore_errors=True)

    def find_checkpoint(self):
        """A complete checkpoint of this very run, or None; one of another run is removed."""
        for d in (self.checkpoint_dir(), self.checkpoint_dir() + ".old"):
            marker = os.path.join(d, "checkpoint.json")
            if not os.path.isfile(marker):
                continue
            if json.load(open(marker))["fingerprint"] == self.fingerprint():
                return d
            print(f"[drag] {d} belongs to another config, bed, shape or velocity: discarded", flush=True)
            shutil.rmtree(d, ignore_errors=True)
        return None

    def resume(self, d):
        """Continue a killed run from checkpoint d: YADE's scene, then the Python side."""
        O.load(os.path.join(d, "scene.yade.gz"))
        with open(os.path.join(d, "python.pickle"), "rb") as fh:
            state = pickle.load(fh)
        for k in PY_STATE:
            if k in state:   # a checkpoint of older code lacks the later keys: they keep their built values
                setattr(self, k, state[k])
        self.mode.restore(state["contact"])
        self.resumed += 1
        self.dt = O.dt
        if self.lid is not None:     # the permanent force may not be part of the saved scene: set it again
            O.forces.setPermF(self.lid, self.lid_force)
        for i in self.pistons:
            O.forces.setPermF(i, self.piston_force[i])
        self.csv = open(os.path.join(self.out, "force.csv.part"), "w")   # the rows up to the checkpoint, again
        self.csv.write(",".join(FORCE_COLUMNS + BOX_COLUMNS) + "\n")
        for r in self.rows:
            self.csv.write(",".join("%.9g" % v for v in r) + "\n")
        self.csv.flush()
        self.progress = Progress(f"drag v={self.v:g}")
        self.start_leg()
        x = self.travelled()
        print(f"[drag] resumed from {d} at x = {x / self.D:.3f} D ({len(self.rows)} rows; resume {self.resumed})", flush=True)

    def _dt_text(self):
        return (f"the integration is unstable (dt = {O.dt:.3g} s = {O.dt / self.cfg['derived']['t_c']:.3g} "
                f"sqrt(m_min/kn_max); the config allows at most 0.3)")

    def abort(self, why):
        """Stop a blown-up run: pause; run() then exits non-zero with no force.csv or meta.json."""
        self.failed = why
        O.pause()

    def run(self):
        if self.a.bench_steps:
            return self.bench(self.a.bench_steps)
        self.provenance = provenance()   # the code this run (or this leg of a resumed run) started with
        self.wall_t0 = time.time()
        ck = self.find_checkpoint() if self.checkpoint_s else None
        if ck:
            self.resume(ck)
        else:
            settle = self.settle_steps()
            if settle:
                print(f"[drag] settling {settle} steps with the intruder at rest ({self.removed} spheres removed)", flush=True)
                O.run(settle, True)
                self.stop_if_failed()
            self.start_drive()
        while not self.done and O.iter < self.end_iter:
            O.run(self.end_iter - O.iter, True)
            self.stop_if_failed()
            if self.want_checkpoint and not self.done:
                self.save_checkpoint()
        self.finish(self.wall_before + time.time() - self.wall_t0)

    def stop_if_failed(self):
        if self.failed:
            if getattr(self, "csv", None):
                self.csv.close()
            self.remove_checkpoints()   # resuming would only meet the same blow-up
            print(f"error: the run is unstable and was stopped, no result written: {self.failed}", file=sys.stderr, flush=True)
            os._exit(3)   # not sys.exit: YADE's simulation thread would abort the interpreter's shutdown

    def settle_steps(self):
        return self.cfg["drag"]["settle_steps"] if self.a.settle_steps is None else self.a.settle_steps

    def lid_rise_dp(self):
        return None if self.lid is None and not self.pistons else self.top_rise() / self.cfg["bed"]["d_p"]

    def bench(self, n):
        """Benchmark: settle, drive n steps with YADE's timing on, write OUT/bench.json only."""
        from yade import timing
        O.run(self.settle_steps(), True)
        self.stop_if_failed()
        self.start_drive()
        if self.a.bench_profile:
            import cProfile
            self._prof = cProfile.Profile()
            O.engines[3].command = "_drag_run.profiled_step()"
        O.timingEnabled = True
        timing.reset()
        it0 = O.iter
        t0 = time.time()
        O.run(n, True)
        wall = time.time() - t0
        self.stop_if_failed()
        engines = []
        for e in O.engines:
            row = {"engine": e.label or type(e).__name__, "type": type(e).__name__, "s": e.execTime * 1e-9,
                   "count": e.execCount}
            engines.append(row)
        import contextlib
        import io
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            timing.stats()   # YADE's own table (per engine; per functor when YADE has detailed timing)
        if self.a.bench_profile:
            import pstats
            pbuf = io.StringIO()
            pstats.Stats(self._prof, stream=pbuf).sort_stats("tottime").print_stats(25)
            with open(os.path.join(self.out, "bench_profile.txt"), "w") as fh:
                fh.write(pbuf.getvalue())
        self.csv.close()
        os.remove(os.path.join(self.out, "force.csv.part"))  # a benchmark writes no result rows
        res = {"contact": self.contact, "law": self.law_name, "velocity": self.v, "threads": O.numThreads,
               "particles": len(self.sphere_ids), "steps": n, "wall_s": wall,
               "us_per_particle_step": 1e6 * wall / (n * len(self.sphere_ids)),
               "peak_rss_MiB": peak_rss_mib(),
               "engines": engines, "timing_stats": buf.getvalue(), "interactions": len(O.interactions),
               "interactions_real": O.interactions.countReal(),   # in contact; the rest are the collider's bound pairs
               # of those, made real during the driven steps (and still touching): the contacts that formed
               "interactions_made_real": sum(1 for i in O.interactions if i.isReal and i.iterMadeReal >= it0),
               "verlet_dist_dp": self.cfg["drag"]["verlet_dist_dp"], "dt": O.dt,
               "lid_rise_dp": self.lid_rise_dp(),
               # the box's state after the last step, and the intruder's force then
               "box": dict(zip(BOX_COLUMNS, (*self.box_sample(), self.bed_momentum_z()))),
               "F_intruder": [float(c) for c in getattr(self, "_last_F", np.zeros(3))],
               "collider_runs": O.engines[1].numAction if hasattr(O.engines[1], "numAction") else None,
               "mesh_faces": len(self.tris), **self.mode.bench_info(),
               "bed": self.a.bed, "stl": self.a.stl, "provenance": provenance()}
        write_json_atomic(os.path.join(self.out, "bench.json"), res)
        print(f"[bench] {self.contact}: {res['us_per_particle_step']:.3g} us/particle-step "
              f"({n} steps, {len(self.sphere_ids)} spheres, {O.numThreads} threads, {wall:.1f} s)", flush=True)
        return res

    def finish(self, wall=None):
        self.csv.close()
        rows = np.array(self.rows)
        if not len(rows) or rows[-1, 1] < self.travel * (1 - 1e-9):
            sys.exit(f"error: the run stopped at x = {rows[-1, 1] if len(rows) else 0:.4g} m of {self.travel:.4g} m")
        Fbar, se, nb = steady_mean(rows[:, 1], rows[:, 2], rows[:, 11], self.window)
        particle_steps = len(self.sphere_ids) * (O.iter - self.iter0)
        box = box_window_means(rows, self.window)
        drive_wall = self.drive_wall_before + time.time() - self.wall0
        meta = {
            "config": self.cfg, "shape": self.shape_info, "stl": self.a.stl, "bed": self.a.bed,
            "velocity": self.v, "contact": self.contact, "law": self.law_name, "shift_dp": self.a.shift_dp,
            "shift_y_dp": self.a.shift_y_dp, "provenance": getattr(self, "provenance", None) or provenance(),
            "particles": len(self.sphere_ids), "free": len(self.free_ids), "removed": self.removed,
            "dt": O.dt, "steps_driven": O.iter - self.iter0, "steps_total": O.iter,
            "wall_time_s": wall, "drive_wall_time_s": drive_wall,
            "us_per_particle_step": 1e6 * drive_wall / max(particle_steps, 1),
            "F_d_mean": Fbar, "F_d_stderr": se, "F_d_blocks": nb, "window": self.window, "travel": self.travel,
            "boundary": self.cfg["drag"]["boundary"], "box_window_means": box, "cell": list(self.cell),
            "fields_every_D": self.a.fields_every_D,
            "lid_rise_dp": self.lid_rise_dp(), "resumed_from_checkpoint": self.resumed,
            # the collider's proxy (the sphere body itself in `sphere` mode) as YADE moved it, against
            # the record's x (the imposed schedule): the schedule's kinematics as integrated
            "proxy_travel": float(O.bodies[self.proxy].state.pos[0] - self.x0[0]),
            "start_m": [float(c) for c in self.x0], "proxy_end_m": [float(c) for c in O.bodies[self.proxy].state.pos],
            "intruder_contact": self.mode.meta(),
            # per row: the wall time of its steps (a resumed leg's first row counts from the resume), the
            # part of it in the intruder's Python step, the interactions and the real ones after it:
            # where the cost goes along the travel
            "row_cost": {"columns": ["wall_s", "python_s", "interactions", "real"]
                         + ([f"engine_s:{e.label or type(e).__name__}" for e in O.engines] if self.a.engine_timing else []),
                         "rows": self.row_cost},
        }
        os.replace(os.path.join(self.out, "force.csv.part"), os.path.join(self.out, "force.csv"))
        write_json_atomic(os.path.join(self.out, "meta.json"), meta)
        self.remove_checkpoints()   # the run is complete: nothing to resume
        print(f"[drag] v = {self.v:g} m/s: F_d = {Fbar:.5g} +- {se:.2g} N over x in {self.window}; "
              f"{meta['steps_driven']} steps, {drive_wall:.0f} s, {meta['us_per_particle_step']:.3g} us/particle-step", flush=True)
        return meta


if __name__ == "__main__":
    ARGS = parse(sys.argv[1:])
    CFG = for_velocity(load_config(ARGS.config), ARGS.velocity)   # the run's velocity band, if the profile has bands
    RUN = DragRun(CFG, ARGS).build()
    if headless():
        RUN.run()
    else:
        print("drag scene built. Step with O.step() / O.run(); RUN.start_drive() starts the push, RUN.finish() writes results.")
