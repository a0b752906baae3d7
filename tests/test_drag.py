"""Drag runs in YADE on the ci profile; the in-bed check of the contact is test_inbed.py."""
import json
import math
import os
import signal
import subprocess
import time

import numpy as np
import pandas as pd
import pytest
from conftest import CI, ROOT, cut_travel, make, run_yade

from analysis import solver
from dragcore import bedfile

pytestmark = pytest.mark.yade


@pytest.fixture()
def free_cfg(ci_inputs, tmp_path):
    """ci config without gravity or settling, for the few-sphere scenes."""
    cfg = json.load(open(ci_inputs[0]))
    cfg["gravity"] = 0.0
    cfg["drag"]["settle_steps"] = 0
    p = tmp_path / "cfg.json"
    p.write_text(json.dumps(cfg))
    return str(p), cfg


def few_sphere_bed(path, cfg, spheres):
    Lx, Ly, Lz = cfg["derived"]["cell"]
    bedfile.write_bed(str(path), (Lx, Ly, 0.0, Lz), list(spheres) + [(0.001, 0.001, 0.001, 0.002, True)], "test")
    return str(path)


def probe(check, *args, contact=None):
    extra = ["--contact", contact] if contact else []
    p = run_yade([os.path.join("tests", "yade_probe.py"), check, *args, *extra])
    line = next(l for l in p.stdout.splitlines() if l.startswith("PROBE "))
    return json.loads(line[6:])


def test_empty_cell_feels_no_force(ci_inputs, free_cfg, tmp_path):
    cfg_path, cfg = free_cfg
    bed = few_sphere_bed(tmp_path / "empty.txt", cfg, [])
    out = tmp_path / "run"
    run_yade(["yade_scripts/drag.py", cfg_path, bed, os.path.join(ci_inputs[2], "sphere.stl"), "2.0", str(out)])
    f = pd.read_csv(out / "force.csv")
    assert len(f) > 10 and (f[["Fx", "Fy", "Fz", "Tx", "Ty", "Tz", "contacts"]].abs().to_numpy().max() == 0)
    assert json.load(open(out / "meta.json"))["F_d_mean"] == 0


@pytest.mark.parametrize("contact", ["single", "sphere", "facets"])
def test_head_on_rebound_is_elastic_for_cohfrictmat(ci_inputs, free_cfg, tmp_path, contact):
    """CohFrictPhys has no dashpot: a sphere hit head-on by the intruder at v leaves at (1 + e) v, e = 1.
    Tolerance 0.5 %: the only dissipation is the integrator's (measured 0.9995). "facets" (raw
    YADE facets, the measurement mode) is here because its collision masks once let spheres pass
    through every facet unseen (F_d = 0 in the bed)."""
    cfg_path, cfg = free_cfg
    Lx, Ly, Lz = cfg["derived"]["cell"]
    x0 = cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"]
    bed = few_sphere_bed(tmp_path / "one.txt", cfg, [(x0 + 0.016, Ly / 2, Lz / 2, 0.002, False)])
    r = probe("rebound", cfg_path, bed, os.path.join(ci_inputs[2], "sphere.stl"), "1.0", str(tmp_path / "o"), contact=contact)
    assert r["e"] == pytest.approx(1.0, abs=5e-3)
    assert abs(r["v_after"][1]) < 1e-9 and abs(r["v_after"][2]) < 1e-9


def test_sphere_ahead_is_hit_while_the_listed_spheres_ride_along(ci_inputs, free_cfg, tmp_path):
    """Neighbour list of the single contact: sphere A beside the intruder moves with it (listed,
    still relative to it), sphere B waits on the axis ahead, outside the proxy at the start. The
    first version rebuilt only when a listed sphere moved skin/2 relative to the intruder, so
    here it never rebuilt and the intruder passed through B (seen in the bed at 0.1 m/s, where
    the spheres in front ride along: `missed` 1). B must leave at about 2 v (e = 1)."""
    cfg_path, cfg = free_cfg
    Lx, Ly, Lz = cfg["derived"]["cell"]
    x0 = cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"]
    R, r = cfg["derived"]["D"] / 2, 0.002
    a = (x0, Ly / 2 + R + r + 0.15e-3, Lz / 2, r, False)  # 0.15 mm off the surface, inside the proxy
    b = (x0 + 0.016, Ly / 2, Lz / 2, r, False)            # 4 mm ahead of the surface, outside it
    bed = few_sphere_bed(tmp_path / "two.txt", cfg, [a, b])
    res = probe("convoy", cfg_path, bed, os.path.join(ci_inputs[2], "sphere.stl"), "1.0", str(tmp_path / "o"),
                contact="single")
    assert res["b_vx_max"] > 1.9, res
    assert res["missed"] == 0, res


