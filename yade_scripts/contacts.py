"""The intruder's contact with the bed: one small strategy per drag.intruder_contact mode.

    single   one contact per sphere against the true surface (dragcore.intruder_contact), the default
    sphere   the intruder as one YADE sphere body of radius D/2 (YADE's own law; sphere shapes only)
    facets   raw YADE facets, a measurement mode (2-9x too many contacts, docs/intruder-contact.md)
    none     the bed alone, for benchmarks: no sphere removed, the proxy collides with nothing

Every mode moves a "proxy" sphere with the intruder (drag.py makes it from proxy()). In the single
mode it has zero stiffness and only lists the spheres near the intruder through YADE's collider; in
the sphere mode it is the intruder. drag.py's step() asks forces() for the intruder's force, torque
and contact count and does the bookkeeping common to all modes.
"""
import math

import numpy as np
from yade import wrapper

from dragcore.intruder_contact import NO_CONTACTS, SurfaceContact, surface_law
from yade_scripts.common import O, law_material, rolling_alpha

FACET_SUM_EVERY = 10  # raw-facet mode: Python sum over thousands of facets, every 10th step only


def matched_intruder_material(cfg):
    # here, not in common.py: common.py is bed code (dragcore.bedfile.BED_CODE), and a change there retires every kept bed
    """CohFrictMat of a sphere-body intruder (radius R = D/2) under the matched law, against grains of
    E_i r_i = kn (drag.py): CohFrictMat's harmonic kn = 2 X kn / (X + kn) with X = E R is the mesh's
    kn_wall when X = kn kn_wall / (2 kn - kn_wall), ks = (ks/kn) kn_wall, and the harmonic alphaKr
    gives LIGGGHTS' epsd kr = 2.25 kn_wall mu_r^2 R*^2 of the pair (R* = r R / (r + R)). The rolling cap
    is min(etaRoll_i r_i, etaRoll R) = mu_r r / 2 Fn (the grain's side), LIGGGHTS' mu_r R* Fn: 0.6 x
    it at d_p 4 mm, D 20 mm; a measured limit of the piece, not matched."""
    m, mt = cfg["material"], cfg["derived"]["matched"]
    kn, knw = mt["kn"], mt["kn_wall"]
    if not knw < 2 * kn:
        raise ValueError(f"kn_wall = {knw:g} >= 2 kn = {2 * kn:g}: no intruder modulus gives it (allowed kn_wall < 2 kn)")
    R, r = 0.5 * cfg["derived"]["D"], 0.5 * cfg["bed"]["d_p"]
    X = kn * knw / (2 * kn - knw)
    a_g = rolling_alpha(cfg, r, r)
    rstar = r * R / (r + R)
    a_t = 2.25 * m["rolling_friction"] ** 2 * rstar ** 2 / (r * R * m["ks_over_kn"])
    a_i = a_t * a_g / (2 * a_g - a_t)
    return wrapper.CohFrictMat(young=X / R, poisson=m["ks_over_kn"], density=m["density"],
                               frictionAngle=math.atan(m["friction"]), isCohesive=False, momentRotationLaw=True,
                               etaRoll=m["rolling_friction"], alphaKr=a_i, alphaKtw=0.0, label="intruder")


class IntruderContact:
    """What every mode answers; the flags default to the single mode's values."""
    removes_spheres = True   # the spheres the intruder overlaps are taken out before the first step
    facets_collide = False   # facet bodies are drawn in the console; they collide only in "facets"
    proxy_collides = True    # the proxy meets the bed's spheres (its collision mask)
    runs_per_step = True     # drag.py's per-step PyRunner is needed
    proxy_listing_only = False  # the proxy only lists neighbours (a box: no contact computed with it)
    work_every = 1           # steps that one force sample stands for (the intruder's work)
    surface = None           # the single contact's SurfaceContact, for meta.json, benchmarks and probes

    def __init__(self, run):
        self.run = run

    def contacts(self, xi):
        """The intruder's contacts now, for field snapshots: (points relative to xi, outward normals,
        forces on the intruder, sphere body ids, sliding flags, ages in s); none in a mode that does not say."""
        return NO_CONTACTS

    def proxy(self, cfg, law_name, r_bound):
        """(material, radius) of the sphere that moves with the intruder: zero stiffness, radius
        R_max + r_max + skin, so that the collider lists every sphere that may reach the surface."""
        m = cfg["material"]
        if law_name == "mindlin":
            pm = wrapper.FrictMat(young=0.0, poisson=0.0, density=m["density"], frictionAngle=0.0, label="proxy")
        else:
            pm = wrapper.CohFrictMat(young=0.0, poisson=0.0, density=m["density"], frictionAngle=0.0,
                                     isCohesive=False, momentRotationLaw=False, label="proxy")
        return pm, r_bound + cfg["derived"]["r_max"] + self.run.skin

    def attach(self, tris):
        """Called once the bodies exist (run.proxy, run.radius)."""

    def forces(self, xi, vi, sample, driven):
        """(F, T, contacts, sample) on the intruder at centroid xi and velocity vi, or None when this
        step is not summed; `sample` says whether the contact count was measured this step."""
        raise NotImplementedError

    def checkpoint_state(self):
        return None

    def restore(self, state):
        pass

    def meta(self):
        return None

    def bench_info(self):
        return {"pairs": None, "rebuilds": None}


