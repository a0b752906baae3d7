"""The sphere case in LIGGGHTS and YADE, compared (ci profile: small bed, two velocities)."""
import json
import math
import os
import re
import subprocess
import sys

import pandas as pd
import pytest
from conftest import ROOT, cut_travel

from liggghts import deck

pytestmark = pytest.mark.liggghts


def _kept_a():
    return json.load(open(os.path.join(ROOT, "reference", "validation_pieces_ci", "mesh", "comparison_a.json")))[0]


def ramp_bounds():
    """The loading ramps' YADE / LIGGGHTS - 1 over the kept 14 realisations: their mean ± 4 sd (about -6.5 to +4.5 %)."""
    import statistics
    r = _kept_a()["ramp_rel_diffs"]
    m, sd = statistics.mean(r), statistics.stdev(r)
    return m - 4 * sd, m + 4 * sd


def paired_bound(n):
    """5 % + 4 sd of an n-pair mean, the sd of one pair from the kept 14 realisations (about 31 % for n = 3)."""
    kept = _kept_a()
    sd_pair = kept["paired_se"] * math.sqrt(len(kept["paired_rel_diffs"]))
    return 0.05 + 4 * sd_pair / math.sqrt(n)


def test_missing_liggghts_is_an_error_that_says_how_to_install(ci_inputs, tmp_path):
    cfg, bed, shapes = ci_inputs
    env = dict(os.environ, PATH=os.path.dirname(sys.executable))  # no /usr/bin: no liggghts
    p = subprocess.run([sys.executable, "-m", "liggghts.run", cfg, bed, os.path.join(shapes, "sphere.stl"), "1.0",
                        str(tmp_path / "o"), "--law", "hertz"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert p.returncode != 0
    assert "make setup" in p.stderr and "apt-get install" in p.stderr
    assert not (tmp_path / "o" / "meta.json").exists()


def test_deck_is_generated_from_the_config_and_the_bed(ci_inputs, tmp_path):
    cfg_path, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_path))
    cfg["drag"]["settle_damping"] = 0.0
    info = deck.make(cfg, bed, os.path.join(shapes, "sphere.stl"), 1.0, "matched", str(tmp_path))
    text = (tmp_path / "in.drag").read_text()
    mt = cfg["derived"]["matched"]
    kn = re.search(r"property/global kn peratomtypepair 3 (.*)", text).group(1).split()
    assert [float(x) for x in kn] == [mt["kn"], mt["kn"], mt["kn_wall"]] * 2 + [mt["kn_wall"]] * 3
    assert f"timestep {cfg['derived']['dt']!r}" in text
    assert "move/mesh mesh cad linear 1.0 0.0 0.0" in text
    n_atoms = int((tmp_path / "data.bed").read_text().splitlines()[2].split()[0])
    assert n_atoms == info["particles"]
    # the same removal as the YADE run: drag.py's function on the same bed (a YADE ci run removes 126)
    cell, arr, x0, gone = deck.removal(cfg, bed, os.path.join(shapes, "sphere.stl"))
    assert n_atoms == len(arr) - int(gone.sum()) and gone.sum() > 0


def test_the_sphere_intruder_deck_is_one_frozen_atom_driven_at_v(ci_inputs, tmp_path):
    cfg_path, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_path))
    cfg["drag"]["settle_damping"] = 0.0
    stl = os.path.join(shapes, "sphere.stl")
    info = deck.make(cfg, bed, stl, 1.0, "matched", str(tmp_path), intruder="sphere")
    text = (tmp_path / "in.drag").read_text()
    assert "mesh/surface" not in text and "move/mesh" not in text
    assert "velocity intr set 1.0 0.0 0.0 units box" in text and "variable Fx equal f_fint[1]" in text
    # its force summed before gravity and the freeze (which zeroes it), frozen with the layers
    lines = text.splitlines()
    assert lines.index("fix fint intr setforce NULL NULL NULL") < next(i for i, x in enumerate(lines) if x.startswith("fix grav"))
    assert "group frozen union fixed intr" in text and "fix frz frozen freeze" in text
    rows = (tmp_path / "data.bed").read_text().splitlines()
    n_atoms = int(rows[2].split()[0])
    assert n_atoms == info["particles"] + 1                      # the bed as the mesh run's, and the intruder
    last = rows[-1].split()
    assert last[1] == "3" and float(last[2]) == cfg["derived"]["D"]
    assert [float(x) for x in last[4:7]] == info["x0"]
    with pytest.raises(deck.DeckError, match="allowed 0"):
        deck.make(cfg, bed, stl, 1.0, "matched", str(tmp_path / "r"), restart_every=100, intruder="sphere")