@pytest.mark.parametrize("contact", ["single", "sphere"])
def test_head_on_rebound_has_restitution_e_for_mindlin(ci_inputs, free_cfg, tmp_path, contact):
    """drag.law mindlin (Hertz-Mindlin with Table 1's e = 0.9): the sphere leaves at (1 + e) v.
    "sphere": YADE's own Law2_ScGeom_MindlinPhys_Mindlin; "single": the intruder contact's
    Hertz variant. Tolerance 0.01 in e (the integrator adds ~5e-4, measured on the linear law)."""
    cfg_path, cfg = free_cfg
    cfg = json.loads(json.dumps(cfg)); cfg["drag"]["law"] = "mindlin"
    cp = tmp_path / "mindlin.json"; cp.write_text(json.dumps(cfg))
    Lx, Ly, Lz = cfg["derived"]["cell"]
    x0 = cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"]
    bed = few_sphere_bed(tmp_path / "one.txt", cfg, [(x0 + 0.016, Ly / 2, Lz / 2, 0.002, False)])
    r = probe("rebound", str(cp), bed, os.path.join(ci_inputs[2], "sphere.stl"), "1.0", str(tmp_path / "o"), contact=contact)
    assert r["e"] == pytest.approx(cfg["material"]["restitution"], abs=0.01)
    assert abs(r["v_after"][1]) < 1e-9 and abs(r["v_after"][2]) < 1e-9


@pytest.mark.parametrize("law", ["cohfrict", "mindlin"])
def test_oblique_rebound_single_contact_matches_sphere_body(ci_inputs, free_cfg, tmp_path, law):
    """A sphere hit off-axis (impact parameter 6 mm, 30 degrees): the meshed sphere with the
    single-surface contact against YADE's own law on a sphere body. Tangential and rolling terms
    act here. Measured on the ci mesh (0.2 d_p): velocity within 1.3-2.5 %, spin within 3.0 %;
    on a 0.1 d_p mesh within 0.5 % and 4 % (the facet normals tilt the impact by up to 2 deg)."""
    cfg_path, cfg = free_cfg
    cfg = json.loads(json.dumps(cfg)); cfg["drag"]["law"] = law
    cp = tmp_path / "law.json"; cp.write_text(json.dumps(cfg))
    Lx, Ly, Lz = cfg["derived"]["cell"]
    x0 = cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"]
    bed = few_sphere_bed(tmp_path / "one.txt", cfg, [(x0 + 0.016, Ly / 2 + 0.006, Lz / 2, 0.002, False)])
    r = {c: probe("rebound", str(cp), bed, os.path.join(ci_inputs[2], "sphere.stl"), "1.0", str(tmp_path / c), contact=c)
         for c in ("single", "sphere")}
    a, b = r["single"], r["sphere"]
    for k in (0, 1):
        assert a["v_after"][k] == pytest.approx(b["v_after"][k], rel=0.05), (k, a, b)
    assert a["w_after"][2] == pytest.approx(b["w_after"][2], rel=0.05), (a, b)


