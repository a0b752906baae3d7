"""The pieces that make a step cheaper or a wait readable, checked for what they must keep.

- the grid search of the single contact finds exactly the brute-force candidate pairs;
- ETAs come from the measured rate (drag/bed progress, the sweep), "unknown" without one;
- the benchmark's machinery runs on ci (`--tiny`) and writes its table; speed is never asserted.
"""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from dragcore import bedfile
from dragcore.intruder_contact import SurfaceContact, closest_point_on_triangles, read_ascii_stl
from dragcore.progress import Progress

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def brute_pairs(sc, rel, r):
    """The candidate rule by brute force over every triangle: closest point within r + skin."""
    out = set()
    for k in range(len(rel)):
        p = np.repeat(rel[k:k + 1], len(sc.tri), axis=0)
        q = closest_point_on_triangles(p, sc.tri[:, 0], sc.tri[:, 1], sc.tri[:, 2])
        for t in np.nonzero(np.linalg.norm(p - q, axis=1) < r[k] + sc.skin)[0]:
            out.add((k, int(t)))
    return out


@pytest.mark.parametrize("rough", [False, True])
def test_grid_search_finds_exactly_the_brute_force_pairs(tmp_path, rough):
    from shapegen import write_shape
    from shapegen.mesh import make_shape
    shape = make_shape(2.6 if rough else None, 0.2 if rough else 0.0, 1, 0.004, 5.0, 0.2, 30)
    tris = read_ascii_stl(write_shape(shape, str(tmp_path), "s"))
    rng = np.random.default_rng(3)
    n = 150
    r = 0.002 * (1 + 0.05 * rng.uniform(-1, 1, n))
    u = rng.normal(size=(n, 3)); u /= np.linalg.norm(u, axis=1)[:, None]
    R = np.linalg.norm(tris.reshape(-1, 3), axis=1)
    dist = rng.uniform(R.min() - 0.001, R.max() + 0.003, n)   # inside, touching and beyond the surface
    rel = u * (dist + r)[:, None]
    law = dict(young=1e8, ks_over_kn=0.3, friction=0.5, rolling_friction=0.01, R_eq=0.01, density=2460.0, beta=0.0)
    sc = SurfaceContact(tris, {i: float(r[i]) for i in range(n)}, law, (1.0, 1.0), 0.0002)
    sc.rebuild(list(range(n)), rel, np.zeros(3))
    got = set(zip(sc.pair_sphere.tolist(), sc.pair_tri.tolist()))
    want = brute_pairs(sc, rel, r)
    assert len(want) > 200   # the test sees contacts
    assert got == want
    # sphere-major and ascending, as the per-step code expects
    assert np.all(np.diff(sc.pair_sphere) >= 0)
    assert np.array_equal(sc.pair_count, np.bincount(sc.pair_sphere, minlength=n))


def test_closest_point_regions_against_a_dense_sampling():
    """Every Voronoi region of the triangle (face, 3 edges, 3 vertices): the closest point is at
    most as far as the best of a dense sampling of the triangle, and on the triangle."""
    rng = np.random.default_rng(5)
    a, b, c = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.2, 0.9, 0])
    p = rng.uniform(-1, 2, (400, 3))
    A, B, C = (np.repeat(v[None], len(p), 0) for v in (a, b, c))
    q = closest_point_on_triangles(p, A, B, C)
    s, t = np.meshgrid(np.linspace(0, 1, 201), np.linspace(0, 1, 201))
    m = s + t <= 1
    samples = a + np.outer(s[m], b - a) + np.outer(t[m], c - a)
    best = np.sqrt(((p[:, None, :] - samples[None]) ** 2).sum(-1)).min(1)
    d = np.linalg.norm(p - q, axis=1)
    assert np.all(d <= best + 1e-12)
    assert np.all(d >= best - 0.01)        # the sampling's own resolution
    assert np.allclose(q[:, 2], 0)