@pytest.mark.parametrize("change, words", [
    ({"law": "lennard-jones"}, ["lennard-jones", "allowed matched, matched_damped, hertz"]),
    ({"settle_damping": 0.5}, ["settle_damping = 0.5", "allowed: 0"]),
    ({"start_x_dp": 0.5}, ["start_x_dp = 0.5", "inside the cell"]),
])
def test_bad_deck_inputs_are_refused(ci_inputs, tmp_path, change, words):
    cfg_path, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_path))
    cfg["drag"]["settle_damping"] = change.get("settle_damping", 0.0)
    cfg["drag"]["start_x_dp"] = change.get("start_x_dp", cfg["drag"]["start_x_dp"])
    with pytest.raises(deck.DeckError) as e:
        deck.make(cfg, bed, os.path.join(shapes, "sphere.stl"), 1.0, change.get("law", "matched"), str(tmp_path / "d"))
    for w in words:
        assert w in str(e.value)
    assert not (tmp_path / "d" / "in.drag").exists()


def test_cross_solver_validation(ci_inputs, tmp_path):
    """A: YADE and LIGGGHTS solving the same equations agree (window mean over three
    realisations within 5 % or 2 combined SE; every loading ramp, x <= 0.1 D, and the paired mean
    within the bounds the kept realisation spread gives, ramp_bounds and paired_bound).
    B: the dashpot, the paper's laws (profile E) in LIGGGHTS and the project's YADE law are
    reported; their numbers must be finite, positive and grow with v, and the softer laws must read
    well below the matched springs on the bed those springs compressed."""
    out = tmp_path / "validation"
    # Table-1-E runs (dt 1e-7 s, the costliest) are left to `make validate`: on this bed they are not a
    # state of the paper (docs/validation.md); their deck is checked in test_table1_deck_uses_table1_e_and_dt
    p = subprocess.run([sys.executable, "-m", "studies.validate", "--profile", "ci", "--jobs", "2", "--skip-table1",
                        "--out", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=3600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    for f in ("report.md", "validation.csv", "summary.csv", "validation.png", "config.json"):
        assert (out / f).is_file(), f
    comp = json.load(open(out / "comparison_a.json"))
    assert sorted(c["velocity"] for c in comp) == [1.0, 3.0]
    for c in comp:
        print(f"v = {c['velocity']:g} m/s: YADE/LIGGGHTS - 1 paired over {len(c['paired_rel_diffs'])} realisations "
              f"{100 * c['paired_mean']:+.1f} +- {100 * c['paired_se']:.1f} %, loading ramps {c['ramp_rel_diffs']}")
        # each loading ramp within 4 sd of the mean the kept 14 realisations measured (their mean -1.0 %, sd 1.4 %:
        # LIGGGHTS' mesh contact is the stronger one on the curved mesh, docs/validation.md; with no mesh the
        # ramps agree within 2 %): a wrong law or a wrong start is tens of per cent off
        lo, hi = ramp_bounds()
        assert all(lo <= x <= hi for x in c["ramp_rel_diffs"]), (c["ramp_rel_diffs"], lo, hi)
        assert c["window_ok"], c
        # paired (same bed and start in both solvers), against the spread measured over 14 realisations
        # at 1 m/s (reference/validation_pieces_ci, the larger of the two velocities' spreads): the check's
        # 5 % plus 4 sd of a mean over this run's realisations. More fails; less is reported.
        assert abs(c["paired_mean"]) < paired_bound(len(c["paired_rel_diffs"])), c
    summ = pd.read_csv(out / "summary.csv")
    assert sorted(map(tuple, summ[["solver", "law"]].drop_duplicates().to_numpy())) == [
        ("liggghts", "hertz"), ("liggghts", "hooke"), ("liggghts", "matched"), ("liggghts", "matched_damped"),
        ("yade", "cohfrict"), ("yade", "matched")]
    for (solver, law), g in summ.groupby(["solver", "law"]):
        g = g.sort_values("velocity")
        assert len(g) == 2, (solver, law)
        assert all(math.isfinite(x) and x > 0 for x in g.F_d_mean), (solver, law, list(g.F_d_mean))
        assert all(math.isfinite(x) and x >= 0 for x in g.F_d_se), (solver, law, list(g.F_d_se))
        assert g.F_d_mean.iloc[1] > g.F_d_mean.iloc[0], (solver, law, list(g.F_d_mean))
    # B's one effect far above the realisation spread: the bed was compressed under the matched
    # springs, and LIGGGHTS' hertz and hooke at the profile's E are 15-50x softer at these overlaps, so
    # the same bed sits at a lower stress under them and drags 4-5x less (record/validation.md, B:
    # 0.20-0.28 of matched at 1 and 3 m/s). Half of matched is twice that ratio; a law that reaches the
    # matched springs' stiffness (a wrong E or a wrong stiffness rule in the deck) lands above it.
    by = summ.set_index(["solver", "law", "velocity"]).F_d_mean
    for law in ("hertz", "hooke"):
        for v in (1.0, 3.0):
            assert by["liggghts", law, v] < 0.5 * by["liggghts", "matched", v], (law, v, by["liggghts", law, v],
                                                                                 by["liggghts", "matched", v])
    check_box_balance(out, ci_inputs[1])


def check_box_balance(out, bed):
    """The fixed layers' forces in LIGGGHTS' force.csv, against the bed's momentum balance over the
    drive: the floor's push minus the top layer's and the intruder's z force carries the free
    spheres' weight (from bed.txt, not from the code that wrote the columns), within 4 SE of the
    rows' mean (the bed's momentum swings from row to row). On ci that SE is 1.5 N against a
    weight of 1.2 N: it catches a wrong sign or a wrong layer (seen: -825 N), not an offset below
    about 6 N (the YADE runs' Pz_bed closes their balance to 1 %; LIGGGHTS does not write it)."""
    import numpy as np

    from dragcore import bedfile
    cfg = json.load(open(out / "config.json"))
    _, s = bedfile.read_bed(bed)
    a = np.array(s, float).reshape(-1, 5)
    m_free = 4 / 3 * np.pi * a[a[:, 4] == 0, 3] ** 3 * cfg["material"]["density"]
    runs = sorted(d for d in out.glob("*/liggghts_matched_damped/v*_s*") if d.is_dir())   # not the runs' .log files
    assert runs
    for d in runs:
        meta = json.load(open(d / "meta.json"))
        h = pd.read_csv(d / "force.csv")
        # the removed spheres are free ones (the deck refuses to remove a fixed one): their mean mass off
        W = (m_free.sum() - meta["removed"] * m_free.mean()) * cfg["gravity"]
        bal = h.F_bottom - h.F_top - h.Fz
        se = bal.std(ddof=1) / math.sqrt(len(bal))
        print(f"{d.name}: floor - top - intruder {bal.mean():.3g} +- {se:.2g} N, free weight {W:.3g} N, "
              f"top layer {h.F_top.mean():.3g} N")
        assert abs(bal.mean() - W) <= 4 * se, (d.name, bal.mean(), se, W)
        assert (h.lid_rise == 0).all()


def test_table1_deck_uses_table1_e_and_dt(ci_inputs, tmp_path):
    """The *_table1 laws: Table 1's E and dt (validation.law_young, law_dt), hard_particles, the
    paper's e and the epsd rolling dashpot; hertz at the profile's E uses the profile's dt."""
    cfg_path, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_path))
    cfg["drag"]["settle_damping"] = 0.0
    for law, E, dt in (("hertz_table1", cfg["validation"]["law_young"], cfg["validation"]["law_dt"]),
                       ("hertz", cfg["material"]["young"], cfg["derived"]["dt"])):
        d = tmp_path / law
        deck.make(cfg, bed, os.path.join(shapes, "sphere.stl"), 3.0, law, str(d))
        text = (d / "in.drag").read_text()
        assert f"youngsModulus peratomtype {E!r} {E!r} {E!r}" in text
        assert f"timestep {dt!r}" in text and "hard_particles yes" in text
        assert "pair_style gran model hertz tangential history rolling_friction epsd" in text
        e, rd = cfg["material"]["restitution"], cfg["validation"]["rolling_damping"]
        assert f"coefficientRestitution peratomtypepair 3 {' '.join([repr(e)] * 9)}" in text
        assert f"coefficientRollingViscousDamping peratomtypepair 3 {' '.join([repr(float(rd))] * 9)}" in text