def test_vtk_snapshots_at_the_chosen_displacements(ci_inputs, free_cfg, tmp_path):
    """drag.vtk_at_D: one VTK of the spheres and one of the intruder mesh, moved to where it is."""
    cfg_path, cfg = free_cfg
    cfg = json.loads(json.dumps(cfg)); cfg["drag"]["vtk_at_D"] = [0.0, 0.25]
    cp = tmp_path / "vtk.json"; cp.write_text(json.dumps(cfg))
    Lx, Ly, Lz = cfg["derived"]["cell"]
    bed = few_sphere_bed(tmp_path / "two.txt", cfg, [(0.045, Ly / 2, Lz / 2, 0.002, False), (0.04, 0.01, 0.01, 0.002, False)])
    out = tmp_path / "run"
    run_yade(["yade_scripts/drag.py", str(cp), bed, os.path.join(ci_inputs[2], "sphere.stl"), "2.0", str(out)])
    spheres = sorted((out / "vtk").glob("bed*.vtk"))
    meshes = sorted((out / "vtk").glob("intruder-*.vtk"))
    assert [m.name for m in meshes] == ["intruder-00000.vtk", "intruder-00250.vtk"]
    assert len(spheres) == 2
    assert "POINTS 3 " in spheres[0].read_text()  # two free spheres and the fixed anchor
    n_tri = len(open(os.path.join(ci_inputs[2], "sphere.stl")).read().split("facet normal")) - 1
    lines = meshes[1].read_text().splitlines()
    assert lines[4] == f"POINTS {3 * n_tri} double"
    xs = [float(l.split()[0]) for l in lines[5:5 + 3 * n_tri]]
    D, x0 = cfg["derived"]["D"], cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"]
    assert (max(xs) + min(xs)) / 2 == pytest.approx(x0 + 0.25 * D, abs=0.02 * D)


def test_force_on_spheres_balances_force_on_intruder(ci_inputs, free_cfg, tmp_path):
    cfg_path, cfg = free_cfg
    Lx, Ly, Lz = cfg["derived"]["cell"]
    x0 = cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"]
    sp = [(x0 + 0.016, Ly / 2 + 0.006, Lz / 2 + 0.003, 0.002, False),
          (x0 + 0.02, Ly / 2 - 0.005, Lz / 2 + 0.004, 0.0019, False),
          (x0 + 0.025, Ly / 2, Lz / 2 - 0.007, 0.0021, False)]
    bed = few_sphere_bed(tmp_path / "few.txt", cfg, sp)
    shape = next(s for s in cfg["derived"]["shapes"] if s != "sphere")
    r = probe("balance", cfg_path, bed, os.path.join(ci_inputs[2], shape + ".stl"), "1.0", str(tmp_path / "o"))
    assert r["steps_with_contact"] > 20
    assert r["worst_relative_imbalance"] < 1e-9


def test_straddling_the_periodic_boundary_matches_unwrapped(ci_inputs, tmp_path):
    cfg_path, bed, shapes = ci_inputs
    cfg = cut_travel(json.load(open(cfg_path)), 0.2, [0.05, 0.2])
    cfg["drag"]["settle_steps"] = 0
    cp = tmp_path / "cfg.json"; cp.write_text(json.dumps(cfg))
    Lx_dp = cfg["bed"]["size_dp"][0]
    stl = os.path.join(shapes, "sphere.stl")
    run_yade(["yade_scripts/drag.py", cp, bed, stl, "1.0", tmp_path / "a", "--x0-dp", "5"])
    shift = Lx_dp - 1 - 5  # the same relative scene with the intruder centred 1 d_p from x = Lx
    run_yade(["yade_scripts/drag.py", cp, bed, stl, "1.0", tmp_path / "b", "--x0-dp", str(Lx_dp - 1), "--shift-dp", str(shift)])
    a, b = pd.read_csv(tmp_path / "a" / "force.csv"), pd.read_csv(tmp_path / "b" / "force.csv")
    ma, mb = (json.load(open(tmp_path / x / "meta.json")) for x in "ab")
    assert ma["removed"] == mb["removed"] > 0
    # The same scene up to the round-off of the shifted coordinates. The intruder straddles x = Lx from
    # the first row (centred 1 d_p from it, radius 2.5 d_p), so the rows before the round-off has grown
    # are the test: measured over 0.6 D, the first 10 of 30 rows within 1e-6 of the peak force, 1e-3 after 14.
    scale = a["F_d"].abs().max()
    assert np.abs(a["F_d"].values[:8] - b["F_d"].values[:8]).max() < 1e-6 * scale
    # After that the round-off grows chaotically, as between any two realisations, and the window
    # means then differ like realisations (seen: 1.3 % here, 11 % on CI's bed, 2.2 block SE there): a
    # statistical comparison of the means would test the realisation spread, not the boundary.


