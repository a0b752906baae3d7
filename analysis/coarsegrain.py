"""Coarse-grained fields around the intruder from a run's snapshots (yade_scripts/snapshots.py).

Fields at points r, with a Gaussian kernel W of standard deviation w (cut at 4 w, normalised over
the cut sphere), after Goldhirsch (2010) and Weinhart et al. (2012):
  solid fraction   phi(r)   = sum_i V_i W(r - r_i)
  density          rho(r)   = sum_i m_i W(r - r_i); velocity V = sum_i m_i v_i W / rho
  stress           sigma(r) = sum_i m_i v_i v_i W - rho V V
                              + sum_contacts f_ij (x) b_ij int_0^1 W(r - r_i + s b_ij) ds
                   (compression positive; f_ij the force on i from j, b_ij = r_i - r_j; the line
                   integral by the midpoint rule over BRANCH_POINTS points). The intruder's contacts
                   enter with b from the contact point to the sphere's centre.
  pressure p = tr(sigma) / 3; shear tau = sqrt(s : s / 2) of the deviator s.
Points and particles are in the periodic cell (x, y); every field is computed in the intruder's
frame (the grid moves with it) and averaged over snapshots.

Also from the intruder's contacts: the drag split by surface region (front / sides / back by the
outward normal against the drive direction +x, 45 degree cones), by contact state (sliding at
the Coulomb cap, or sticking) and by contact age (long-term: older than LONG binary collision
times; short-term: collisions).
"""
import glob
import math
import os

import numpy as np

BRANCH_POINTS = 5
CUT = 4.0          # the kernel's cut-off in units of w (at 3 w a lattice shows 1.4 % ripples)
CONE = math.cos(math.radians(45.0))
# the kernel's mass inside the cut sphere, for the normalisation over it
_CUT_MASS = math.erf(CUT / math.sqrt(2)) - math.sqrt(2 / math.pi) * CUT * math.exp(-CUT ** 2 / 2)


def kernel(d2, w):
    """The cut Gaussian at squared distances d2, normalised to integrate to 1 over its cut sphere."""
    c = 1.0 / ((2 * math.pi) ** 1.5 * w ** 3 * _CUT_MASS)
    return np.where(d2 <= (CUT * w) ** 2, c * np.exp(-0.5 * d2 / w ** 2), 0.0)


def _weights(grid, pts, w, cell):
    """Sparse (G x P) kernel weights between grid points and particle points, periodic in x and y."""
    from scipy.sparse import coo_matrix
    from scipy.spatial import cKDTree
    Lx, Ly = cell
    zlo = min(grid[:, 2].min(), pts[:, 2].min()) - 10 * CUT * w
    zspan = max(grid[:, 2].max(), pts[:, 2].max()) - zlo + 10 * CUT * w
    box = [Lx, Ly, 2 * zspan]      # no wrap in z: twice the span

    def wrap(a):
        b = np.array(a, float)
        b[:, 0] %= Lx; b[:, 1] %= Ly; b[:, 2] -= zlo
        return b
    tg, tp = cKDTree(wrap(grid), boxsize=box), cKDTree(wrap(pts), boxsize=box)
    m = tg.sparse_distance_matrix(tp, CUT * w, output_type="coo_matrix")
    return coo_matrix((kernel(m.data ** 2, w), (m.row, m.col)), shape=(len(grid), len(pts))).tocsr()


