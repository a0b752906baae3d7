"""analysis.coarsegrain: the coarse-graining against answers known without the code (a lattice of known
solid fraction, a lattice under known contact forces, a gas of known temperature, a sphere under a
uniform pressure), and the disturbance's decay length of a known exponential."""
import json
import math
import os

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, run_yade

from analysis import coarsegrain as F


def _lattice(n=12, a=1.0, R=0.5):
    g = np.arange(n) * a
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    pos = np.stack([X, Y, Z], -1).reshape(-1, 3)
    return {"cell": np.array([n * a, n * a]), "pos": pos, "vel": np.zeros_like(pos), "radius": np.full(len(pos), R),
            "mass": np.ones(len(pos)), "pair": np.zeros((0, 2), int), "force": np.zeros((0, 3)),
            "branch": np.zeros((0, 3)), "c_force": np.zeros((0, 3)), "c_point": np.zeros((0, 3)),
            "c_normal": np.zeros((0, 3)), "c_sphere": np.zeros(0, int), "c_sliding": np.zeros(0, bool),
            "x_int": np.zeros(3)}


# interior points (z away from the lattice's free faces; x, y anywhere: periodic)
GRID = np.array([[3.3, 4.7, 5.5], [0.0, 0.0, 6.0], [11.9, 6.2, 6.3], [5.5, 5.5, 5.5]])


def test_the_kernel_integrates_to_one():
    w, h = 0.7, 0.05
    g = np.arange(-4.2 * w, 4.2 * w, h) + h / 2
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    assert F.kernel(X ** 2 + Y ** 2 + Z ** 2, w).sum() * h ** 3 == pytest.approx(1.0, abs=2e-3)


def test_a_simple_cubic_lattice_has_its_solid_fraction_everywhere():
    f = F.coarse_grain(GRID, _lattice(), w=1.0)
    assert f["phi"] == pytest.approx(np.full(len(GRID), math.pi / 6), rel=0.01)   # 4/3 pi (a/2)^3 / a^3
    assert f["rho"] == pytest.approx(np.ones(len(GRID)), rel=0.01)                 # one unit mass per a^3


def test_a_lattice_under_equal_contact_forces_carries_the_pressure_they_make():
    # every nearest-neighbour pair pushes apart with force Fc: sigma = Fc a / a^3 on the diagonal
    s = _lattice()
    n, a, Fc = 12, 1.0, 3.0
    idx = np.arange(n ** 3).reshape(n, n, n)
    pairs, force, branch = [], [], []
    for axis in range(3):
        j = np.roll(idx, -1, axis=axis)
        i_ok = idx if axis < 2 else idx[:, :, :-1]
        j_ok = j if axis < 2 else j[:, :, :-1]
        e = np.eye(3)[axis]
        pairs.append(np.stack([i_ok.ravel(), j_ok.ravel()], -1))
        force.append(np.tile(-Fc * e, (i_ok.size, 1)))     # on i from j (j sits at +a along the axis)
        branch.append(np.tile(-a * e, (i_ok.size, 1)))     # r_i - r_j across the cell
    s.update(pair=np.concatenate(pairs), force=np.concatenate(force), branch=np.concatenate(branch))
    f = F.coarse_grain(GRID, s, w=1.0)
    p, tau = F.invariants(f["sigma"])
    assert p == pytest.approx(np.full(len(GRID), Fc / a ** 2), rel=0.01)
    assert np.all(tau < 0.01 * Fc / a ** 2)
    assert np.all(np.abs(f["sigma"][:, 0, 1]) < 1e-9)


def test_a_gas_of_known_temperature_has_its_kinetic_pressure_and_drift():
    rng = np.random.default_rng(1)
    s = _lattice(n=16)
    drift, T = np.array([2.0, 0.0, -1.0]), 0.25
    s["vel"] = drift + rng.normal(0.0, math.sqrt(T), s["pos"].shape)   # unit masses: p = rho <v'^2>/3 = T
    grid = np.array([[8.0, 8.0, 8.0], [2.0, 13.0, 7.5]])
    f = F.coarse_grain(grid, s, w=2.0)
    p, _ = F.invariants(f["sigma"])
    assert f["V"] == pytest.approx(np.tile(drift, (2, 1)), abs=0.1)
    assert p == pytest.approx(np.full(2, T), rel=0.15)