class SingleSurface(IntruderContact):
    """One contact per sphere and surface patch (dragcore.intruder_contact.SurfaceContact); YADE's
    collider lists the candidates through the proxy, SurfaceContact keeps the neighbour list."""
    proxy_listing_only = True

    def attach(self, tris):
        run, cfg = self.run, self.run.cfg
        law = surface_law(cfg, run.law_name)
        # every sphere, fixed ones too (a large shape may reach a fixed layer; YADE's own contacts would)
        self.surface = SurfaceContact(tris, dict(run.radius), law, run.cell, run.skin,
                                      reach_limit=0.5 * (cfg["derived"]["r_max"] + run.skin))
        self.surface.kernel = run.a.contact_kernel
        if self.surface.kernel == "c":
            from dragcore import surface_kernel
            try:
                surface_kernel.library()   # compiled now, so that a missing compiler stops the run before it starts
            except RuntimeError as e:
                raise SystemExit(f"error: {e}") from None
        self._near = None   # the listed sphere ids, set at each rebuild
        self._state_of = {}  # body id -> its State

    def _near_ids(self):
        proxy = self.run.proxy
        # the box proxy's pairs are potential (bounds overlap): withBodyAll lists them, intrs() would not
        others = (i.id2 if i.id1 == proxy else i.id1 for i in O.interactions.withBodyAll(proxy))
        return [j for j in others if j in self.surface.radius_of]

    def forces(self, xi, vi, sample, driven):
        sc = self.surface
        # the bound on any unlisted sphere's approach: the fastest body's speed plus the intruder's
        # (NewtonIntegrator.maxVelocitySq is the last step's, hence SurfaceContact's half-gap limit)
        sc.advance((math.sqrt(O.engines[-1].maxVelocitySq) + abs(vi[0])) * O.dt)
        if self._near is None or sc.stale(self._rel):
            ids = self._near_ids()
            # a body's State is looked up once per run (O.bodies[i].state costs ~20 us): live views
            cache = self._state_of
            sts = [cache[i] if i in cache else cache.setdefault(i, O.bodies[i].state) for i in ids]
            pos = np.array([(p[0], p[1], p[2]) for p in (st.pos for st in sts)]).reshape(-1, 3)
            sc.watch(ids, pos, xi, self.run.proxy_r)
            self._near = sc.near.tolist()
            self._states = [cache[i] for i in self._near]
            self._active = [(k, self._states[k]) for k in np.nonzero(sc.pair_count > 0)[0]]
        # minieigen's Vector3: indexing is ~7x cheaper than tuple(); addF takes a plain list
        pos = np.array([(p[0], p[1], p[2]) for p in (st.pos for st in self._states)]).reshape(-1, 3)
        self._rel = sc.minimum_image(pos - xi)
        vel = np.zeros_like(self._rel); w = np.zeros_like(self._rel)
        for k, st in self._active:   # only spheres with candidate triangles can touch
            u, o = st.vel, st.angVel
            vel[k] = (u[0], u[1], u[2]); w[k] = (o[0], o[1], o[2])
        idx, Fk, Tk, Fint, Tint = sc.forces(self._rel, vel, w, vi, O.dt)
        near = self._near
        for k, f, t in zip(idx.tolist(), Fk.tolist(), Tk.tolist()):
            O.forces.addF(near[k], f); O.forces.addT(near[k], t)
        return Fint, Tint, sc.contacts_last, sample

    def contacts(self, xi):
        return self.surface.contacts_now()

    def checkpoint_state(self):
        return self.surface   # the spring histories and counters travel with it

    def restore(self, state):
        self.surface = state
        self.surface.kernel = self.run.a.contact_kernel   # this leg's kernel (the springs convert)
        self._near = None     # rebuilt at the next step from the loaded positions
        self._state_of = {}   # the loaded scene's bodies

    def meta(self):
        s = self.surface
        return {"rebuilds": s.rebuilds, "missed": s.missed, "multi_patch_contact_steps": s.multi_patch,
                "dropped_pairs": s.dropped_pairs, "max_overlap": s.max_overlap}

    def bench_info(self):
        return {"pairs": int(self.surface.pair_tri.size), "rebuilds": self.surface.rebuilds}


