"""One surface, one contact: spheres against the intruder's true triangulated surface.

YADE's own facet contacts make one contact per facet within reach, so a sphere
on a fine mesh feels 2-9x the force of one contact (docs/intruder-contact.md).
Here every sphere makes at most ONE contact with the intruder: at the closest
point of the whole triangle mesh, with the normal force from that true overlap,
one tangential spring carried with its history, and one rolling spring. The law
is CohFrictMat's non-cohesive moment law (Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
incremental form, no twist), with the intruder as the second body of radius R_eq:

    kn = 2 E r R / (r + R)            (CohFrictMat's harmonic rule, R = D/2)
    ks = (ks/kn) kn,  |Fs| <= mu_s Fn
    kr = 2.25 kn mu_r^2 R*^2 (EPSD),  |M| <= mu_r r Fn,  R* = r R / (r + R)
    optional normal dashpot  Fn -= c vn  with c from the restitution (law "mindlin"
    in the scenes gives the dashpot; "cohfrict" has none, like CohFrictPhys)

The intruder is rigid and translates without rotation, so the mesh is kept in
its own frame (centroid at the origin) and every sphere is seen through the
minimum image of the periodic x-y cell. Pure numpy on the spheres near the
intruder; the caller reads their state from YADE and applies the forces.

Search (exact): a neighbour list of spheres within (R_max + r + skin) of the
centroid and, per listed sphere, every triangle whose centroid lies within
r + skin + (largest triangle circumradius) of the sphere's centre. It is
rebuilt when any listed sphere has moved by skin/2 relative to the intruder,
so every triangle closer than r is always a candidate and the closest point
over the candidates is the closest point of the whole mesh.

Concave creases: where a sphere touches two distinct patches of a rough
surface, only the deepest is kept; `multi_patch` counts such contact-steps
(a second penetrating triangle whose normal is > 45 deg from the contact's).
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


def closest_point_on_triangles(p, a, b, c):
    """Closest points q (N,3) on triangles (a,b,c) to points p (N,3). Ericson, RTCD 5.1.5."""
    ab, ac, ap = b - a, c - a, p - a
    d1 = np.einsum("ij,ij->i", ab, ap); d2 = np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3 = np.einsum("ij,ij->i", ab, bp); d4 = np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5 = np.einsum("ij,ij->i", ab, cp); d6 = np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    with np.errstate(divide="ignore", invalid="ignore"):
        v = vb / denom
        w = vc / denom
    q = a + ab * v[:, None] + ac * w[:, None]  # interior (default)
    # edge and vertex regions, applied from the most general to the most specific
    m = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d1 / (d1 - d3)
    q[m] = a[m] + ab[m] * t[m, None]
    m = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d2 / (d2 - d6)
    q[m] = a[m] + ac[m] * t[m, None]
    m = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    q[m] = b[m] + (c[m] - b[m]) * t[m, None]
    m = (d1 <= 0) & (d2 <= 0); q[m] = a[m]
    m = (d3 >= 0) & (d4 <= d3); q[m] = b[m]
    m = (d6 >= 0) & (d5 <= d6); q[m] = c[m]
    return q


class SurfaceContact:
    """Single-contact sphere-intruder law on a rigid, translating triangle mesh.

    tris: (F,3,3) triangles in the intruder frame (m). radii: dict id -> r.
    law: dict with young, ks_over_kn, friction, rolling_friction, R_eq, and
    optional damping ratio `beta` (0 = no dashpot). cell: (Lx, Ly) periodic.
    """

    def __init__(self, tris, radii, law, cell, skin):
        self.verts, self.faces = index_mesh(np.asarray(tris, float))
        self.tri = self.verts[self.faces]  # (F,3,3)
        self.centroid = self.tri.mean(1)
        self.circ = float(np.linalg.norm(self.tri - self.centroid[:, None, :], axis=2).max())
        self.r_bound = float(np.linalg.norm(self.verts, axis=1).max())
        self.law = law
        self.cell = np.array([cell[0], cell[1]], float)
        self.skin = skin
        self.ids = np.array(sorted(radii), int)
        self.radius_of = radii
        self.state = {}  # sphere id -> (Fs (3,), M (3,)) contact history
        self.near = np.zeros(0, int)
        self.rebuilds = 0
        self.missed = 0       # spheres found overlapping at a rebuild without being listed: must stay 0
        self.multi_patch = 0  # contact-steps with a second, distinct penetrating patch (> 45 deg apart)
        self.max_overlap = 0.0

    # -- geometry helpers --------------------------------------------------------------
    def minimum_image(self, rel):
        rel = np.array(rel, float)
        rel[:, :2] -= self.cell * np.round(rel[:, :2] / self.cell)
        return rel

    def rebuild(self, ids, pos, x_int):
        """Neighbour list from candidate sphere ids and their positions (N,3)."""
        rel = self.minimum_image(np.asarray(pos) - x_int)
        r = np.array([self.radius_of[i] for i in ids])
        dist_c = np.linalg.norm(rel, axis=1)
        keep = dist_c < self.r_bound + r + self.skin
        if self.near.size:
            listed = set(self.near.tolist())
            ov = dist_c < self.r_bound + r  # cheap bound; exact test below
            for k in np.nonzero(ov & keep)[0]:
                if ids[k] not in listed and self._distance(rel[k:k + 1])[0][0] < r[k]:
                    self.missed += 1
        self.near = np.asarray(ids)[keep]
        self.rel0 = rel[keep]
        self.r_near = r[keep]
        # candidate triangles per sphere: centroid within r + skin + circumradius
        lim = self.r_near + self.skin + self.circ
        cands = []
        for k0 in range(0, len(self.near), 64):  # blocks keep the distance matrix small
            d2 = ((self.rel0[k0:k0 + 64, None, :] - self.centroid[None]) ** 2).sum(-1)
            cands += [np.nonzero(row < l * l)[0] for row, l in zip(d2, lim[k0:k0 + 64])]
        # keep only triangles truly within r + skin (exact closest point), so each step
        # tests few pairs
        for k, c in enumerate(cands):
            if len(c):
                t = self.tri[c]
                pk = np.repeat(self.rel0[k:k + 1], len(c), axis=0)
                dk = np.linalg.norm(pk - closest_point_on_triangles(pk, t[:, 0], t[:, 1], t[:, 2]), axis=1)
                cands[k] = c[dk < self.r_near[k] + self.skin]
        counts = np.array([len(c) for c in cands], int)
        self.pair_sphere = np.repeat(np.arange(len(self.near)), counts)
        self.pair_tri = np.concatenate(cands) if cands else np.zeros(0, int)
        self.pair_start = np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(cands) else np.zeros(0, int)
        self.pair_count = counts
        self.rebuilds += 1
        for i in list(self.state):
            if i not in set(self.near.tolist()):
                del self.state[i]

    def needs_rebuild(self, rel):
        if not self.near.size:
            return True
        return float(np.abs(rel - self.rel0).max()) > 0.5 * self.skin

    def _distance(self, rel):
        """(dist, q, face) of each listed sphere centre to the mesh (inf where no candidate)."""
        n = len(rel)
        dist = np.full(n, np.inf); q = np.zeros((n, 3)); face = -np.ones(n, int)
        if self.pair_tri.size == 0:
            self._pairs = (np.zeros(0), np.zeros((0, 3)))
            return dist, q, face
        p = rel[self.pair_sphere]
        t = self.tri[self.pair_tri]
        qq = closest_point_on_triangles(p, t[:, 0], t[:, 1], t[:, 2])
        dd = np.linalg.norm(p - qq, axis=1)
        has = self.pair_count > 0
        # per-sphere minimum over its contiguous block of pairs
        dmin = np.minimum.reduceat(dd, self.pair_start[has])
        dist[has] = dmin
        # index of the minimum inside each block
        is_min = dd == np.repeat(dist, self.pair_count)
        first = np.full(n, -1)
        idx_min = np.nonzero(is_min)[0]
        sp = self.pair_sphere[idx_min]
        first[sp[::-1]] = idx_min[::-1]  # first minimal pair of each sphere
        ok = first >= 0
        q[ok] = qq[first[ok]]
        face[ok] = self.pair_tri[first[ok]]
        self._pairs = (dd, qq)
        return dist, q, face

    # -- the law -----------------------------------------------------------------------
    def forces(self, rel, vel, angvel, v_int, dt):
        """Forces on the listed spheres. rel, vel, angvel: (n,3) for self.near (same order).

        Returns (idx, F, T, Fint, Tint): indices into self.near of spheres in contact,
        force and torque on each (N, N m), total force and torque on the intruder
        (torque about its centroid).
        """
        L = self.law
        dist, q, face = self._distance(rel)
        r = self.r_near
        idx = np.nonzero(dist < r)[0]
        if idx.size == 0:
            self.state = {}
            return idx, np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(3), np.zeros(3)
        d = dist[idx]; rr = r[idx]; p = rel[idx]; qc = q[idx]
        n = (p - qc) / d[:, None]                        # from the surface to the sphere centre
        delta = rr - d
        self.max_overlap = max(self.max_overlap, float(delta.max()))
        self._count_multi_patch(rel, idx, n, r)
        R = L["R_eq"]
        kn = 2 * L["young"] * rr * R / (rr + R)
        ks = L["ks_over_kn"] * kn
        rstar = rr * R / (rr + R)
        kr = 2.25 * kn * L["rolling_friction"] ** 2 * rstar ** 2
        arm = (rr - 0.5 * delta)[:, None] * n             # sphere centre -> contact point is -arm
        vc = vel[idx] + cross(angvel[idx], -arm) - v_int   # sphere surface velocity relative to the intruder
        vn = np.einsum("ij,ij->i", vc, n)
        vt = vc - vn[:, None] * n
        fn = kn * delta
        if L.get("beta", 0.0) > 0:
            m = L["density"] * 4.0 / 3.0 * math.pi * rr ** 3   # intruder mass is infinite: m* = m
            fn = fn - 2 * L["beta"] * np.sqrt(kn * m) * vn
            fn = np.maximum(fn, 0.0)                        # no attraction from the dashpot
        ids = self.near[idx]
        Fs = np.zeros((len(idx), 3)); M = np.zeros((len(idx), 3))
        for k, i in enumerate(ids.tolist()):
            s = self.state.get(i)
            if s is not None:
                Fs[k], M[k] = s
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
        over = mag > cap
        Fs[over] *= (cap[over] / mag[over])[:, None]
        wt = angvel[idx] - np.einsum("ij,ij->i", angvel[idx], n)[:, None] * n  # bending, no twist
        M -= (kr * dt)[:, None] * wt
        capm = L["rolling_friction"] * rr * fn
        mag = np.linalg.norm(M, axis=1)
        over = mag > capm
        M[over] *= (capm[over] / np.where(mag[over] > 0, mag[over], 1))[:, None]
        self.state = {i: (Fs[k].copy(), M[k].copy()) for k, i in enumerate(ids.tolist())}
        F = fn[:, None] * n + Fs
        T = cross(-arm, F) + M
        cpt = p - arm                                     # contact point in the intruder frame
        Fint = -F.sum(0)
        Tint = (cross(cpt, -F) - M).sum(0)
        self.last_faces = face[idx]
        return idx, F, T, Fint, Tint

    def _count_multi_patch(self, rel, idx, n, r):
        """Count contacts with a second penetrating triangle facing > 45 deg away (a crease)."""
        dd, qq = self._pairs
        contact_of = -np.ones(len(rel), int)
        contact_of[idx] = np.arange(len(idx))
        c = contact_of[self.pair_sphere]
        pen = (c >= 0) & (dd < r[self.pair_sphere])
        if not pen.any():
            return
        k = self.pair_sphere[pen]
        nn = rel[k] - qq[pen]
        nn /= np.maximum(np.linalg.norm(nn, axis=1), 1e-300)[:, None]
        cosang = np.einsum("ij,ij->i", nn, n[c[pen]])
        far = np.zeros(len(idx), bool)
        far[c[pen][cosang < math.cos(math.radians(45))]] = True
        self.multi_patch += int(far.sum())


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