def test_the_region_split_of_a_uniform_pressure_on_a_sphere():
    # pressure P on a sphere: the cap within 45 deg of +x carries -P pi R^2 sin^2(45 deg) along x,
    # the back cap the opposite, the sides nothing net: the front carries half the cap force each way
    rng = np.random.default_rng(2)
    n = rng.normal(size=(200000, 3)); n /= np.linalg.norm(n, axis=1)[:, None]
    R, P = 1.0, 1.0
    dA = 4 * math.pi * R ** 2 / len(n)
    snap = {"c_force": -P * dA * n, "c_normal": n, "c_sliding": n[:, 1] > 0, "c_age": np.zeros(len(n))}
    front_only = {k: v[n[:, 0] > 0] for k, v in snap.items()}     # the pressure on the front half only
    out = F.region_split([front_only])
    # the front half's drag: P pi R^2; its 45 deg cap: P pi R^2 sin^2(45) = half of it
    assert out["drag_per_snapshot"] == pytest.approx(P * math.pi * R ** 2, rel=0.01)
    assert out["front"] == pytest.approx(0.5, abs=0.01) and out["sides"] == pytest.approx(0.5, abs=0.01)
    assert out["back"] == 0.0
    assert out["sliding"] == pytest.approx(0.5, abs=0.01)


def test_the_drag_split_by_contact_age():
    # four contacts along -x: two young (0.5 and 2 t_c) carrying 1 N each, two old (20 and 50 t_c)
    # carrying 3 N each: the long-term share is 6 / 8, the drag-weighted median age 20 t_c
    t_c = 1e-4
    snap = {"c_force": np.array([[-1.0, 0, 0], [-1.0, 0, 0], [-3.0, 0, 0], [-3.0, 0, 0]]),
            "c_normal": np.tile([1.0, 0, 0], (4, 1)), "c_sliding": np.zeros(4, bool),
            "c_age": np.array([0.5, 2.0, 20.0, 50.0]) * t_c}
    out = F.region_split([snap], t_c)
    assert out["long"] == pytest.approx(0.75) and out["age_median_tc"] == pytest.approx(20.0)
    assert math.isnan(F.region_split([snap])["long"])     # no collision time given: no age split


def test_the_decay_length_of_an_exponential():
    u = np.linspace(0, 20, 81)
    R, lam, v = 2.5, 3.25, 1.5
    speed = v * 0.8 * np.exp(-(u - R) / lam)
    assert F.decay_length(u, speed, R, 1.0, v) == pytest.approx(lam, rel=1e-6)
    # a plug (the speed hardly falls over the cell) has no decay length
    assert math.isnan(F.decay_length(u, v * (1 - 0.01 * u), R, 1.0, v))


def test_a_plane_is_in_the_intruder_frame():
    s = _lattice()
    s["x_int"] = np.array([5.0, 6.0, 6.0])
    grid, shape, (u, v) = F.plane(s, "xz", 0.5, (1.0, 10.0))
    assert grid.reshape(*shape, 3)[:, :, 1] == pytest.approx(np.full(shape, 6.0))
    assert u[0] == pytest.approx(-6.0) and v[-1] == pytest.approx(10.0)
    with pytest.raises(ValueError):
        F.plane(s, "yz", 0.5, (0, 1))


@pytest.mark.yade
def test_a_runs_snapshots_hold_what_the_run_computed(ci_inputs, tmp_path):
    """drag.py --fields-every-D on ci (sphere body, 3 m/s): the snapshots fall through the steady
    window; the intruder's listed contacts add up to the force YADE summed on it that step (two
    paths: the interactions one by one, the force container); every contact's branch spans the two
    spheres' radii at most; and the coarse-grained solid fraction of the first snapshot, averaged
    over the x-y plane through the bed's middle away from the intruder, is the bed's phi_bed record
    (a volume over a box, computed another way) within the packing's layering."""
    cfg_p, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_p))
    out = tmp_path / "run"
    run_yade(["yade_scripts/drag.py", cfg_p, bed, f"{shapes}/sphere.stl", "3.0", out, "--contact", "sphere",
              "--fields-every-D", "0.1"])
    m = json.load(open(out / "meta.json"))
    D = cfg["derived"]["D"]
    snaps = F.load_snapshots(str(out))
    w0, w1 = m["window"]
    assert [round(float(s["x"]) / D, 6) for s in snaps] == pytest.approx(
        [round((w0 + k * 0.1 * D) / D, 6) for k in range(len(snaps))], abs=2e-3)
    assert len(snaps) == int(round((w1 - w0) / (0.1 * D))) + 1
    for s in snaps:
        assert len(s["c_force"]) > 0
        assert s["c_force"].sum(0) == pytest.approx(s["F_int"], rel=1e-9, abs=1e-9)
        r = s["radius"]
        assert np.all(np.linalg.norm(s["branch"], axis=1) <= (r[s["pair"][:, 0]] + r[s["pair"][:, 1]]) * (1 + 1e-9))
    s = snaps[0]
    h = pd.read_csv(out / "force.csv")
    Lx, Ly = s["cell"]
    g = np.arange(0.0, Lx, 0.25 * (Lx / 14)), np.arange(0.0, Ly, 0.25 * (Ly / 14))
    X, Y = np.meshgrid(*g, indexing="ij")
    dx = X - s["x_int"][0]
    dx -= Lx * np.round(dx / Lx)
    keep = np.abs(dx) > 0.4 * Lx       # the band farthest from the intruder
    grid = np.stack([X[keep], Y[keep], np.full(keep.sum(), float(s["x_int"][2]))], -1)
    phi = F.coarse_grain(grid, s, w=cfg["bed"]["d_p"])["phi"]
    row = h.iloc[(h.x - float(s["x"])).abs().argmin()]
    assert phi.mean() == pytest.approx(row.phi_bed, abs=0.03)