class SphereBody(IntruderContact):
    """The intruder as a YADE sphere body of radius D/2 under the bed's own law."""

    def proxy(self, cfg, law_name, r_bound):
        if law_name == "matched":   # the cross-check's law: the mesh's kn_wall, kt_wall for the pair
            return matched_intruder_material(cfg), cfg["derived"]["R_eq"]
        pm = law_material(cfg, law=law_name)
        if law_name != "mindlin":
            pm.alphaKr = rolling_alpha(cfg, 0.5 * cfg["bed"]["d_p"], cfg["derived"]["R_eq"])  # EPSD kr of the pair
        return pm, cfg["derived"]["R_eq"]

    def forces(self, xi, vi, sample, driven):
        p = self.run.proxy
        F = np.array(O.forces.f(p)); T = np.array(O.forces.t(p))
        nc = sum(1 for i in O.bodies[p].intrs() if i.isReal and i.phys.normalForce.norm() > 0) \
            if sample and driven else 0
        return F, T, nc, sample

    def contacts(self, xi):
        # YADE's law applies -(Fn + Fs) to id1 and its opposite to id2; the normal points id1 -> id2
        p, mu = self.run.proxy, self.run.cfg["material"]["friction"]
        pts, nrm, frc, ids, slide, age = [], [], [], [], [], []
        for i in O.bodies[p].intrs():
            if not i.isReal or i.phys.normalForce.squaredNorm() == 0.0:
                continue
            sign = 1.0 if i.id1 == p else -1.0
            f = -(i.phys.normalForce + i.phys.shearForce) * sign
            n = i.geom.normal * sign
            c = i.geom.contactPoint
            pts.append((c[0] - xi[0], c[1] - xi[1], c[2] - xi[2])); nrm.append((n[0], n[1], n[2]))
            frc.append((f[0], f[1], f[2])); ids.append(i.id2 if i.id1 == p else i.id1)
            slide.append(i.phys.shearForce.norm() >= (1 - 1e-9) * mu * i.phys.normalForce.norm())
            age.append((O.iter - i.iterMadeReal) * O.dt)   # since the spheres touched (the pair made real)
        if not ids:
            return NO_CONTACTS
        return (np.array(pts), np.array(nrm), np.array(frc), np.array(ids, int), np.array(slide, bool), np.array(age))


class RawFacets(IntruderContact):
    """YADE's own facet contacts, summed every FACET_SUM_EVERY steps (force.csv's "steps" column then
    counts samples)."""
    facets_collide = True
    work_every = FACET_SUM_EVERY

    def forces(self, xi, vi, sample, driven):
        if O.iter % FACET_SUM_EVERY:
            return None
        F = np.zeros(3); T = np.zeros(3); nc = 0
        for f in self.run.facets:
            ff = np.array(O.forces.f(f))
            F += ff
            T += np.cross(np.array(O.bodies[f].state.pos) - xi, ff) + np.array(O.forces.t(f))
            nc += sum(1 for i in O.bodies[f].intrs() if i.isReal)
        return F, T, nc, True


class BedOnly(IntruderContact):
    """No intruder: the bed's own cost (benchmarks)."""
    removes_spheres = False
    proxy_collides = False
    runs_per_step = False


MODES = {"single": SingleSurface, "sphere": SphereBody, "facets": RawFacets, "none": BedOnly}
