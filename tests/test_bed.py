"""The ci bed, as `make bed PROFILE=ci` builds it (issue 4)."""
import json
import math
import os

import numpy as np
import pytest

from conftest import ROOT, make

from dragcore import bedfile

pytestmark = pytest.mark.yade


@pytest.fixture(scope="module")
def bed(request):
    make("bed")
    d = os.path.join(ROOT, "results", "ci", "bed")
    cfg = json.load(open(os.path.join(ROOT, "results", "ci", "config.json")))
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


def test_phi_and_stress_within_tolerance(bed):
    cfg, s, _ = bed
    b = cfg["bed"]
    assert abs(s["phi_interior"] - b["phi"]) <= b["phi_tolerance"]
    assert abs(s["sigma_zz_plate"] - b["pressure"]) <= b["pressure_tolerance"] * b["pressure"]
    assert s["unbalanced"] < b["unbalanced_max"] and s["kinetic_relative"] < b["kinetic_max"]
    assert s["problems"] == []
    # final height: the profile's, give or take what the phi tolerance allows
    assert abs(s["height_dp"] - b["size_dp"][2]) <= b["size_dp"][2] * b["phi_tolerance"] / b["phi"] + 0.5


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
