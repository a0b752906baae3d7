"""Step a SurfaceContact under each kernel side by side (numpy, the reference; C) and say how far
apart they are. Plain numpy, no pytest: tests/test_surface_kernel.py runs it in the analysis
environment and under YADE's python (Debian's numpy, the one the runs use).

    PYTHONPATH=. python3 tests/kernel_compare.py STL LAW SEED   -> one JSON line
"""
import copy
import json
import pickle
import sys

import numpy as np

from dragcore.intruder_contact import SurfaceContact, read_ascii_stl

LAWS = {
    "cohfrict": dict(young=1e8, ks_over_kn=0.3, friction=0.5, rolling_friction=0.1, R_eq=0.01, density=2460.0, beta=0.0),
    "matched_damped": dict(young=1e8, ks_over_kn=0.3, friction=0.5, rolling_friction=0.1, R_eq=None, density=2460.0,
                           beta=0.3, kn=900.0),
    "mindlin": dict(young=1e8, poisson=0.25, ks_over_kn=0.3, friction=0.5, rolling_friction=0.1, R_eq=0.01,
                    density=2460.0, beta=0.4, model="hertz", krot=1e-4),
}


def spheres(tris, n, seed):
    """n spheres around the surface, some inside it, some touching, some beyond; their velocities
    push them in and out and spin them."""
    rng = np.random.default_rng(seed)
    r = 0.002 * (1 + 0.05 * rng.uniform(-1, 1, n))
    u = rng.normal(size=(n, 3)); u /= np.linalg.norm(u, axis=1)[:, None]
    R = np.linalg.norm(tris.reshape(-1, 3), axis=1)
    rel = u * (rng.uniform(R.min() - 0.0005, R.max() + 0.0005, n) + r)[:, None]
    vel = rng.normal(scale=0.5, size=(n, 3)) - 0.5 * u
    w = rng.normal(scale=200.0, size=(n, 3))
    return r, rel, vel, w


def differ(x, y):
    """0 when bit for bit equal; else the largest difference over the largest magnitude."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.shape != y.shape:
        return float("inf")
    if np.array_equal(x, y):
        return 0.0
    return float(np.abs(x - y).max() / max(np.abs(x).max(), 1e-300))


def compare(stl, law, seed, steps=60, switch=()):
    """Two contacts stepped on the same spheres (rebuilt every 20 steps, the spheres moving far
    each step: contacts form and break). switch: steps at which the C one is pickled and resumed
    under the other kernel. Returns the largest relative difference over every returned array,
    the contacts' last-step records and springs, and whether contact sets and counters matched."""
    tris = read_ascii_stl(stl)
    n = 120
    r, rel, vel, w = spheres(tris, n, seed)
    a = SurfaceContact(tris, {i: float(r[i]) for i in range(n)}, LAWS[law], (1.0, 1.0), 0.0002)
    b = copy.deepcopy(a)
    b.kernel = "c"
    v_int = np.array([1.0, 0.0, 0.0])
    worst, same, seen = 0.0, True, 0
    for step in range(steps):
        if step in switch:
            b = pickle.loads(pickle.dumps(b))
            b.kernel = "numpy" if b.kernel == "c" else "c"
        if step % 20 == 0:
            for sc in (a, b):
                sc.rebuild(list(range(n)), rel, np.zeros(3))
        ga, gb = a.forces(rel, vel, w, v_int, 2e-6), b.forces(rel, vel, w, v_int, 2e-6)
        same &= np.array_equal(ga[0], gb[0])
        same &= (a.contacts_last, a.multi_patch, a.dropped_pairs) == (b.contacts_last, b.multi_patch, b.dropped_pairs)
        worst = max([worst, *(differ(x, y) for x, y in zip(ga[1:], gb[1:])), differ(a.max_overlap, b.max_overlap)])
        ca, cb = a.contacts_now(), b.contacts_now()
        same &= np.array_equal(ca[3], cb[3]) and np.array_equal(ca[4], cb[4])
        worst = max([worst, *(differ(x, y) for x, y in zip(ca[:3] + ca[5:], cb[:3] + cb[5:]))])
        seen += a.contacts_last
        rel = rel + vel * 5e-4
    return {"worst": worst, "same_contacts": bool(same), "contact_steps": seen, "multi_patch": a.multi_patch,
            "numpy": np.__version__}


if __name__ == "__main__":
    print(json.dumps(compare(sys.argv[1], sys.argv[2], int(sys.argv[3]))))