def test_sweep_of_two_velocities(ci_inputs):
    """The profile's sweep through make: each run's time step is the stability rule on the bed it
    ran on (dt_fraction sqrt(m_min / kn_max) with the file's smallest and largest spheres, kn_max of
    the largest against the intruder), the sphere's run lost exactly the bed's spheres that overlap
    a sphere of diameter D at the start (counted here from bed.txt), and F_d grows with v."""
    make("runs")
    cfg = json.load(open(os.path.join(CI, "config.json")))
    (Lx, Ly, z0, z1), spheres = bedfile.read_bed(ci_inputs[1])
    a = np.array(spheres, float)
    E, rho, R = cfg["material"]["young"], cfg["material"]["density"], cfg["derived"]["D"] / 2
    r_lo, r_hi = a[:, 3].min(), a[:, 3].max()
    dt_file = cfg["drag"]["dt_fraction"] * math.sqrt(rho * 4 / 3 * math.pi * r_lo ** 3 / (2 * E * r_hi * R / (r_hi + R)))
    x0 = np.array([cfg["drag"]["start_x_dp"] * cfg["bed"]["d_p"], 0.5 * Ly, 0.5 * (z0 + z1)])
    rel = a[:, :3] - x0
    rel[:, :2] -= np.array([Lx, Ly]) * np.round(rel[:, :2] / np.array([Lx, Ly]))
    overlapping = int((np.linalg.norm(rel, axis=1) < R + a[:, 3]).sum())
    for shape in cfg["derived"]["shapes"]:
        F = []
        for v in cfg["drag"]["velocities"]:
            d = os.path.join(CI, "runs", shape, f"v{v:g}", "x0_y0")
            meta = json.load(open(os.path.join(d, "meta.json")))
            f = pd.read_csv(os.path.join(d, "force.csv"))
            assert list(f.columns) == ["t", "x", "F_d", "Fx", "Fy", "Fz", "Tx", "Ty", "Tz", "contacts", "KE_bed", "steps",
                                  "lid_rise", "F_top", "F_bottom", "phi_bed", "Pz_bed"]
            assert (f.lid_rise == 0).all()     # fixed layers
            assert f["x"].iloc[-1] >= cfg["derived"]["travel"] * (1 - 1e-9)
            assert np.all(np.diff(f["x"]) > 0) and f["steps"].min() > 0
            assert meta["provenance"]["yade"] == "2023.02a" and len(meta["provenance"]["git_commit"]) == 40
            # stable on this bed, and the rule's value to the file's extremes (the config takes the
            # size distribution's bounds, which 2,000 spheres approach to well under 1 %)
            assert meta["dt"] <= dt_file * (1 + 1e-12) and meta["dt"] == pytest.approx(dt_file, rel=0.01)
            if shape == "sphere":   # the mesh of 5,120 faces lies within microns of the sphere
                assert abs(meta["particles"] - (len(a) - overlapping)) <= 1, (meta["particles"], len(a), overlapping)
            assert meta["intruder_contact"]["missed"] == 0
            assert meta["F_d_mean"] > 0 and math.isfinite(meta["F_d_stderr"])
            F.append(meta["F_d_mean"])
        assert F[1] > F[0], (shape, F)


@pytest.mark.parametrize("args, words", [
    (["-1"], ["velocity", "-1", "0 < v <= 100"]),
    (["abc"], ["velocity", "abc"]),
    (["1.0", "--stl", "/nonexistent.stl"], ["STL", "/nonexistent.stl", "make shapes"]),
    (["1.0", "--bed", "/nonexistent.txt"], ["bed file", "/nonexistent.txt", "make bed"]),
])
def test_bad_inputs_fail_clearly(ci_inputs, tmp_path, args, words):
    cfg_path, bed, shapes = ci_inputs
    stl = os.path.join(shapes, "sphere.stl")
    v = args[0]
    if "--stl" in args:
        stl = args[2]
    if "--bed" in args:
        bed = args[2]
    out = tmp_path / "o"
    p = run_yade(["yade_scripts/drag.py", cfg_path, bed, stl, v, out], check=False)
    assert p.returncode != 0
    text = p.stdout + p.stderr
    for w in words:
        assert w in text, (w, text[-500:])
    assert not (out / "meta.json").exists()


