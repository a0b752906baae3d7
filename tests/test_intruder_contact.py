"""One surface, one contact: the single-contact law against analytic answers.

These drive dragcore/intruder_contact.py directly (pure numpy: the same code the
YADE runs call each step).
"""
import math

import numpy as np
import pytest

from dragcore.intruder_contact import SurfaceContact, closest_point_on_triangles, overlapping

D_P = 0.004
R = 0.002          # sphere radius
E = 1e10
LAW = dict(young=E, ks_over_kn=2 / 7, friction=0.5, rolling_friction=0.01, R_eq=0.01, density=2460.0, beta=0.0)
KN = 2 * E * R * LAW["R_eq"] / (R + LAW["R_eq"])


def plane(h, L=0.012):
    """Square plane z = 0 of right triangles with legs h, centred on the origin (triangle soup)."""
    n = int(round(L / h))
    x0 = -L / 2
    tris = []
    for i in range(n):
        for j in range(n):
            a = np.array([x0 + i * h, x0 + j * h, 0]); b = a + [h, 0, 0]; c = a + [0, h, 0]; d = a + [h, h, 0]
            tris += [[a, b, d], [a, d, c]]
    return np.array(tris)


def two_triangles(L=0.05):
    a, b, c, d = np.array([[-L, -L, 0], [L, -L, 0], [L, L, 0], [-L, L, 0]], float)
    return np.array([[a, b, c], [a, c, d]])


def contact(tris, ids_pos, skin=2e-4):
    radii = {i: R for i in range(len(ids_pos))}
    sc = SurfaceContact(tris, radii, LAW, (1.0, 1.0), skin)
    sc.rebuild(list(range(len(ids_pos))), np.array(ids_pos), np.zeros(3))
    return sc


@pytest.mark.parametrize("h_dp", [0.2, 0.1, 0.05])
@pytest.mark.parametrize("where", ["face", "edge", "vertex", "diagonal"])
def test_static_force_is_one_contact_on_a_fine_plane(h_dp, where):
    h = h_dp * D_P
    off = {"face": (h / 3, h / 5), "edge": (h / 2, 0.0), "vertex": (0.0, 0.0), "diagonal": (h / 2, h / 2)}[where]
    delta = 1e-5
    p = np.array([[off[0], off[1], R - delta]])
    sc = contact(plane(h), p)
    idx, F, T, Fint, Tint = sc.forces(p, np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(3), 1e-8)
    assert len(idx) == 1
    # a single contact of the true overlap: exact up to round-off (2 % is the contact's stated bound)
    assert F[0, 2] == pytest.approx(KN * delta, rel=1e-6)
    assert np.allclose(F[0, :2], 0, atol=1e-9 * KN * delta)
    assert np.allclose(Fint, -F[0])


def test_static_meshed_sphere_against_analytic_sphere(root):
    """Sphere intruder meshed at 0.2, 0.1, 0.05 d_p against the analytic sphere of radius D/2.

    The mesh is volume-matched, so its faces lie inside and its vertices outside the
    true sphere by about the sagitta s = h^2 / (8 R_eq): the overlap (and the force)
    differs from the analytic one by at most s / delta. At delta = 0.02 d_p that bound
    is 1 % at 0.1 d_p; the stated 2 % holds at every mesh for delta >= 2 s.
    """
    import shapegen
    rng = np.random.default_rng(3)
    for h_dp in (0.2, 0.1, 0.05):
        mesh = shapegen.make_shape(None, 0.0, 0, D_P, 5.0, h_dp, 30).mesh
        tris = np.asarray(mesh.triangles)
        edge = float(mesh.edges_unique_length.mean())
        s = edge ** 2 / (8 * 0.01)
        delta = max(0.02 * D_P, 2 * s / 0.02)  # overlap at which the sagitta bound is 2 %
        u = rng.normal(size=(40, 3)); u /= np.linalg.norm(u, axis=1)[:, None]
        p = u * (0.01 + R - delta)
        sc = contact(tris, p)
        idx, F, T, Fint, Tint = sc.forces(p, np.zeros_like(p), np.zeros_like(p), np.zeros(3), 1e-8)
        assert len(idx) == 40
        fn = np.einsum("ij,ij->i", F, u)
        err = np.abs(fn / (KN * delta) - 1)
        assert err.max() < s / delta * 1.05 + 1e-6, (h_dp, err.max(), s / delta)
        assert err.max() < 0.02