def test_progress_eta_is_the_recent_rate(monkeypatch, capsys):
    now = [1000.0]
    monkeypatch.setattr("dragcore.progress.time.time", lambda: now[0])
    p = Progress("x", every=0.0, window=50.0, min_rate_s=5.0)
    p(0.01, "a")
    assert "ETA unknown" in capsys.readouterr().out     # no rate before min_rate_s
    # slow start (1 %/10 s for 100 s), then 1 %/s: the ETA follows the recent rate
    f = 0.0
    for k in range(10):
        now[0] += 10.0; f += 0.01; p(f, "slow")
    for k in range(60):
        now[0] += 1.0; f += 0.01; p(f, "fast")
    out = capsys.readouterr().out.strip().splitlines()[-1]
    eta = float(out.split("ETA")[1].split()[0])
    assert eta == pytest.approx((1 - f) / 0.01, rel=0.05)   # ~30 s, not the whole-run average (~115 s)


def test_progress_without_a_known_end_prints_no_eta(capsys):
    Progress("bed compact", every=0.0, known_end=False)(0.001, "sigma_zz 900 Pa")
    out = capsys.readouterr().out
    assert "ETA " not in out and "no ETA" in out and "%" not in out


def test_sweep_eta_from_finished_runs(tmp_path):
    from analysis.config import resolve
    from analysis.sweep import remaining_seconds
    cfg = resolve("ci")
    assert remaining_seconds(cfg, [], [("sphere", 1.0)], 1) is None
    done = [{"us_per_particle_step": 1.0, "particles": 1000}]
    d = cfg["derived"]
    steps = d["travel"] / (1.0 * d["dt"]) + cfg["drag"]["settle_steps"]
    assert remaining_seconds(cfg, done, [("sphere", 1.0)], 1) == pytest.approx(1e-3 * steps)
    # two runs at 0.5 m/s cost four times one at 1 m/s in drive steps; two at a time halve the wall
    two = remaining_seconds(cfg, done, [("a", 0.5), ("b", 0.5)], 2)
    assert two == pytest.approx(1e-3 * (2 * d["travel"] / (0.5 * d["dt"]) + 2 * cfg["drag"]["settle_steps"]) / 2)
    (tmp_path / "cfg.json").write_text(json.dumps(cfg))
    p = subprocess.run([sys.executable, "-m", "analysis.sweep", str(tmp_path / "cfg.json"), str(tmp_path)],
                       cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0 and "ETA unknown" in p.stdout


def test_tiled_bed_repeats_the_cell(tmp_path):
    cell = (0.01, 0.02, 0.0, 0.05)
    spheres = [(0.001, 0.019, 0.01, 0.002, False), (0.009, 0.001, 0.02, 0.0021, True)]
    c2, s2 = bedfile.tile(cell, spheres, 2, 3)
    assert c2 == pytest.approx((0.02, 0.06, 0.0, 0.05))
    assert len(s2) == 12
    xs = sorted(round(s[0], 6) for s in s2 if s[3] == 0.002)
    assert xs == [0.001] * 3 + [0.011] * 3
    assert sum(s[4] for s in s2) == 6
    assert all(0 <= s[0] < c2[0] and 0 <= s[1] < c2[1] for s in s2)
    path = tmp_path / "bed.txt"
    bedfile.write_bed(str(path), c2, s2)
    assert bedfile.read_bed(str(path)) == (c2, s2)
    with pytest.raises(ValueError, match="tile counts"):
        bedfile.tile(cell, spheres, 0, 1)


@pytest.mark.yade
def test_benchmark_machinery_on_ci(ci_inputs, tmp_path):
    out = tmp_path / "bench"
    p = subprocess.run([sys.executable, "-m", "studies.benchmark", "--profile", "ci", "--tiny", "--steps", "100",
                        "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    t = pd.read_csv(out / "table.csv")
    assert set(t.case) == {"bed", "sphere", "single_m0.2"}
    assert (t.us_per_particle_step > 0).all() and (t.steps == 100).all()
    assert t.loc[t.case == "bed", "overhead_vs_bed"].iloc[0] == 0
    assert (t.loc[t.case != "bed", "intruder_ms_per_step"] > 0).all()
    eng = pd.read_csv(out / "engines.csv")
    assert {"InteractionLoop", "collider", "newton", "intruder"} <= set(eng.engine)
    assert "surface_kernel.py" in (out / "profile_single_m0.2.txt").read_text()   # the contact's step, profiled
    assert (out / "table.md").read_text().count("\n| default |") == 3
    for case in ("bed", "sphere"):   # a benchmark writes no result files
        run = out / "runs" / "default" / f"{case}_t1_r0"
        assert not (run / "meta.json").exists() and not (run / "force.csv").exists()
