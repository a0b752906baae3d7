"""The ci bed, as `make bed PROFILE=ci` builds it."""
import json
import math
import os
import subprocess

import numpy as np
import pytest
from conftest import CI, ROOT, make

from dragcore import bedfile

pytestmark = pytest.mark.yade


@pytest.fixture(scope="module", params=["kept", "built"])
def bed(request, tmp_path_factory):
    """The ci bed the suite runs on (`make bed` copies the kept one, reference/beds/, so the suite's
    bed-dependent outcomes are one build's), and a bed that bed.py builds anew in this session from
    the same config (BED_FROM=): the checks below hold for both."""
    if request.param == "kept":
        make("bed")
        root = CI
    else:
        res = str(tmp_path_factory.mktemp("built"))
        p = subprocess.run(["make", "--no-print-directory", "PROFILE=ci", f"RESULTS={res}", "BED_FROM=", "bed"], cwd=ROOT,
                           capture_output=True, text=True)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
        assert "copied the kept bed" not in p.stdout
        root = os.path.join(res, "ci")
    d = os.path.join(root, "bed")
    cfg = json.load(open(os.path.join(root, "config.json")))
    return cfg, json.load(open(os.path.join(d, "bed_summary.json"))), bedfile.read_bed(os.path.join(d, "bed.txt"))


def test_phi_recomputed_from_the_file(bed):
    """The interior solid fraction from bed.txt alone, each sphere's slice between the planes
    integrated here (pi (R^2 z - z^3 / 3)), not by bed.py's code: equal to the summary's and
    inside the profile's tolerance; the count then follows from the file's own radii."""
    cfg, s, ((Lx, Ly, z0, z1), spheres) = bed
    b = cfg["bed"]
    t = b["fixed_layer_dp"] * b["d_p"]
    lo_z, hi_z = z0 + t, z1 - t
    vol = 0.0
    for _, _, z, r, _ in spheres:
        lo, hi = max(lo_z, z - r) - z, min(hi_z, z + r) - z
        if hi > lo:
            vol += math.pi * (r * r * (hi - lo) - (hi ** 3 - lo ** 3) / 3)
    phi = vol / (Lx * Ly * (hi_z - lo_z))
    assert phi == pytest.approx(s["phi_interior"], rel=1e-9)
    assert abs(phi - b["phi"]) <= b["phi_tolerance"]
    # the whole cell, walls included, is looser than its interior (measured on ci: 0.583 against 0.598)
    whole = sum(4 / 3 * math.pi * sp[3] ** 3 for sp in spheres) / (Lx * Ly * (z1 - z0))
    assert phi - 0.05 < whole < phi
    assert len(spheres) == s["particles"]


def test_no_overlap_beyond_the_stated_fraction(bed):
    cfg, s, (cell, spheres) = bed
    assert s["max_overlap_dp"] <= cfg["bed"]["overlap_max"]
    # independent check from the file itself (periodic in x and y)
    P = np.array([sp[:3] for sp in spheres]); R = np.array([sp[3] for sp in spheres])
    L = np.array(cell[:2])
    worst = 0.0
    for i in range(len(P)):
        d = P[i + 1:] - P[i]
        d[:, :2] -= L * np.round(d[:, :2] / L)
        ov = R[i] + R[i + 1:] - np.linalg.norm(d, axis=1)
        if ov.size:
            worst = max(worst, ov.max())
    assert worst / cfg["bed"]["d_p"] <= cfg["bed"]["overlap_max"]
    # YADE measured its overlap one Newton step before the positions were saved: agree to 1e-3
    assert worst / cfg["bed"]["d_p"] == pytest.approx(s["max_overlap_dp"], rel=1e-3, abs=1e-9)