def drop(tris, x0, v0=0.5, dt=2e-9):
    """Sphere dropped on a plane (no gravity): rebound speed and contact time (velocity Verlet)."""
    m = 2460 * 4 / 3 * math.pi * R ** 3
    p = np.array([[x0[0], x0[1], R + 1e-6]]); v = np.array([[0.0, 0.0, -v0]])
    sc = contact(tris, p, skin=1e-4)
    t, t_in, t_out, fmax = 0.0, None, None, 0.0
    idx, F, *_ = sc.forces(p, v, np.zeros((1, 3)), np.zeros(3), dt)
    a = np.zeros((1, 3)) if not len(idx) else F / m
    for _ in range(200000):
        v_half = v + 0.5 * dt * a
        p = p + dt * v_half
        idx, F, *_ = sc.forces(p, v_half, np.zeros((1, 3)), np.zeros(3), dt)
        a = np.zeros((1, 3)) if not len(idx) else F / m
        v = v_half + 0.5 * dt * a
        t += dt
        if len(idx):
            fmax = max(fmax, F[0, 2])
            t_in = t if t_in is None else t_in
        elif t_in is not None:
            t_out = t
            break
    return v[0, 2], t_out - t_in, fmax


def test_drop_on_fine_plane_matches_two_triangle_plane():
    ref = drop(two_triangles(), (0.0001, 0.0002))
    m = 2460 * 4 / 3 * math.pi * R ** 3
    assert ref[1] == pytest.approx(math.pi * math.sqrt(m / KN), rel=0.01)  # linear spring half period
    assert ref[0] == pytest.approx(0.5, rel=1e-3)                            # no dashpot: e = 1
    for h_dp in (0.2, 0.1, 0.05):
        h = h_dp * D_P
        for x0 in ((0.0, 0.0), (h / 2, 0.0), (h / 3, h / 7)):
            got = drop(plane(h), x0)
            assert got[0] == pytest.approx(ref[0], rel=0.02)
            assert got[1] == pytest.approx(ref[1], rel=0.02)
            assert got[2] == pytest.approx(ref[2], rel=0.02)


