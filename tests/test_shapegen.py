"""Shape generator against analytic answers (docs/shapes.md convention)."""
import math

import numpy as np
import pytest
from scipy.special import sph_harm_y

import shapegen
from shapegen.harmonics import descriptors_of, full_coefficients

D_P = 0.004
D = 5 * D_P


def mesh_volume(V, F):
    """The enclosed volume from the triangles alone (divergence theorem), not the shape's own number."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def closed_and_oriented(F):
    """Every edge in exactly two triangles, traversed once each way: a closed, consistently wound surface."""
    directed = [(int(F[i, k]), int(F[i, (k + 1) % 3])) for i in range(len(F)) for k in range(3)]
    seen = set(directed)
    return len(seen) == len(directed) and all((b, a) in seen for a, b in directed)


@pytest.fixture(scope="module")
def sphere_by_mesh():
    return {h: shapegen.make_shape(None, 0.0, 0, D_P, 5.0, h, 30) for h in (0.2, 0.1, 0.05)}


@pytest.mark.parametrize("h", [0.2, 0.1, 0.05])
def test_sphere_volume_and_projected_area(sphere_by_mesh, h):
    s = sphere_by_mesh[h]
    # Volume is imposed by scaling: only round-off remains, counted from the triangles here.
    V, F = np.asarray(s.mesh.vertices), np.asarray(s.mesh.faces)
    assert mesh_volume(V, F) == pytest.approx(math.pi * D ** 3 / 6, rel=1e-9)
    # A_p: an inscribed polyhedron rescaled to the sphere's volume differs from the
    # circle by O((h/R)^2) ~ 1e-3 at h = 0.2 d_p; the raster adds ~1e-4.
    assert s.info["A_p"] == pytest.approx(math.pi * D ** 2 / 4, rel=3e-3)
    assert closed_and_oriented(F)
    # mean edge within 15 % of the requested size (icosphere levels are powers of 2)
    assert s.info["edge_length"]["mean"] == pytest.approx(h * D_P, rel=0.15)
    assert s.info["recovered"]["R_r"] < 1e-6


def test_reality_condition_gives_real_radius():
    c = shapegen.draw_coefficients(2.4, 0.1, seed=3, degree=8)
    th, ph = np.meshgrid(np.linspace(0.1, 3.0, 7), np.linspace(-3, 3, 9))
    total = np.zeros(th.shape, complex)
    for n in range(9):
        cn = full_coefficients(c, n)
        for k, m in enumerate(range(-n, n + 1)):
            total += cn[k] * sph_harm_y(n, m, th, ph)
    assert np.max(np.abs(total.imag)) < 1e-12
    np.testing.assert_allclose(total.real, shapegen.evaluate_radius(c, th, ph), atol=1e-12)
    for n in range(1, 9):
        cn = full_coefficients(c, n)
        m = np.arange(-n, n + 1)
        np.testing.assert_allclose(cn[::-1], (-1.0) ** m * np.conj(cn), atol=1e-15)


@pytest.mark.parametrize("df", [2.2, 2.4, 2.6])
@pytest.mark.parametrize("rr", [0.05, 0.1, 0.2])
def test_exact_descriptor_targets_before_meshing(df, rr):
    c = shapegen.draw_coefficients(df, rr, seed=1, degree=30)
    Dn = descriptors_of(c)
    T = shapegen.target_descriptors(df, rr, 30)
    np.testing.assert_allclose(Dn, T, rtol=1e-12, atol=1e-15)
    assert Dn[1] == 0
    slope = np.polyfit(np.log(np.arange(2, 31)), np.log(Dn[2:]), 1)[0]
    assert slope == pytest.approx(-2 * (3 - df), abs=1e-9)
    assert math.sqrt(np.sum(Dn[2:] ** 2)) / Dn[0] == pytest.approx(rr, rel=1e-12)


@pytest.mark.parametrize("df", [2.2, 2.4, 2.6])
@pytest.mark.parametrize("rr", [0.05, 0.1, 0.2])
def test_recovery_after_meshing(df, rr):
    s = shapegen.make_shape(df, rr, 1, D_P, 5.0, 0.1, 30)
    rec = s.info["recovered"]
    # The shapes' tolerances: D_f +-0.05, R_r +-5 % relative at the default mesh.
    assert rec["D_f"] == pytest.approx(df, abs=0.05)
    assert rec["R_r"] == pytest.approx(rr, rel=0.05)
    V, F = np.asarray(s.mesh.vertices), np.asarray(s.mesh.faces)
    assert mesh_volume(V, F) == pytest.approx(math.pi * D ** 3 / 6, rel=5e-3)
    assert np.linalg.norm(V, axis=1).min() == pytest.approx(s.info["r_min"]) and s.info["r_min"] > 0 and closed_and_oriented(F)
    assert abs(np.mean(s.mesh.vertices, axis=0)).max() < 0.05 * D  # centred
    assert np.allclose(s.mesh.center_mass, 0, atol=1e-9)


def test_coarse_and_fine_mesh_work():
    for h in (0.2, 0.05):
        s = shapegen.make_shape(2.6, 0.2, 1, D_P, 5.0, h, 30)
        V, F = np.asarray(s.mesh.vertices), np.asarray(s.mesh.faces)
        assert closed_and_oriented(F) and mesh_volume(V, F) == pytest.approx(math.pi * D ** 3 / 6, rel=1e-9)
        assert s.info["recovered"]["D_f"] == pytest.approx(2.6, abs=0.05) and s.info["recovered"]["R_r"] == pytest.approx(0.2, rel=0.05)


def test_determinism():
    a = shapegen.make_shape(2.6, 0.2, 7, D_P, 5.0, 0.2, 30)
    b = shapegen.make_shape(2.6, 0.2, 7, D_P, 5.0, 0.2, 30)
    c = shapegen.make_shape(2.6, 0.2, 8, D_P, 5.0, 0.2, 30)
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
    assert not np.allclose(a.mesh.vertices, c.mesh.vertices)


@pytest.mark.parametrize("args, words", [
    ((2.0, 0.1), ["D_f = 2.0", "(2, 3)"]),
    ((3.2, 0.1), ["D_f = 3.2", "(2, 3)"]),
    ((2.5, -0.1), ["R_r = -0.1", ">= 0"]),
    ((2.5, 5.0), ["R_r = 5.0", "no star-shaped draw"]),
])
def test_bad_inputs_rejected(args, words):
    with pytest.raises(shapegen.ShapeError) as e:
        shapegen.make_shape(args[0], args[1], 1, D_P, 5.0, 0.2, 30)
    for w in words:
        assert w in str(e.value)


def test_mesh_too_coarse_for_degree():
    with pytest.raises(shapegen.ShapeError) as e:
        shapegen.make_shape(2.6, 0.2, 1, D_P, 5.0, 0.4, 30)
    assert "0.4 d_p cannot resolve degree N = 30" in str(e.value)


def test_cli_writes_stl_and_sidecar(tmp_path, root):
    import json
    import subprocess
    import sys

    import trimesh
    p = subprocess.run([sys.executable, "-m", "shapegen", "--df", "2.6", "--rr", "0.2", "--seed", "1",
                        "--mesh-dp", "0.2", "--out", str(tmp_path)], cwd=root, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    stl = tmp_path / "df2.6_rr0.2_s1.stl"
    assert stl.read_text().startswith("solid")
    m = trimesh.load(str(stl))
    info = json.loads((tmp_path / "df2.6_rr0.2_s1.json").read_text())
    assert m.volume == pytest.approx(info["volume"], rel=1e-5)
    for k in ("A_p", "r_min", "r_max", "edge_length", "faces", "watertight", "recovered", "inputs"):
        assert k in info
    bad = subprocess.run([sys.executable, "-m", "shapegen", "--df", "3.5", "--rr", "0.2", "--out", str(tmp_path / "b")],
                         cwd=root, capture_output=True, text=True)
    assert bad.returncode == 2 and "D_f = 3.5" in bad.stderr and not (tmp_path / "b").exists()