def test_fixed_layers_where_they_should_be(bed):
    cfg, s, ((Lx, Ly, z0, z1), spheres) = bed
    t = cfg["bed"]["fixed_layer_dp"] * cfg["bed"]["d_p"]
    z = np.array([sp[2] for sp in spheres]); f = np.array([sp[4] for sp in spheres])
    assert np.all(f == ((z < z0 + t) | (z > z1 - t)))
    assert f.sum() == s["fixed"] > 0
    # about two layers each side: fixed count near 2 * t * Lx * Ly * phi / v_sphere
    expect = 2 * t * Lx * Ly * cfg["bed"]["phi"] / (math.pi / 6 * cfg["bed"]["d_p"] ** 3)
    assert 0.7 * expect < f.sum() < 1.3 * expect
    x = np.array([sp[0] for sp in spheres]); y = np.array([sp[1] for sp in spheres])
    assert x.min() >= 0 and x.max() < Lx and y.min() >= 0 and y.max() < Ly


def test_particle_count_and_sizes(bed):
    cfg, s, (_, spheres) = bed
    d = 2 * np.array([sp[3] for sp in spheres]) / cfg["bed"]["d_p"]
    assert d.min() >= 1 - cfg["bed"]["psd_halfwidth"] - 1e-12 and d.max() <= 1 + cfg["bed"]["psd_halfwidth"] + 1e-12
    assert abs(len(spheres) - cfg["derived"]["n_particles_estimate"]) < 0.02 * len(spheres)


def test_stress_recomputed_from_the_file(bed):
    """sigma_zz from bed.txt alone: the normal forces kn * overlap (CohFrictMat's kn = 2 E r1 r2 /
    (r1 + r2), the ci law) carried across horizontal planes of the interior, against what vertical
    balance demands of a laterally periodic bed: the target 1 kPa plus the weight of the free
    spheres above the plane. The shear forces are not in the file: measured on ci the normal part
    exceeds the balance by 6.7 to 10.0 % at the seven planes (the shear forces carry the rest
    against the load). Bound: that 10 % plus the plate's own tolerance (bed.pressure_tolerance,
    5 %) plus 5 %: 20 %. A bed at 0.5 or 2 kPa, or a wrong stiffness, fails."""
    from scipy.spatial import cKDTree
    cfg, s, ((Lx, Ly, z0, z1), spheres) = bed
    assert cfg["drag"]["law"] == "cohfrict"
    a = np.array(spheres)
    P, R, fixed = a[:, :3], a[:, 3], a[:, 4] > 0
    box = np.array([Lx, Ly, 4 * (z1 - z0)])
    q = P - [0, 0, z0 - (z1 - z0)]
    pairs = cKDTree(q % box, boxsize=box).query_pairs(2 * R.max(), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = P[j] - P[i]
    d[:, :2] -= np.array([Lx, Ly]) * np.round(d[:, :2] / np.array([Lx, Ly]))
    dist = np.linalg.norm(d, axis=1)
    ov = R[i] + R[j] - dist
    c = ov > 0
    i, j, d, dist, ov = i[c], j[c], d[c], dist[c], ov[c]
    E = cfg["material"]["young"]
    Fz = 2 * E * R[i] * R[j] / (R[i] + R[j]) * ov * np.abs(d[:, 2]) / dist
    area = Lx * Ly
    weight = 4 / 3 * math.pi * R ** 3 * cfg["material"]["density"] * cfg["gravity"]
    d_p, t = cfg["bed"]["d_p"], cfg["bed"]["fixed_layer_dp"] * cfg["bed"]["d_p"]
    ratios = []
    for zc in np.linspace(z0 + t + d_p, z1 - t - d_p, 7):
        across = (np.minimum(P[i, 2], P[j, 2]) < zc) & (np.maximum(P[i, 2], P[j, 2]) >= zc)
        expected = cfg["bed"]["pressure"] + weight[~fixed & (P[:, 2] >= zc)].sum() / area
        ratios.append(Fz[across].sum() / area / expected)
    print("sigma_zz normal part / balance per plane:", [f"{r:.3f}" for r in ratios])
    bound = 0.10 + cfg["bed"]["pressure_tolerance"] + 0.05
    assert all(abs(r - 1) < bound for r in ratios), ratios
