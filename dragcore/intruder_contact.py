"""One surface, one contact: spheres against the intruder's true triangulated surface.

YADE's own facet contacts make one contact per facet within reach, so a sphere
on a fine mesh feels 2-9x the force of one contact (docs/intruder-contact.md).
Here a sphere makes ONE contact per surface patch it touches (one on any flat
or convex region, two in a crease): at the patch's closest point of the
triangle mesh, with the normal force from that true overlap, one tangential
spring carried with its history, and one rolling spring. The law
is CohFrictMat's non-cohesive moment law (Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
incremental form, no twist), with the intruder as the second body of radius R_eq:

    kn = 2 E r R / (r + R)            (CohFrictMat's harmonic rule, R = D/2)
    ks = (ks/kn) kn,  |Fs| <= mu_s Fn
    kr = 2.25 kn mu_r^2 R*^2 (EPSD),  |M| <= mu_r r Fn,  R* = r R / (r + R)
    optional normal dashpot  Fn -= c vn  ("cohfrict" has none, like CohFrictPhys)

or, with law["model"] = "hertz" (drag.law mindlin), YADE's Law2_ScGeom_MindlinPhys_Mindlin:

    Fn = kno d^1.5 - 2 beta sqrt(m kn) vn,  kno = 4/3 E* sqrt(R*),  kn = 1.5 kno sqrt(d)
    ks = 8 G* sqrt(R* d) (incremental), |Fs| <= mu_s Fn, shear dashpot 2 beta sqrt(m ks) while sticking
    kr = krot (one constant), |M| <= mu_r (r + R)/2 Fn,  beta from e (Thornton et al. 2013, as YADE)

The intruder is rigid and translates without rotation, so the mesh is kept in
its own frame (centroid at the origin) and every sphere is seen through the
minimum image of the periodic x-y cell. Pure numpy on the spheres near the
intruder; the caller reads their state from YADE and applies the forces.

Search (exact): a neighbour list of spheres within (R_max + r + skin) of the
centroid and, per listed sphere, every triangle whose centroid lies within
r + skin + (largest triangle circumradius) of the sphere's centre, found in the
27 cells around it of a grid of triangle centroids (cells no smaller than that
reach; tests/test_performance.py checks the pairs against brute force). It is
rebuilt when any listed sphere has moved by skin/2 relative to the intruder,
so every triangle closer than r is always a candidate and the closest point
over the candidates is the closest point of the whole mesh.

Concave creases: a sphere touching two distinct patches of a rough surface
(the walls of a crease) gets one contact per patch, each at the patch's
deepest point with its own springs; `multi_patch` counts such extra
contact-steps. A flat or convex region, however finely meshed, is one patch.
"""
import math

import numpy as np


def read_ascii_stl(path):
    """Triangles (F, 3, 3) of an ASCII STL (what shapegen writes)."""
    verts = []
    with open(path) as fh:
        for line in fh:
            s = line.split()
            if s and s[0] == "vertex":
                verts.append((float(s[1]), float(s[2]), float(s[3])))
    if not verts or len(verts) % 3:
        raise ValueError(f"{path!r} is not an ASCII STL with whole triangles")
    return np.array(verts).reshape(-1, 3, 3)


def index_mesh(tris, decimals=12):
    """Shared vertices (V,3) and faces (F,3) from a triangle soup."""
    flat = np.round(tris.reshape(-1, 3), decimals)
    verts, inv = np.unique(flat, axis=0, return_inverse=True)
    return verts, inv.reshape(-1, 3)


def cross(u, v):
    """Row-wise cross product of (N,3) arrays (np.cross is several times slower at these sizes)."""
    return np.stack([u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1],
                     u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
                     u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]], axis=1)


def triangle_table(a, b, c):
    """Per-triangle constants of the closest-point test (F rows): a, ab, ac and the dot
    products ab.ab, ac.ac, ab.ac. Computed once per mesh (or per pair at a rebuild), so a
    step needs two dot products per pair instead of six."""
    ab, ac = b - a, c - a
    return {"a": a, "ab": ab, "ac": ac, "abab": np.einsum("ij,ij->i", ab, ab),
            "acac": np.einsum("ij,ij->i", ac, ac), "abac": np.einsum("ij,ij->i", ab, ac)}