def test_the_fields_study_refuses_bad_input_before_any_run():
    from studies import fields as study
    from studies import skeleton
    for args, text in ((["--realisations", "0"], "--realisations 0 is out of range (allowed: 1 to 1"),
                       (["--every-D", "0"], "--every-D 0.0 is out of range"),
                       (["--width-dp", "9"], "--width-dp 9.0 is out of range"),
                       (["--velocities", "0.7"], "velocities [0.7] are not of this profile")):
        with pytest.raises(SystemExit) as e:
            skeleton.main(study, ["--profile", "ci", "--report-only"] + args)
        assert text in str(e.value)


@pytest.mark.yade
def test_a_packing_held_at_its_pressure_carries_it(ci_inputs, tmp_path):
    """The ci bed held at 1 kPa by a lid (0.1 of the bed's mass), at rest (one snapshot at the
    drive's first step, after the settle): the coarse-grained sigma_zz averaged over horizontal
    planes between the intruder and the lid is the confining pressure plus the weight above the
    plane over the cell's area (below it: the 2,000-step settle is not a full equilibrium), and the
    force the contacts crossing each plane transmit (the method of planes, no kernel). Run on the
    kept ci bed (reference/inbed_ci), one build whose numbers are known: 0.5-3.2 % below p + W / A
    and 0.02-3.6 % from the planes' force, the most at the plane nearest the lid, where the kernel
    reaches the lid's spheres. The ci bed a test session builds differs build to build (seen on
    others: 2.6-4.3 % below p + W / A, 4-5 % with a lid of the bed's mass; one read 4.0 % from the
    planes' force)."""
    from analysis.config import resolve
    cfg = resolve("ci", overrides={"drag.boundary": "lid", "drag.lid_mass": 0.1, "drag.travel_D": 0.02,
                                   "drag.window_D": [0.0, 0.02], "drag.record_interval_D": 0.02})
    p = tmp_path / "cfg.json"
    p.write_text(json.dumps(cfg))
    _, _, shapes = ci_inputs
    bed = os.path.join(ROOT, "reference", "inbed_ci", "bed", "bed.txt")
    out = tmp_path / "rest"
    run_yade(["yade_scripts/drag.py", p, bed, f"{shapes}/sphere.stl", "0.1", out, "--contact", "sphere",
              "--fields-every-D", "1"])
    (s,) = F.load_snapshots(str(out))
    d, g, p0 = cfg["bed"]["d_p"], cfg["gravity"], cfg["bed"]["pressure"]
    Lx, Ly = s["cell"]
    A = Lx * Ly
    z, r, m = s["pos"][:, 2], s["radius"], s["mass"]
    z_lo, z_hi = s["x_int"][2] + 0.5 * cfg["derived"]["D"] + 0.5 * d, z[s["kind"] == 2].min() - 0.5 * d
    planes = np.arange(z_lo, z_hi, 0.5 * d)
    assert len(planes) >= 2
    X, Y = np.meshgrid(np.arange(0, Lx, 0.25 * d), np.arange(0, Ly, 0.25 * d), indexing="ij")
    i = s["pair"][:, 0]
    zi, zj = z[i], z[i] - s["branch"][:, 2]      # the other sphere by the branch (z is not periodic)
    for zp in planes:
        grid = np.stack([X.ravel(), Y.ravel(), np.full(X.size, zp)], -1)
        szz = F.coarse_grain(grid, s, w=0.5 * d)["sigma"][:, 2, 2].mean()
        h = np.clip(z + r - zp, 0, 2 * r)            # each sphere's cap above the plane
        weight = float((m * (np.pi * h ** 2 * (3 * r - h) / 3) / (4 / 3 * np.pi * r ** 3)).sum() * g)
        crossing = (np.minimum(zi, zj) < zp) & (np.maximum(zi, zj) > zp)
        upward = np.where(zi > zj, 1.0, -1.0) * s["force"][:, 2]   # on the upper sphere from the lower
        assert szz == pytest.approx(p0 + weight / A, rel=0.06)
        assert szz == pytest.approx(upward[crossing].sum() / A, rel=0.04)