def coarse_grain(grid, snap, w, include_intruder=True):
    """Fields at grid (G,3) from one snapshot (a dict of its arrays): phi, rho, V (G,3), sigma (G,3,3)."""
    cell = tuple(snap["cell"])
    pos, vel, rad, mass = snap["pos"], snap["vel"], snap["radius"], snap["mass"]
    W = _weights(grid, pos, w, cell)
    phi = W @ (4.0 / 3.0 * math.pi * rad ** 3)
    rho = W @ mass
    mom = W @ (mass[:, None] * vel)
    with np.errstate(invalid="ignore", divide="ignore"):
        V = np.where(rho[:, None] > 0, mom / rho[:, None], 0.0)
    kin = (W @ (mass[:, None] * np.einsum("ni,nj->nij", vel, vel).reshape(-1, 9))).reshape(-1, 3, 3)
    sigma = kin - rho[:, None, None] * np.einsum("gi,gj->gij", V, V)
    # contacts: the force-branch dyad spread along the branch
    starts, dyads, branches = [], [], []
    pair = snap["pair"]
    if len(pair):
        starts.append(pos[pair[:, 0]]); branches.append(snap["branch"])
        dyads.append(np.einsum("ni,nj->nij", snap["force"], snap["branch"]))
    if include_intruder and len(snap["c_force"]):
        k = snap["c_sphere"]
        ok = k >= 0
        c_abs = snap["c_point"][ok] + snap["x_int"]
        b = pos[k[ok]] - c_abs
        b[:, 0] -= cell[0] * np.round(b[:, 0] / cell[0]); b[:, 1] -= cell[1] * np.round(b[:, 1] / cell[1])
        starts.append(pos[k[ok]]); branches.append(b)
        dyads.append(np.einsum("ni,nj->nij", -snap["c_force"][ok], b))
    if starts:
        r0, b, T = np.concatenate(starts), np.concatenate(branches), np.concatenate(dyads).reshape(-1, 9)
        s = (np.arange(BRANCH_POINTS) + 0.5) / BRANCH_POINTS
        pts = (r0[None, :, :] - s[:, None, None] * b[None, :, :]).reshape(-1, 3)
        Wc = _weights(grid, pts, w, cell)
        sigma = sigma + (Wc @ np.tile(T / BRANCH_POINTS, (BRANCH_POINTS, 1))).reshape(-1, 3, 3)
    return {"phi": phi, "rho": rho, "V": V, "sigma": sigma}


def invariants(sigma):
    """(pressure, shear) of stress tensors (..., 3, 3): tr/3 and sqrt(s:s / 2)."""
    p = np.trace(sigma, axis1=-2, axis2=-1) / 3.0
    s = sigma - p[..., None, None] * np.eye(3)
    return p, np.sqrt(0.5 * np.einsum("...ij,...ij->...", s, s))


def plane(snap, which, h, z_range):
    """(grid (G,3), shape (n1, n2), axes (a1, a2)) of the x-z plane through the intruder's centre
    (which = "xz") or the x-y plane (which = "xy"), points h apart, in the intruder's frame."""
    Lx, Ly = snap["cell"]
    xi = snap["x_int"]
    u = np.arange(-0.5 * Lx, 0.5 * Lx + 1e-12, h)
    if which == "xz":
        v = np.arange(z_range[0], z_range[1] + 1e-12, h)
        U, Vv = np.meshgrid(u, v, indexing="ij")
        grid = np.stack([xi[0] + U, np.full_like(U, xi[1]), Vv], -1).reshape(-1, 3)
        return grid, U.shape, (u, v)
    if which == "xy":
        v = np.arange(-0.5 * Ly, 0.5 * Ly + 1e-12, h)
        U, Vv = np.meshgrid(u, v, indexing="ij")
        grid = np.stack([xi[0] + U, xi[1] + Vv, np.full_like(U, xi[2])], -1).reshape(-1, 3)
        return grid, U.shape, (u, v)
    raise ValueError(f"plane {which!r} is not one of 'xz', 'xy'")


LONG = 10.0   # a contact older than LONG binary collision times is long-term (enduring), else short-term


def region_split(snaps, t_c=None):
    """The drag (-F_x on the intruder) carried by the front / sides / back of the surface, by
    sliding / sticking contacts and (with t_c, the binary collision time, and the snapshots'
    contact ages) by long-term contacts (older than LONG t_c) against short-term ones, summed over
    snapshots: {name: fraction of the total}, the drag-weighted median contact age over t_c, and
    the total drag per snapshot (N)."""
    parts = {"front": 0.0, "sides": 0.0, "back": 0.0, "sliding": 0.0, "sticking": 0.0, "long": 0.0}
    ages, weights = [], []
    total = 0.0
    for s in snaps:
        if t_c and "c_age" in s and len(s["c_age"]):
            drag = -s["c_force"][:, 0]
            parts["long"] += drag[s["c_age"] > LONG * t_c].sum()
            ages.append(s["c_age"] / t_c); weights.append(drag)
        drag = -s["c_force"][:, 0]
        nx = s["c_normal"][:, 0] if len(drag) else np.zeros(0)
        front, back = nx > CONE, nx < -CONE
        parts["front"] += drag[front].sum(); parts["back"] += drag[back].sum()
        parts["sides"] += drag[~front & ~back].sum()
        slide = s["c_sliding"].astype(bool)
        parts["sliding"] += drag[slide].sum(); parts["sticking"] += drag[~slide].sum()
        total += drag.sum()
    out = {k: (v / total if total else math.nan) for k, v in parts.items()}
    if not ages:
        out["long"] = math.nan
    out["age_median_tc"] = weighted_median(np.concatenate(ages), np.concatenate(weights)) if ages else math.nan
    out["drag_per_snapshot"] = total / max(len(snaps), 1)
    return out