def test_sliding_along_fine_plane_is_steady():
    """Sphere at a fixed overlap slid at constant speed across many facets (0.1 d_p):
    the normal force is constant and the friction force settles at mu Fn with no ripple
    at the mesh period (amplitude bound 1e-6 relative: round-off only)."""
    h = 0.1 * D_P
    tris = plane(h, L=0.016)
    delta, vx, dt = 1e-5, 2.0, 1e-7
    p = np.array([[-0.004, 0.0003, R - delta]])
    sc = contact(tris, p, skin=3e-4)
    fn, ft = [], []
    for k in range(int(0.006 / (vx * dt))):  # 6 mm: 15 facet periods
        p[0, 0] += vx * dt
        if sc.needs_rebuild(p):
            sc.rebuild([0], p, np.zeros(3))
        idx, F, *_ = sc.forces(p, np.array([[vx, 0, 0]]), np.zeros((1, 3)), np.zeros(3), dt)
        fn.append(F[0, 2]); ft.append(F[0, 0])
    fn, ft = np.array(fn), np.array(ft)
    assert np.ptp(fn) / fn.mean() < 1e-6
    steady = ft[len(ft) // 2:]
    assert np.allclose(steady, -0.5 * fn[len(ft) // 2:], rtol=1e-6)
    assert sc.rebuilds > 10  # the sphere really crossed many neighbour-list rebuilds and facets


def test_history_survives_facet_crossings():
    """Sticking contact: a tiny tangential creep across facet edges loads one spring
    linearly (ks * displacement), as on a single plane."""
    h = 0.1 * D_P
    delta, vx, dt, n = 1e-5, 1e-4, 1e-6, 3000  # 0.3 mm creep: crosses ~1 facet; stays below mu Fn
    for tris in (plane(h, L=0.02), two_triangles()):
        p = np.array([[h * 0.49, 0.0001, R - delta]])
        sc = contact(tris, p, skin=3e-4)
        for k in range(n):
            p[0, 0] += vx * dt
            if sc.needs_rebuild(p):
                sc.rebuild([0], p, np.zeros(3))
            idx, F, *_ = sc.forces(p, np.array([[vx, 0, 0]]), np.zeros((1, 3)), np.zeros(3), dt)
        ks = LAW["ks_over_kn"] * KN
        assert F[0, 0] == pytest.approx(-ks * vx * dt * n, rel=1e-9)


@pytest.mark.parametrize("h_dp", [0.2, 0.1])
def test_crease_gives_one_contact_per_wall(h_dp):
    """A sphere pressed into a 90 deg V-groove of fine facets touches both walls: two
    contacts, each kn * delta_i along its wall normal, as two true planes would give."""
    h = h_dp * D_P
    base = plane(h, L=0.008)  # z = 0, |x|, |y| < 4 mm
    walls = []
    for sgn in (1, -1):       # rotate the plane by -+45 deg about y, shift so the walls meet on the y axis
        c, s_ = math.cos(math.radians(45)), -math.sin(math.radians(45)) * sgn  # x > 0 rises: a groove
        Ry = np.array([[c, 0, s_], [0, 1, 0], [-s_, 0, c]])
        w = base @ Ry.T
        keep = (w[:, :, 0] * sgn).min(1) >= -1e-12  # the half on its own side of the crease
        walls.append(w[keep])
    tris = np.concatenate(walls)
    delta = 1e-5
    z = (R - delta) * math.sqrt(2)  # centre above the crease line at distance R - delta from both walls
    p = np.array([[0.0, 0.0005, z]])
    sc = contact(tris, p)
    idx, F, T, Fint, Tint = sc.forces(p, np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(3), 1e-8)
    assert sc.contacts_last == 2 and sc.multi_patch == 1
    assert F[0, 2] == pytest.approx(2 * KN * delta * math.cos(math.radians(45)), rel=1e-6)
    assert abs(F[0, 0]) < 1e-9 * KN * delta
    assert np.allclose(Fint, -F[0])


@pytest.fixture(scope="module")
def rough_mesh():
    from shapegen import make_shape
    return make_shape(2.6, 0.2, 1, 0.004, 5.0, 0.3, 20).mesh      # the roughest shape of quick, 1,280 faces


def test_closest_point_kernel_equals_trimesh(rough_mesh):
    """Oracle: every (point, triangle) pair of 300 random points around the rough shape, closest
    point against trimesh.triangles.closest_point (another implementation of the same geometry)."""
    import trimesh
    tris = rough_mesh.vertices[rough_mesh.faces]
    R = np.linalg.norm(rough_mesh.vertices, axis=1).max()
    P = np.random.default_rng(3).uniform(-1.3 * R, 1.3 * R, (300, 3))
    TT, PP = np.tile(tris, (len(P), 1, 1)), np.repeat(P, len(tris), 0)
    q_ref = trimesh.triangles.closest_point(TT, PP)
    q = closest_point_on_triangles(PP, TT[:, 0], TT[:, 1], TT[:, 2])
    assert np.abs(q - q_ref).max() < 1e-12 * R


def winding_number(tris, p):
    """Generalised winding number of a closed mesh about p (Van Oosterom & Strackee's solid angle):
    1 inside, 0 outside; written here, independent of overlapping()'s radial test."""
    a, b, c = (tris[:, k] - p for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la \
        + np.einsum("ij,ij->i", c, a) * lb
    return np.sum(2 * np.arctan2(num, den)) / (4 * np.pi)


def test_sphere_removal_equals_an_independent_inside_or_touching_test(rough_mesh):
    """overlapping() (the removal both solvers use) against: centre inside by winding number, or
    closer to the surface than the radius by trimesh's closest points; 400 spheres of the bed's sizes
    scattered through the shape's bounding shell (both outcomes well represented)."""
    import trimesh
    m = rough_mesh
    tris = m.vertices[m.faces]
    R = np.linalg.norm(m.vertices, axis=1).max()
    rng = np.random.default_rng(8)
    P = rng.uniform(-1.2 * R, 1.2 * R, (400, 3))
    r = rng.uniform(0.0019, 0.0021, len(P))
    n = len(tris)
    q = trimesh.triangles.closest_point(np.tile(tris, (len(P), 1, 1)), np.repeat(P, n, 0))
    dist = np.linalg.norm(q - np.repeat(P, n, 0), axis=1).reshape(len(P), n).min(axis=1)
    inside = np.array([winding_number(tris, p) > 0.5 for p in P])
    expect = inside | (dist < r)
    assert 50 < expect.sum() < 350
    borderline = np.abs(dist - r) < 1e-12 * R           # a tie at round-off may go either way
    got = overlapping(tris, P, r)
    assert np.array_equal(got[~borderline], expect[~borderline])


def test_neighbour_list_keeps_the_proxy_sphere_and_rebuilds_on_either_bound():
    """watch() keeps exactly the candidates touching the proxy sphere (across the periodic
    boundary too); stale() asks for a rebuild once a listed sphere has moved skin/2 relative to
    the intruder, or once advance() has summed half the margin an unlisted one needs."""
    tris = plane(0.1 * D_P)
    skin = 2e-4
    cell = (0.1, 0.1)
    radii = {i: R for i in range(4)}
    sc = SurfaceContact(tris, radii, LAW, cell, skin, reach_limit=0.5 * (R + skin))
    proxy_r = 0.01
    x_int = np.array([0.095, 0.05, 0.0])
    # 0: inside; 1: just inside through the x boundary (minimum image); 2: just outside; 3: far
    pos = np.array([[0.095, 0.05, 0.003], [0.095 + proxy_r + R - 1e-5 - 0.1, 0.05, 0.0],
                    [0.095, 0.05 + proxy_r + R + 1e-5, 0.0], [0.04, 0.05, 0.0]])
    sc.watch([0, 1, 2, 3], pos, x_int, proxy_r)
    assert sc.near.tolist() == [0, 1]
    rel = sc.minimum_image(pos[:2] - x_int)
    assert not sc.stale(rel)
    moved = rel.copy(); moved[1, 2] += 0.51 * skin
    assert sc.stale(moved)                      # a listed sphere moved skin/2
    sc.advance(0.49 * (R + skin))
    assert not sc.stale(rel)
    sc.advance(0.02 * (R + skin))
    assert sc.stale(rel)                        # an unlisted sphere may have closed half the margin
    sc.watch([0, 1, 2, 3], pos, x_int, proxy_r)
    assert sc.reach == 0.0 and not sc.stale(rel)