def test_deck_refuses_a_ramped_start(ci_inputs, tmp_path):
    """The LIGGGHTS deck drives at constant velocity: a config with a start-up ramp is refused, not run unlike YADE."""
    cfg_p, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_p))
    cfg["drag"]["settle_damping"] = 0.0
    cfg["drag"]["ramp_D"] = 0.1
    with pytest.raises(deck.DeckError, match="drag.ramp_D = 0.1"):
        deck.make(cfg, bed, os.path.join(shapes, "sphere.stl"), 1.0, "matched", str(tmp_path / "d"))
    assert not (tmp_path / "d").exists()


def test_a_killed_run_resumes_from_its_restart_file(ci_inputs, tmp_path):
    """--restart-every: a run killed during its drive, started again, resumes from the newest
    complete restart file (not from the start), its rows before the restart are the uninterrupted
    run's and the first rows after it match closely: LIGGGHTS' granular restarts are not bitwise
    (its docs: the first force of a resumed run uses full-step velocities)."""
    cfg_path, bed, shapes = ci_inputs
    cfg = cut_travel(json.load(open(cfg_path)), 0.3, [0.1, 0.3])
    cfg["drag"].update(settle_damping=0.0, settle_steps=200)
    cp = tmp_path / "cfg.json"
    cp.write_text(json.dumps(cfg))
    stl = os.path.join(shapes, "sphere.stl")
    n_rec = int(round(cfg["derived"]["record_interval"] / (1.0 * cfg["derived"]["dt"])))
    every = 3 * n_rec

    def cmd(out):
        return [sys.executable, "-m", "liggghts.run", str(cp), bed, stl, "1.0", str(out), "--law", "matched_damped",
                "--restart-every", str(every)]
    whole = tmp_path / "whole"
    subprocess.run(cmd(whole), cwd=ROOT, check=True, capture_output=True, timeout=900)
    killed = tmp_path / "killed"
    work = tmp_path / "killed.work"
    p = subprocess.Popen(cmd(killed), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    import signal
    import time
    t0 = time.time()
    while time.time() - t0 < 600:   # kill once the first restart file is known complete (a later row)
        rows = (work / "force.txt").read_text().split("\n") if (work / "force.txt").exists() else []
        steps = [int(r.split()[0]) for r in rows if r and not r.startswith("#")]
        if steps and steps[-1] > every:
            os.killpg(p.pid, signal.SIGKILL)
            break
        time.sleep(0.02)
    p.wait()
    assert not (killed / "meta.json").exists(), "the run finished before it could be killed: lengthen the travel"
    r = subprocess.run(cmd(killed), cwd=ROOT, check=True, capture_output=True, text=True, timeout=900)
    assert "resuming v=1 from drive step" in r.stdout
    m = json.load(open(killed / "meta.json"))
    assert m["resumed_from_steps"] and m["resumed_from_steps"][0] >= every
    a = pd.read_csv(whole / "force.csv"); b = pd.read_csv(killed / "force.csv")
    assert len(a) == len(b) and (a.x == b.x).all()
    k = int(round(m["resumed_from_steps"][0] / n_rec))          # rows before the restart: the same run
    assert (a.F_d[:k] == b.F_d[:k]).all()
    # the first rows after it agree to round-off grown for a few hundred steps, then the two part
    # like twin realisations (6 % by 0.24 D further), as YADE's twins do. Measured, as a fraction of
    # the peak, rows 1-4 after the restart: 7e-5, 7e-5, 3e-4, 2.5e-4 on one ci bed; 1.6e-4, 1.8e-4,
    # 5.8e-4, 2.8e-3 on another (CI's). So the first two rows are held to 1e-3; a mesh restored at
    # the wrong place or lost contact histories show there at order one.
    scale = a.F_d.abs().max()
    assert (a.F_d[k:k + 2] - b.F_d[k:k + 2]).abs().max() < 1e-3 * scale
    assert not work.exists()


def _leg_file(path, steps, cut=False, value=0.1):
    text = "# Time-averaged data\n# TimeStep v_Fx\n" + "".join(f"{s} {s * value:.6g}\n" for s in steps)
    path.write_text(text + ("12000 1.2" if cut else ""))   # a kill inside a write: no newline


def test_rows_of_resumed_legs_replace_later_rows_and_drop_a_cut_line(tmp_path):
    from liggghts.run import read_rows
    _leg_file(tmp_path / "force.txt", [2000, 4000, 6000, 8000], cut=True)
    _leg_file(tmp_path / "force.4000.txt", [6000, 8000, 10000], value=0.2)
    state = {"legs": [{"from_step": -1, "force_file": "force.txt"}, {"from_step": 4000, "force_file": "force.4000.txt"}]}
    rows = read_rows(str(tmp_path), state)
    assert [int(r[0]) for r in rows] == [2000, 4000, 6000, 8000, 10000]
    assert rows[2][1] == pytest.approx(1200.0)          # the resumed leg's row, not the killed leg's
    assert read_rows(str(tmp_path), {"legs": state["legs"][:1]})[-1][0] == 8000   # the cut line is not a row


def test_restart_files_are_pruned_to_the_newest_complete_one(tmp_path):
    from liggghts.run import usable_restart
    _leg_file(tmp_path / "force.txt", [2000, 4000, 6000, 8000])
    for s in (2000, 4000, 6000, 8000):
        (tmp_path / f"drive.{s}.restart").write_text("x")
    state = {"legs": [{"from_step": -1, "force_file": "force.txt"}]}
    step, path = usable_restart(str(tmp_path), state)
    # 8000 has no later row yet (it may be half written): kept, not used; 6000 is used; older ones go
    assert step == 6000 and path.endswith("drive.6000.restart")
    assert sorted(p.name for p in tmp_path.glob("drive.*.restart")) == ["drive.6000.restart", "drive.8000.restart"]
    (tmp_path / "force.txt").write_text("# header only\n")
    assert usable_restart(str(tmp_path), state) == (None, None)


def test_the_cross_checks_verdict_is_paired():
    """The same-realisation ratios decide: +9.0 ± 1.6 % differs from 5 %, +2 ± 2 % agrees, +4 ± 4.7 %
    is unresolved; the unpaired means' tolerance would call all three agree."""
    from studies.validate import paired_verdict
    assert paired_verdict(0.090, 0.016) == "differ"
    assert paired_verdict(0.02, 0.02) == "agree" and paired_verdict(-0.02, 0.02) == "agree"
    assert paired_verdict(0.04, 0.047) == "unresolved"
    assert paired_verdict(0.04, float("nan")) == "n/a"


def test_the_lid_holds_the_bed_alike_in_both_solvers(ci_inputs, tmp_path):
    """drag.boundary lid (the held scene's top: one rigid body along z at p Lx Ly, 0.1 of the free
    bed's mass, its own spheres' weight) in the LIGGGHTS deck against drag.py's, the matched law, the
    ci bed and start, 0.2 D at 1 m/s: the loading ramp (x <= 0.1 D) and the lid's rise at the end,
    LIGGGHTS / YADE - 1, within the bounds the kept fixed-layer cross-check's spread gives its ramps
    (ramp_bounds; the rise is driven by the same contact forces). Measured on the kept ci bed: ramp
    -0.6 %, rise -0.5 %."""
    from conftest import run_yade

    from dragcore.steady import loading_mean
    cfg_path, bed, shapes = ci_inputs
    cfg = cut_travel(json.load(open(cfg_path)), 0.2, [0.1, 0.2])
    cfg["drag"].update(boundary="lid", lid_mass=0.1, settle_damping=0.0)
    cp = tmp_path / "lid.json"
    cp.write_text(json.dumps(cfg))
    stl = os.path.join(shapes, "sphere.stl")
    p = subprocess.run([sys.executable, "-m", "liggghts.run", str(cp), bed, stl, "1.0", str(tmp_path / "lig"), "--law", "matched"],
                       cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    run_yade(["yade_scripts/drag.py", cp, bed, stl, "1.0", tmp_path / "yade", "--law", "matched"], timeout=900)
    lig, yade = (pd.read_csv(tmp_path / k / "force.csv") for k in ("lig", "yade"))
    meta = json.load(open(tmp_path / "lig" / "meta.json"))
    assert meta["boundary"] == "lid" and meta["lid"]["spheres"] > 0
    D = cfg["derived"]["D"]
    lo, hi = ramp_bounds()
    ramp = loading_mean(yade.x, yade.F_d, D) / loading_mean(lig.x, lig.F_d, D) - 1     # as ramp_bounds: YADE / LIGGGHTS - 1
    rise = yade.lid_rise.iloc[-1] / lig.lid_rise.iloc[-1] - 1
    print(f"lid: ramp YADE / LIGGGHTS - 1 = {100 * ramp:+.2f} %, rise {1e3 * yade.lid_rise.iloc[-1]:.4g} against "
          f"{1e3 * lig.lid_rise.iloc[-1]:.4g} mm ({100 * rise:+.2f} %); bounds {100 * lo:+.1f} to {100 * hi:+.1f} %")
    assert yade.lid_rise.iloc[-1] > 0.05 * cfg["bed"]["d_p"]            # the lid moved: the test can see it
    assert lo <= ramp <= hi and lo <= rise <= hi


@pytest.mark.parametrize("boundary,law,words", [
    ("pistons", "matched", ["drag.boundary = 'pistons'", "allowed: fixed, lid"]),
    ("lid", "hertz", ["law 'hertz' with drag.boundary = 'lid'", "allowed with the lid: matched"])])
def test_a_boundary_the_deck_cannot_hold_is_refused(ci_inputs, tmp_path, boundary, law, words):
    """The deck never runs fixed layers for a scene that asks another top (it once did, silently)."""
    cfg_path, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_path))
    cfg["drag"].update(boundary=boundary, settle_damping=0.0)
    with pytest.raises(deck.DeckError) as e:
        deck.make(cfg, bed, os.path.join(shapes, "sphere.stl"), 1.0, law, str(tmp_path / "d"))
    for w in words:
        assert w in str(e.value)
    assert not (tmp_path / "d" / "in.drag").exists()