def take_table(T, idx):
    return {k: v[idx] for k, v in T.items()}


def closest_point_table(p, T, interior=False):
    """Closest points q (N,3) on the triangles of table T (triangle_table) to points p (N,3).
    Ericson, RTCD 5.1.5, with bp = ap - ab and cp = ap - ac so that d3..d6 follow from d1, d2.

    With interior=True also returns a mask: q lies strictly inside its triangle (not on
    an edge or a vertex), i.e. p projects into the face."""
    a, ab, ac = T["a"], T["ab"], T["ac"]
    ap = p - a
    d1 = np.einsum("ij,ij->i", ab, ap); d2 = np.einsum("ij,ij->i", ac, ap)
    d3 = d1 - T["abab"]; d4 = d2 - T["abac"]
    d5 = d1 - T["abac"]; d6 = d2 - T["acac"]
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    with np.errstate(divide="ignore", invalid="ignore"):
        v = vb / denom
        w = vc / denom
    # barycentric (v along ab, w along ac): interior first, then edge and vertex regions,
    # from the most general to the most specific (later masks win, as in Ericson's order)
    with np.errstate(divide="ignore", invalid="ignore"):
        m = (vc <= 0) & (d1 >= 0) & (d3 <= 0)              # edge ab
        t = d1 / (d1 - d3); v = np.where(m, t, v); w = np.where(m, 0.0, w)
        m = (vb <= 0) & (d2 >= 0) & (d6 <= 0)              # edge ac
        t = d2 / (d2 - d6); v = np.where(m, 0.0, v); w = np.where(m, t, w)
        m = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)  # edge bc
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6)); v = np.where(m, 1.0 - t, v); w = np.where(m, t, w)
    m = (d1 <= 0) & (d2 <= 0); v = np.where(m, 0.0, v); w = np.where(m, 0.0, w)   # vertex a
    m = (d3 >= 0) & (d4 <= d3); v = np.where(m, 1.0, v); w = np.where(m, 0.0, w)  # vertex b
    m = (d6 >= 0) & (d5 <= d6); v = np.where(m, 0.0, v); w = np.where(m, 1.0, w)  # vertex c
    q = a + ab * v[:, None] + ac * w[:, None]
    if interior:
        return q, (va > 0) & (vb > 0) & (vc > 0)
    return q


def closest_point_on_triangles(p, a, b, c, interior=False):
    """Closest points q (N,3) on triangles (a,b,c) to points p (N,3) (see closest_point_table)."""
    return closest_point_table(p, triangle_table(a, b, c), interior)


PATCH_ANGLE = 45.0  # deg: triangles whose normals differ more belong to distinct patches (a crease)
MAX_PATCHES = 4     # patches per sphere; pairs beyond are counted in `dropped_pairs`
# (points, outward normals, forces on the intruder, sphere ids, sliding, ages in s) of no contact
NO_CONTACTS = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int), np.zeros(0, bool), np.zeros(0))


def surface_law(cfg, law_name):
    """SurfaceContact's law dict for drag.law `law_name` from the effective config: CohFrictMat's rule
    against the intruder as a sphere of R_eq; "matched" the cross-check's one kn_wall against a flat
    wall (R* = r, as LIGGGHTS' mesh); "mindlin" Hertz-Mindlin with the config's beta and krot."""
    m = cfg["material"]
    law = {"young": m["young"], "ks_over_kn": m["ks_over_kn"], "friction": m["friction"],
           "rolling_friction": m["rolling_friction"], "R_eq": cfg["derived"]["R_eq"], "density": m["density"],
           "beta": 0.0}
    if law_name == "matched":
        law.update(kn=cfg["derived"]["matched"]["kn_wall"], R_eq=None)
    elif law_name == "mindlin":
        # Hertz-Mindlin against the intruder as a sphere of R_eq, as YADE's own Mindlin law
        # would treat a sphere-body intruder
        law.update(model="hertz", poisson=m["poisson"], beta=cfg["derived"]["mindlin"]["beta"],
                   krot=cfg["derived"]["mindlin"]["krot"])
    return law