def test_truncated_bed_is_refused(ci_inputs, tmp_path):
    cfg_path, bed, shapes = ci_inputs
    lines = open(bed).read().splitlines()
    cut = tmp_path / "cut.txt"
    cut.write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    p = run_yade(["yade_scripts/drag.py", cfg_path, str(cut), os.path.join(shapes, "sphere.stl"), "1.0", tmp_path / "o"],
                 check=False)
    assert p.returncode != 0 and "truncated" in p.stdout + p.stderr
    edited = tmp_path / "edited.txt"
    lines2 = list(lines); lines2[10] = lines2[10].replace("0", "1", 1)
    edited.write_text("\n".join(lines2) + "\n")
    p = run_yade(["yade_scripts/drag.py", cfg_path, str(edited), os.path.join(shapes, "sphere.stl"), "1.0", tmp_path / "o"],
                 check=False)
    assert p.returncode != 0 and "checksum" in p.stdout + p.stderr


def test_bed_file_round_trips_exactly(ci_inputs, tmp_path):
    cell, spheres = bedfile.read_bed(ci_inputs[1])
    out = tmp_path / "copy.txt"
    bedfile.write_bed(str(out), cell, spheres, "ci")
    assert bedfile.read_bed(str(out)) == (cell, spheres)
    assert open(out).read().splitlines()[2:] == open(ci_inputs[1]).read().splitlines()[2:]


def test_killed_run_leaves_nothing_finished_and_reruns(ci_inputs, tmp_path):
    cfg_path, bed, shapes = ci_inputs
    cfg = cut_travel(json.load(open(cfg_path)), 0.3, [0.15, 0.3])   # half of ci's: what is left behind is the test
    cfg_path = tmp_path / "cfg.json"
    cfg_path.write_text(json.dumps(cfg))
    out = tmp_path / "killed"
    cmd = solver.yade("yade_scripts/drag.py", [cfg_path, bed, os.path.join(shapes, "sphere.stl"), "1.0", str(out)], 1)
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    deadline = time.time() + 300
    while not (out / "force.csv.part").exists() and time.time() < deadline:
        time.sleep(0.5)
    time.sleep(2)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    assert (out / "force.csv.part").exists()
    assert not (out / "meta.json").exists() and not (out / "force.csv").exists()
    run_yade(cmd[3:])
    assert (out / "meta.json").exists() and (out / "force.csv").exists()


@pytest.mark.parametrize("boundary, at_rest_dp", [("lid", 0.01), ("pistons", 0.1), ("layer", 0.02)])
def test_a_held_top_layer_holds_the_pressure_at_rest_and_lets_the_bed_dilate(ci_inputs, tmp_path, boundary, at_rest_dp):
    """drag.boundary lid (one rigid body), pistons (each top-layer sphere at its share of the load,
    along z only) and layer (each a free sphere at its share): at rest (settle) the top layer stays
    where the fixed layer was (a rigid lid to 0.01 d_p; the pistons each find their own share's
    equilibrium on the soft ci grains, measured 0.06 d_p down on average; the layer's spheres hold
    each other up, measured 0.004 d_p); driven, the jammed bed dilates and lifts it (measured on ci
    at 1 m/s, 2026-12-20: the lid 0.83 d_p, the pistons 0.26, the layer 0.56 over 0.6 D, F_d 2.5-2.8 N
    against ~160-300 N with the fixed layer; docs/pressure-held.md). The records balance the bed's
    momentum either way."""
    from analysis.config import resolve
    cfg = resolve("ci", overrides={"drag.boundary": boundary, "drag.lid_mass": 1.0 if boundary == "lid" else 0.1})
    p = tmp_path / "cfg.json"
    p.write_text(json.dumps(cfg))
    _, bed, shapes = ci_inputs
    out = tmp_path / "lid"
    run_yade(["yade_scripts/drag.py", p, bed, os.path.join(shapes, "sphere.stl"), "1.0", out, "--contact", "sphere",
              "--fields-every-D", "0.2"])
    m = json.load(open(out / "meta.json"))
    assert m["boundary"] == boundary
    assert m["lid_rise_dp"] > 0.1
    h = pd.read_csv(out / "force.csv")
    assert h.lid_rise.iloc[-1] / cfg["bed"]["d_p"] == pytest.approx(m["lid_rise_dp"], abs=0.05)
    # the rise against the spheres themselves: the top layer's mean height in each field snapshot
    # (every sphere's own position) less its mean height in bed.txt. A snapshot is an instant at the
    # end of a row, a row a mean over its interval: the instant is the mean of the rows either side
    # (exact for a steady rise; measured within 1e-4 d_p for the lid rising 0.05 d_p a row)
    from analysis.coarsegrain import load_snapshots
    (_, _, z0, z1), spheres = bedfile.read_bed(bed)
    sb = np.array(spheres)
    top0 = sb[(sb[:, 4] == 1) & (sb[:, 2] > 0.5 * (z0 + z1)), 2].mean()
    snaps = load_snapshots(str(out))
    assert len(snaps) >= 2
    for sn in snaps:
        rise = sn["pos"][sn["kind"] == 2, 2].mean() - top0
        k = int((h.x - float(sn["x"])).abs().argmin())        # the row that ends at the snapshot
        either_side = 0.5 * (h.lid_rise.iloc[k] + h.lid_rise.iloc[min(k + 1, len(h) - 1)])
        assert rise / cfg["bed"]["d_p"] == pytest.approx(either_side / cfg["bed"]["d_p"], abs=0.01)
    _box_records_balance_the_bed(h, m, cfg, bed)
    settle = tmp_path / "settle"   # the same scene, the intruder at rest for the whole settle only
    run_yade(["yade_scripts/drag.py", p, bed, os.path.join(shapes, "sphere.stl"), "0.001", settle, "--contact", "sphere",
              "--bench-steps", "1", "--settle-steps", "2000"])
    b = json.load(open(settle / "bench.json"))
    assert abs(b["lid_rise_dp"]) < at_rest_dp