def weighted_median(x, w):
    """The median of x under positive weights w (non-positive weights dropped)."""
    ok = w > 0
    x, w = x[ok], w[ok]
    if not len(x):
        return math.nan
    o = np.argsort(x)
    c = np.cumsum(w[o])
    return float(x[o][np.searchsorted(c, 0.5 * c[-1])])


def load_snapshots(run_dir):
    """The run's snapshots (dicts of arrays), in travel order."""
    out = []
    for f in sorted(glob.glob(os.path.join(run_dir, "fields", "snap-*.npz"))):
        with np.load(f) as z:
            out.append({k: z[k] for k in z.files})
    return out


def averaged_plane(snaps, which, h, w, z_range):
    """The fields on a plane, averaged over snapshots (each in its own intruder frame)."""
    acc, shape, axes = None, None, None
    for s in snaps:
        grid, shape, axes = plane(s, which, h, z_range)
        f = coarse_grain(grid, s, w)
        p, tau = invariants(f["sigma"])
        cur = {"phi": f["phi"], "Vx": f["V"][:, 0], "Vy": f["V"][:, 1], "Vz": f["V"][:, 2], "p": p, "tau": tau}
        acc = cur if acc is None else {k: acc[k] + cur[k] for k in acc}
    n = len(snaps)
    return {k: (v / n).reshape(shape) for k, v in acc.items()}, axes


def decay_length(u, speed, R, d_p, v, floor=1e-3):
    """The disturbance's e-folding length ahead of the intruder: a straight line through
    ln(speed / v) against the distance from the surface s = u - R, over s in [d_p / 2, where
    speed / v first falls below `floor`). NaN with fewer than three points, or when the speed does
    not fall by a factor e over the range (no decay within the cell: a plug, as in a jammed bed)."""
    s = u - R
    ok = (s >= 0.5 * d_p) & np.isfinite(speed)
    s, y = s[ok], speed[ok] / v
    if len(y) and (y < floor).any():
        cut = np.argmax(y < floor)
        s, y = s[:cut], y[:cut]
    if len(s) < 3 or np.any(y <= 0) or y[-1] > y[0] / math.e:
        return math.nan
    slope = np.polyfit(s, np.log(y), 1)[0]
    return -1.0 / slope if slope < 0 else math.nan


def write_vtk(path, fields, axes, which, origin_z=0.0):
    """A legacy VTK STRUCTURED_POINTS file of a plane's fields (in the intruder's frame), for ParaView."""
    u, v = axes
    nu, nv = len(u), len(v)
    du = u[1] - u[0] if nu > 1 else 1.0
    dv = v[1] - v[0] if nv > 1 else 1.0
    dims = (nu, 1, nv) if which == "xz" else (nu, nv, 1)
    spacing = (du, 1.0, dv) if which == "xz" else (du, dv, 1.0)
    origin = (u[0], 0.0, v[0]) if which == "xz" else (u[0], v[0], origin_z)
    L = ["# vtk DataFile Version 3.0", f"coarse-grained fields, {which} plane, intruder frame", "ASCII",
         "DATASET STRUCTURED_POINTS", "DIMENSIONS %d %d %d" % dims, "ORIGIN %.9g %.9g %.9g" % origin,
         "SPACING %.9g %.9g %.9g" % spacing, f"POINT_DATA {nu * nv}"]

    def order(a):   # VTK runs x fastest: our arrays are (u, v) indexed
        return np.asarray(a).T.reshape(-1)
    for name in ("phi", "p", "tau"):
        L += [f"SCALARS {name} double 1", "LOOKUP_TABLE default", " ".join("%.6g" % x for x in order(fields[name]))]
    vec = np.stack([order(fields["Vx"]), order(fields["Vy"]), order(fields["Vz"])], -1)
    L += ["VECTORS velocity double", "\n".join("%.6g %.6g %.6g" % tuple(r) for r in vec)]
    from dragcore.files import write_text_atomic
    write_text_atomic(path, "\n".join(L) + "\n")