class SurfaceContact:
    """Single-contact sphere-intruder law on a rigid, translating triangle mesh.

    tris: (F,3,3) triangles in the intruder frame (m). radii: dict id -> r.
    law: dict with young, ks_over_kn, friction, rolling_friction, R_eq (None: the
    surface is a flat wall, R* = r, as in LIGGGHTS), optional constant `kn`
    (overrides the rule above) and optional damping ratio `beta` (0 = no dashpot). cell: (Lx, Ly) periodic.
    """

    calls = 0     # forces() calls, and the call at which each touching sphere's contact began:
    born = {}     # class defaults, so that a checkpoint pickled before they existed still loads
    # "c": the step in compiled C (surface_kernel.c, the same arithmetic); "numpy": this file's, the
    # reference. The C step keeps the springs as arrays (hist), numpy as a dict (state): either
    # converts the other's on its first step, so a run may resume under the other kernel
    kernel = "numpy"
    hist = None

    def __init__(self, tris, radii, law, cell, skin, reach_limit=None):
        self.verts, self.faces = index_mesh(np.asarray(tris, float))
        self.tri = self.verts[self.faces]  # (F,3,3)
        self.table = triangle_table(self.tri[:, 0], self.tri[:, 1], self.tri[:, 2])
        self.centroid = self.tri.mean(1)
        self.circ = float(np.linalg.norm(self.tri - self.centroid[:, None, :], axis=2).max())
        self.r_bound = float(np.linalg.norm(self.verts, axis=1).max())
        # triangle centroids binned on a grid of cells no smaller than the largest candidate
        # reach (r_max + skin + circumradius): a sphere's candidates lie in its 27 cells
        self.cell_h = max(radii.values(), default=0.0) + skin + self.circ
        keys = np.floor(self.centroid / self.cell_h).astype(int)
        order = np.lexsort(keys.T[::-1])
        ks, first = np.unique(keys[order], axis=0, return_index=True)
        self.bins = {tuple(k): np.sort(g) for k, g in zip(ks.tolist(), np.split(order, first[1:]))}
        self.law = law
        self.cell = np.array([cell[0], cell[1]], float)
        self.skin = skin
        self.radius_of = radii
        self.state = {}  # sphere id -> [(normal, Fs, M)] per patch contact of the last step
        self.near = np.zeros(0, int)
        self.rebuilds = 0
        self.missed = 0       # spheres found overlapping at a rebuild without being listed: must stay 0
        self.multi_patch = 0  # contact-steps that are a second (third...) patch of the same sphere
        self.dropped_pairs = 0
        self.contacts_last = 0
        self.max_overlap = 0.0
        # how far any sphere outside the list may have come towards the intruder since the last
        # rebuild, and the bound that forces the next one (half the proxy's margin r_max + skin)
        self.reach = 0.0
        self.reach_limit = 0.5 * (max(radii.values(), default=0.0) + skin) if reach_limit is None else reach_limit

    # -- geometry helpers --------------------------------------------------------------
    def minimum_image(self, rel):
        rel = np.array(rel, float)
        rel[:, :2] -= self.cell * np.round(rel[:, :2] / self.cell)
        return rel

    def rebuild(self, ids, pos, x_int):
        """Neighbour list from candidate sphere ids and their positions (N,3).

        Every candidate is kept and watched, also those beyond r_bound + r + skin: a sphere
        dropped from the list here could close that gap before a listed sphere has moved skin/2
        (a sphere pushed along with the intruder does not move relative to it). The caller
        passes every sphere that can reach the surface before its next rebuild (drag.py: the
        proxy's list, with the rebuild also forced once any sphere could have covered the
        proxy's margin)."""
        rel = self.minimum_image(np.asarray(pos) - x_int)
        r = np.array([self.radius_of[i] for i in ids])
        dist_c = np.linalg.norm(rel, axis=1)
        if self.near.size:
            listed = set(self.near.tolist())
            new = [k for k in np.nonzero(dist_c < self.r_bound + r)[0] if ids[k] not in listed]  # cheap bound
            if new:
                sk, tk = self._near_triangles(rel[new], r[new])   # every triangle closer than r is here
                dk = np.linalg.norm(rel[new][sk] - closest_point_table(rel[new][sk], take_table(self.table, tk)), axis=1)
                inside = np.zeros(len(new), bool)
                inside[sk[dk < r[new][sk]]] = True
                self.missed += int(inside.sum())
        self.near = np.asarray(ids)
        self.rel0 = rel
        self.r_near = r
        # candidate triangles per sphere: centroid within r + skin + circumradius, then only
        # those truly within r + skin (exact closest point), so each step tests few pairs
        ps, pt = self._near_triangles(rel, r + self.skin)
        if ps.size:
            d = np.linalg.norm(rel[ps] - closest_point_table(rel[ps], take_table(self.table, pt)), axis=1)
            keep = d < (r + self.skin)[ps]
            ps, pt = ps[keep], pt[keep]
        self.pair_sphere, self.pair_tri = ps, pt
        self.pair_table = take_table(self.table, pt)
        self.pair_count = np.bincount(ps, minlength=len(self.near)) if len(self.near) else np.zeros(0, int)
        self.rebuilds += 1

    def watch(self, ids, pos, x_int, proxy_r):
        """Rebuild from the proxy's candidates (ids, positions (N,3)): keep the spheres touching the
        proxy sphere of radius proxy_r about the centroid x_int. The collider lists the proxy's box;
        the spheres outside the sphere itself are r_max + skin from reaching the surface, the margin
        that advance() and stale() guard."""
        r = np.array([self.radius_of[i] for i in ids])
        touch = np.linalg.norm(self.minimum_image(pos - x_int), axis=1) < proxy_r + r
        self.rebuild([i for i, t in zip(ids, touch) if t], pos[touch], x_int)
        self.reach = 0.0

    def advance(self, dist):
        """Add the largest distance any body (sphere or intruder) may have moved this step."""
        self.reach += dist

    def stale(self, rel):
        """True when the list must be rebuilt: a listed sphere has moved skin/2 relative to the
        intruder (rel: their current minimum-image positions), or an unlisted one may have closed
        half the margin."""
        return self.reach > self.reach_limit or self.needs_rebuild(rel)

    def _near_triangles(self, rel, reach):
        """(sphere index, triangle index) pairs, sphere-major and ascending, of the triangles
        whose centroid lies within reach + circumradius of each point rel (n,3)."""
        if self.kernel == "c":
            from dragcore import surface_kernel
            return surface_kernel.near_pairs(self, rel, reach)
        S, T = [], []
        keys = np.floor(rel / self.cell_h).astype(int).tolist()
        for k, (i, j, l) in enumerate(keys):
            got = [self.bins[c] for c in ((i + a, j + b, l + e) for a in (-1, 0, 1) for b in (-1, 0, 1)
                                          for e in (-1, 0, 1)) if c in self.bins]
            if not got:
                continue
            c = np.sort(np.concatenate(got))
            lim = reach[k] + self.circ
            c = c[((self.centroid[c] - rel[k]) ** 2).sum(1) < lim * lim]
            S.append(np.full(len(c), k)); T.append(c)
        if not S:
            return np.zeros(0, int), np.zeros(0, int)
        return np.concatenate(S), np.concatenate(T)

    def needs_rebuild(self, rel):
        if not self.near.size:
            return True
        return float(np.abs(rel - self.rel0).max()) > 0.5 * self.skin

    def patches(self, rel):
        """Contacts, one per surface patch: (k, d, q, n, slot) arrays over the contacts.

        A patch is a local minimum of the distance from the sphere's centre to the mesh.
        Candidates are the penetrating triangles whose closest point lies inside the face
        (the centre projects into it); a sphere with none (its closest point is on a convex
        edge or vertex) takes its deepest triangle. Candidates are merged greedily: the
        deepest seeds a patch and absorbs every candidate whose normal (closest point ->
        centre) lies within PATCH_ANGLE of its own (neighbouring faces of one smooth
        region). A flat or convex region is one contact; the two walls of a crease are two.
        """
        none = np.zeros(0, int), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int)
        if self.pair_tri.size == 0:
            return none
        p = rel[self.pair_sphere]
        qq, inside = closest_point_table(p, self.pair_table, interior=True)
        dd = np.linalg.norm(p - qq, axis=1)
        pen = dd < self.r_near[self.pair_sphere]
        if not pen.any():
            return none
        # the deepest pair of every sphere is always a candidate (convex edge or vertex contact)
        deep = np.zeros(len(dd), bool)
        o = np.lexsort((dd, self.pair_sphere))
        _, first = np.unique(self.pair_sphere[o], return_index=True)
        deep[o[first]] = True
        cand = pen & (inside | deep)
        ps, pd, pq = self.pair_sphere[cand], dd[cand], qq[cand]
        nrm = (rel[ps] - pq) / pd[:, None]
        order = np.lexsort((pd, ps))
        ps, pd, pq, nrm = ps[order], pd[order], pq[order], nrm[order]
        assigned = np.zeros(len(ps), bool)
        seeds, slots = [], []
        cos_p = math.cos(math.radians(PATCH_ANGLE))
        seed_n = np.zeros((len(rel), 3))
        for rnd in range(MAX_PATCHES):
            U = np.nonzero(~assigned)[0]
            if U.size == 0:
                break
            _, first = np.unique(ps[U], return_index=True)
            sd = U[first]                                   # deepest unassigned pair of each sphere
            seed_n[:] = 0.0
            seed_n[ps[sd]] = nrm[sd]
            take = np.einsum("ij,ij->i", nrm[U], seed_n[ps[U]]) > cos_p
            assigned[U[take]] = True
            assigned[sd] = True
            seeds.append(sd); slots.append(np.full(len(sd), rnd))
        sd = np.concatenate(seeds); slot = np.concatenate(slots)
        self.multi_patch += int(np.count_nonzero(slot > 0))
        self.dropped_pairs += int(np.count_nonzero(~assigned))  # candidates beyond MAX_PATCHES: must stay 0
        return ps[sd], pd[sd], pq[sd], nrm[sd], slot

    def __getstate__(self):
        d = dict(self.__dict__)
        d.pop("_kernel_tables", None)   # the C step's per-rebuild copies and grid: rebuilt on demand
        d.pop("_kernel_grid", None)
        return d

    def forces(self, rel, vel, angvel, v_int, dt):
        """Forces on the listed spheres. rel, vel, angvel: (n,3) for self.near (same order).

        Returns (idx, F, T, Fint, Tint): indices into self.near of spheres in contact,
        total force and torque on each (N, N m; the sum of its patch contacts), total
        force and torque on the intruder (torque about its centroid).
        """
        if self.kernel == "c":
            return self._forces_c(rel, vel, angvel, v_int, dt)
        if self.hist is not None:   # the springs of a C step, as this step's dict
            self.state = {}
            for i, n0, f0, t0 in zip(self.hist[0].tolist(), *self.hist[1:]):
                self.state.setdefault(i, []).append((n0.copy(), f0.copy(), t0.copy()))
            self.hist = None
        L = self.law
        self.calls += 1
        k, d, qc, n, slot = self.patches(rel)
        if k.size == 0:
            self.state = {}
            return self._no_contacts(k)
        r = self.r_near
        rr = r[k]; p = rel[k]
        delta = rr - d
        self.max_overlap = max(self.max_overlap, float(delta.max()))
        R = L["R_eq"]
        rstar = rr if R is None else rr * R / (rr + R)   # R None: a locally flat wall, as LIGGGHTS' mesh
        hertz = L.get("model", "linear") == "hertz"
        if hertz:   # YADE's Law2_ScGeom_MindlinPhys_Mindlin, term by term (docs/intruder-contact.md)
            nu = L["poisson"]
            kno = 4.0 / 3.0 * L["young"] / (2 * (1 - nu ** 2)) * np.sqrt(rstar)
            sq = np.sqrt(delta)
            fn_el = kno * delta * sq
            kn = 1.5 * kno * sq                              # tangent stiffness, for the dashpot
            ks = 8 * L["young"] / (2 * (1 + nu)) / (2 * (2 - nu)) * np.sqrt(rstar) * sq
            kr = np.full_like(rr, L["krot"])
            cap_arm = rr if R is None else 0.5 * (rr + R)   # Mindlin's maxBendPl = eta * Rmean
        else:
            if L.get("kn") is not None:   # the cross-check's matched law: one kn for every sphere
                kn = np.full_like(rr, L["kn"])
            else:
                kn = 2 * L["young"] * rr * (1.0 if R is None else R / (rr + R))
            fn_el = kn * delta
            ks = L["ks_over_kn"] * kn
            kr = 2.25 * kn * L["rolling_friction"] ** 2 * rstar ** 2
            cap_arm = rr
        arm = (rr - 0.5 * delta)[:, None] * n             # sphere centre -> contact point is -arm
        vc = vel[k] + cross(angvel[k], -arm) - v_int      # sphere surface velocity relative to the intruder
        vn = np.einsum("ij,ij->i", vc, n)
        vt = vc - vn[:, None] * n
        fn = fn_el
        beta = L.get("beta", 0.0)
        # m* = m (the intruder's mass is infinite); not rr ** 3, whose rounding is numpy's own
        m = L["density"] * 4.0 / 3.0 * math.pi * (rr * rr * rr)
        if beta > 0:
            fn = fn - 2 * beta * np.sqrt(kn * m) * vn
            fn = np.maximum(fn, 0.0)                        # no attraction from the dashpot
        ids = self.near[k].tolist()
        Fs, M = self._history(ids, n)
        # rotate the history into the new tangent plane, keeping its magnitude (as YADE does)
        for A in (Fs, M):
            mag = np.linalg.norm(A, axis=1)
            A -= np.einsum("ij,ij->i", A, n)[:, None] * n
            newmag = np.linalg.norm(A, axis=1)
            sc = np.where(newmag > 0, mag / np.where(newmag > 0, newmag, 1), 0.0)
            A *= sc[:, None]
        Fs -= (ks * dt)[:, None] * vt
        cap = L["friction"] * fn
        mag = np.linalg.norm(Fs, axis=1)
        over = over_s = mag > cap
        Fs[over] *= (cap[over] / mag[over])[:, None]
        Fs_applied = Fs
        if hertz and beta > 0:   # Mindlin's shear dashpot, only while sticking; the history keeps the elastic part
            Fs_applied = Fs - np.where(over, 0.0, 2 * beta * np.sqrt(ks * m))[:, None] * vt
        wt = angvel[k] - np.einsum("ij,ij->i", angvel[k], n)[:, None] * n  # bending, no twist
        M -= (kr * dt)[:, None] * wt
        capm = L["rolling_friction"] * cap_arm * fn
        mag = np.linalg.norm(M, axis=1)
        over = mag > capm
        M[over] *= (capm[over] / np.where(mag[over] > 0, mag[over], 1))[:, None]
        self.state = {}
        for j, i in enumerate(ids):
            self.state.setdefault(i, []).append((n[j].copy(), Fs[j].copy(), M[j].copy()))
        Fc = fn[:, None] * n + Fs_applied
        Tc = cross(-arm, Fc) + M
        cpt = p - arm                                     # contact point in the intruder frame
        # a sphere's contact is as old as its unbroken run of steps touching the surface; this step's
        # contacts are kept for field snapshots (contacts_now), their ages made only when asked
        born = self.born
        self.born = {i: born.get(i, self.calls) for i in ids}
        self.last_contacts = (cpt, n, -Fc, ids, over_s, dt)
        Fint = -Fc.sum(0)
        Tint = (cross(cpt, -Fc) - M).sum(0)
        idx, inv = np.unique(k, return_inverse=True)      # one total per sphere
        F = np.zeros((len(idx), 3)); T = np.zeros((len(idx), 3))
        np.add.at(F, inv, Fc); np.add.at(T, inv, Tc)
        self.contacts_last = len(k)
        return idx, F, T, Fint, Tint

    def _no_contacts(self, k):
        """forces()' answer for a step with no contact (either kernel; the springs are cleared by it)."""
        self.born = {}
        self.contacts_last = 0
        self.last_contacts = None
        return k, np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(3), np.zeros(3)

    def _forces_c(self, rel, vel, angvel, v_int, dt):
        """forces() with the step in C (surface_kernel.c): the same contacts, springs and sums."""
        from dragcore import surface_kernel
        self.calls += 1
        if self.hist is None:       # the springs of a numpy step (or none yet), as arrays
            ent = [(i, n0, f0, t0) for i, prev in self.state.items() for n0, f0, t0 in prev]
            self.hist = (np.array([e[0] for e in ent], np.int64), np.array([e[1] for e in ent], float).reshape(-1, 3),
                         np.array([e[2] for e in ent], float).reshape(-1, 3), np.array([e[3] for e in ent], float).reshape(-1, 3))
            self.state = {}
        if self.pair_tri.size == 0:
            k = np.zeros(0, int)
        else:
            (k, slot, n, Fs, M, Fc, Tc, cpt, delta, over_s, sF, sT, Fint, Tint, cnt) = surface_kernel.step(
                self, rel, vel, angvel, v_int, dt, math.cos(math.radians(PATCH_ANGLE)), MAX_PATCHES, self.hist)
            self.multi_patch += int(cnt[0]); self.dropped_pairs += int(cnt[1])
        if k.size == 0:
            self.hist = (np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
            return self._no_contacts(k)
        self.max_overlap = max(self.max_overlap, float(delta.max()))
        ids = self.near[k]
        self.hist = (ids, n, Fs, M)
        idl = ids.tolist()
        born = self.born
        self.born = {i: born.get(i, self.calls) for i in idl}
        self.last_contacts = (cpt, n, -Fc, idl, over_s, dt)
        idx = np.unique(k)
        self.contacts_last = len(k)
        return idx, sF[idx], sT[idx], Fint, Tint

    def contacts_now(self):
        """The last forces() call's contacts: (points in the intruder frame, outward normals, forces on
        the intruder, sphere ids, sliding at the Coulomb cap, ages in s), NO_CONTACTS before any."""
        last = getattr(self, "last_contacts", None)
        if last is None:
            return NO_CONTACTS
        cpt, n, F, ids, sliding, dt = last
        return cpt, n, F, np.asarray(ids, int), sliding, (self.calls - np.array([self.born[i] for i in ids], float)) * dt

    def _history(self, ids, n):
        """Tangential and rolling springs of the previous step, matched to each contact by its
        normal (the closest previous patch of the same sphere within PATCH_ANGLE), else new."""
        Fs = np.zeros((len(ids), 3)); M = np.zeros((len(ids), 3))
        cos_p = math.cos(math.radians(PATCH_ANGLE))
        used = set()
        for j, i in enumerate(ids):
            prev = self.state.get(i)
            if not prev:
                continue
            best, bc = None, cos_p
            for m_, (n0, f0, t0) in enumerate(prev):
                c = float(n0 @ n[j])
                if c > bc and (i, m_) not in used:
                    best, bc = m_, c
            if best is not None:
                used.add((i, best))
                Fs[j], M[j] = prev[best][1], prev[best][2]
        return Fs, M


def radial_surface_radius(tris, u):
    """Distance from the origin to the mesh along unit directions u (N,3) (star-shaped mesh)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = b - a, c - a
    out = np.full(len(u), np.nan)
    for k, d in enumerate(u):
        pv = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            tv = -a
            uu = np.einsum("ij,ij->i", tv, pv) * inv
            qv = np.cross(tv, e1)
            vv = (qv @ d) * inv
            t = np.einsum("ij,ij->i", e2, qv) * inv
        hit = (np.abs(det) > 1e-30) & (uu >= -1e-12) & (vv >= -1e-12) & (uu + vv <= 1 + 1e-12) & (t > 0)
        if hit.any():
            out[k] = t[hit].min()
    return out


def overlapping(tris, rel, radii):
    """Mask of spheres (centres rel (N,3) in the intruder frame) inside or touching the mesh."""
    tris = np.asarray(tris, float)
    rel = np.asarray(rel, float)
    radii = np.asarray(radii, float)
    r_bound = float(np.linalg.norm(tris.reshape(-1, 3), axis=1).max())
    dc = np.linalg.norm(rel, axis=1)
    mask = np.zeros(len(rel), bool)
    cand = np.nonzero(dc < r_bound + radii)[0]
    if cand.size == 0:
        return mask
    rho = radial_surface_radius(tris, rel[cand] / dc[cand, None])
    inside = dc[cand] < rho
    for j, k in enumerate(cand):
        if inside[j]:
            mask[k] = True
            continue
        p = np.repeat(rel[k:k + 1], len(tris), axis=0)
        q = closest_point_on_triangles(p, tris[:, 0], tris[:, 1], tris[:, 2])
        mask[k] = np.linalg.norm(p - q, axis=1).min() < radii[k]
    return mask