def _box_records_balance_the_bed(h, m, cfg, bed):
    """The box records against what is known without them. Newton's second law on the free bed
    (no damping while driven): its z momentum changes by the impulse of the layers' and the
    intruder's forces less its weight, so the weight that the records imply, (impulse - dPz) / T,
    is the free bed's weight from bed.txt (less the spheres the intruder took out). And the solid
    fraction at the start is the bed's interior phi, which bed.py measures another way (slabs of
    the bed's middle), within the layering near the walls."""
    (_, _, _, _), spheres = bedfile.read_bed(bed)
    s = np.array(spheres)
    free = s[:, 4] == 0
    m_free = 4.0 / 3.0 * math.pi * s[free, 3] ** 3 * cfg["material"]["density"]
    weight = m_free.mean() * m["free"] * cfg["gravity"]     # the removed spheres at the mean mass
    rows = h.iloc[1:]                 # from the end of the first row, where Pz_bed is first read
    T = float((rows.steps * m["dt"]).sum())
    impulse = float(((rows.F_bottom - rows.F_top - rows.Fz) * rows.steps * m["dt"]).sum())
    implied = (impulse - (h.Pz_bed.iloc[-1] - h.Pz_bed.iloc[0])) / T
    assert implied == pytest.approx(weight, rel=0.01)
    summary = json.load(open(os.path.join(os.path.dirname(bed), "bed_summary.json")))
    assert h.phi_bed.iloc[0] == pytest.approx(summary["phi_interior"], abs=0.01)
    if m["boundary"] in ("lid", "pistons", "layer"):   # the bed dilates: phi falls as the top layer rises
        assert h.phi_bed.iloc[-1] < h.phi_bed.iloc[0]


def test_a_shorter_travel_is_the_first_rows_of_a_longer_run(ci_inputs, tmp_path):
    """studies/travel.py reads a shorter travel off a finished run's first rows: that is exact only
    if nothing before x depends on how far the run goes. Checked bit for bit at one thread (YADE
    is reproducible there), the single contact on the rough shape, 3 m/s, 0.2 D against 0.4 D."""
    cfg_p, bed, shapes = ci_inputs
    stl = os.path.join(shapes, "df2.6_rr0.2_s1.stl")
    out = {}
    for travel_D in (0.2, 0.4):   # whole numbers of ci's 0.02 D rows (the config requires it)
        c = cut_travel(json.load(open(cfg_p)), travel_D, [0.05, travel_D])
        cp = tmp_path / f"t{travel_D}.json"; cp.write_text(json.dumps(c))
        run_yade(["yade_scripts/drag.py", cp, bed, stl, "3.0", tmp_path / f"t{travel_D}"], timeout=1200)
        out[travel_D] = pd.read_csv(tmp_path / f"t{travel_D}" / "force.csv")
    short, long_ = out[0.2], out[0.4]
    assert len(long_) > len(short) >= 5
    assert short.equals(long_.iloc[:len(short)].reset_index(drop=True))