def test_the_lids_mass_load_and_start_from_the_bed(ci_inputs):
    """deck.lid_of against the bed file by hand: the top fixed spheres weigh lid_mass x the free
    ones, the added forces sum to -p Lx Ly + (M_lid - M_own) g, z0 their mass centre."""
    import numpy as np

    from dragcore import bedfile
    cfg_path, bed, _ = ci_inputs
    cfg = json.load(open(cfg_path))
    cfg["drag"]["lid_mass"] = 0.1
    (Lx, Ly, z0, z1), sph = bedfile.read_bed(bed)
    arr = np.array([[s[0], s[1], s[2], s[3], 1.0 if s[4] else 0.0] for s in sph])
    keep = np.arange(len(arr))
    split = 0.5 * (z0 + z1)
    lid = deck.lid_of(cfg, (Lx, Ly, z0, z1), arr, keep, split)
    rho, vol = cfg["material"]["density"], 4 / 3 * math.pi * arr[:, 3] ** 3
    top, free = (arr[:, 4] > 0) & (arr[:, 2] > split), arr[:, 4] == 0
    assert lid["spheres"] == top.sum() and lid["density"] * vol[top].sum() == pytest.approx(0.1 * rho * vol[free].sum())
    m_own = rho * vol[top].sum()
    assert lid["force_each"] * top.sum() == pytest.approx(-cfg["bed"]["pressure"] * Lx * Ly + (lid["mass"] - m_own) * cfg["gravity"])
    assert lid["z0"] == pytest.approx(np.average(arr[top, 2], weights=vol[top]))
