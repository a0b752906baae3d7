"""Stability on hard cases, sized for CI on the ci bed: the fastest velocity of
Table 1, a time step above the stability limit, the impulsive against the ramped start and the
roughest shape at the finest mesh. The stated bounds: no non-finite force, no
sphere missed by the contact search, no sphere through the intruder (the largest intruder-sphere
overlap below a quarter of d_p, half a radius), and an unstable integration stopped by the
watchdog with a message and no result files.

Measured (docs/record/convergence.md): at E = 1e8 (quick, ci) and 10 m/s the rough shape's largest overlap
is 0.11 d_p, 3x the head-on impact estimate v sqrt(m/k): the soft profiles are not accurate at
10 m/s (quick stops at 5 m/s). That is a finding about E = 1e8, not a failure of the run. At
Table 1's E = 1e10 (the kept reference bed) it is 0.0099 d_p."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, run_yade

pytestmark = pytest.mark.yade
MAX_OVERLAP_DP = 0.25   # no sphere through the intruder (r / 2)


@pytest.mark.parametrize("contact", ["single", "sphere"])
def test_ten_metres_per_second(ci_inputs, tmp_path, contact):
    cfg_p, bed, shapes = ci_inputs
    stl = os.path.join(shapes, "sphere.stl" if contact == "sphere" else "df2.6_rr0.2_s1.stl")
    out = tmp_path / "run"
    run_yade(["yade_scripts/drag.py", cfg_p, bed, stl, "10.0", out, "--contact", contact], timeout=1200)
    m = json.load(open(out / "meta.json"))
    h = pd.read_csv(out / "force.csv")
    d_p = m["config"]["bed"]["d_p"]
    # energy: the bed cannot gain more kinetic energy than the intruder's work on it, W = sum of each
    # row's mean F_d times its travel (v is constant), at any row (the bed's elastic and potential
    # energy at rest are small against W at 10 m/s); the run's own abort is only at 10 W
    W = np.cumsum(h.F_d * np.diff(np.r_[0.0, h.x]))
    gained = h.KE_bed - h.KE_bed.iloc[0]
    print(f"work {W.iloc[-1]:.3g} J, bed kinetic energy gained at most {gained.max():.3g} J "
          f"({gained.max() / W.iloc[-1]:.0%} of the work)")
    assert (gained <= W).all(), (gained.max(), W.iloc[-1])
    assert W.iloc[-1] > 0 and h.x.iloc[-1] >= m["travel"] * (1 - 1e-9)
    if contact == "single":   # the roughest shape of the ci grid, the fastest velocity
        ic = m["intruder_contact"]
        assert ic["missed"] == 0 and ic["dropped_pairs"] == 0
        assert ic["max_overlap"] < MAX_OVERLAP_DP * d_p, ic["max_overlap"] / d_p


def test_ten_metres_per_second_at_table1_stiffness(ci_inputs, tmp_path):
    """10 m/s at Table 1's E = 1e10 and dt = 1e-7 s (the paper profile on the reference's kept base
    bed), the roughest ci shape through the single contact, 0.3 D: stable, nothing through the
    intruder, and the overlap far below E = 1e8's 0.11 d_p: the impact estimate v sqrt(m/k) falls
    as E^-1/2, so 0.011 d_p expected; the bound is 0.025 d_p. Measured: 0.0099 d_p (x11 below
    E = 1e8's), F_d 6,594 +- 150 N over 0.1-0.3 D (a transient window), 123 s on one core."""
    from analysis.config import bed_key, resolve
    _, _, shapes = ci_inputs
    cfg = resolve("paper", overrides={"bed.size_dp": [15, 12.5, 30], "drag.settle_damping": 0.0, "drag.travel_D": 0.3,
                                      "drag.window_D": [0.1, 0.3], "drag.velocities": [10.0], "drag.threads": 1})
    assert cfg["material"]["young"] == 1e10 and cfg["derived"]["dt"] == 1e-7
    # the reference's base bed, kept in the repository under this config's bed key (the reference
    # finds it the same way): built at 1 kPa under Table 1's E, so no bed build here
    kept_bed = os.path.join(ROOT, "reference", "beds", bed_key(cfg))
    assert os.path.isfile(os.path.join(kept_bed, "bed.txt")), f"no kept bed for this config's key in {kept_bed}"
    bed_e = json.load(open(os.path.join(kept_bed, "bed_summary.json")))["young_final"]
    assert bed_e == cfg["material"]["young"], "the kept bed must be Table 1's stiffness"
    cp = tmp_path / "cfg.json"; cp.write_text(json.dumps(cfg))
    out = tmp_path / "run"
    run_yade(["yade_scripts/drag.py", cp, os.path.join(kept_bed, "bed.txt"), os.path.join(shapes, "df2.6_rr0.2_s1.stl"),
              "10.0", out], timeout=1800)
    m = json.load(open(out / "meta.json"))
    h = pd.read_csv(out / "force.csv")
    d_p = cfg["bed"]["d_p"]
    ic = m["intruder_contact"]
    print(f"E 1e10, 10 m/s: F_d {m['F_d_mean']:.4g} +- {m['F_d_stderr']:.2g} N, largest overlap {ic['max_overlap'] / d_p:.4f} d_p, "
          f"{m['wall_time_s']:.0f} s")
    assert h[["F_d", "Fx", "Fy", "Fz", "KE_bed"]].notna().all().all()
    assert math.isfinite(m["F_d_mean"]) and m["F_d_mean"] > 0
    assert h.x.iloc[-1] >= m["travel"] * (1 - 1e-9)
    assert ic["missed"] == 0 and ic["dropped_pairs"] == 0
    assert ic["max_overlap"] < 0.025 * d_p, ic["max_overlap"] / d_p


def test_time_step_above_the_stability_limit_is_stopped(ci_inputs, tmp_path):
    cfg_p, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_p))
    # the config refuses dt > 0.3 sqrt(m/k) (analysis/config.py); this writes the JSON by hand, as a
    # user bypassing the loader would, to check the run's own watchdog
    cfg["derived"]["dt"] = 2.5 * cfg["derived"]["t_c"]
    p = tmp_path / "cfg.json"
    p.write_text(json.dumps(cfg))
    out = tmp_path / "run"
    r = run_yade(["yade_scripts/drag.py", p, bed, os.path.join(shapes, "sphere.stl"), "1.0", out, "--contact", "sphere"],
                 check=False, timeout=1200)
    assert r.returncode != 0
    assert "unstable" in r.stdout + r.stderr and "2.5 sqrt(m_min/kn_max)" in r.stdout + r.stderr
    assert not (out / "meta.json").exists() and not (out / "force.csv").exists()


def test_impulsive_and_ramped_start_give_the_same_window_mean(ci_inputs, tmp_path):
    """The paper's intruder starts at constant velocity (drag.ramp_D = 0, an impulsive start); a ramp
    (the speed rising linearly in time over 0.2 D) must change only the transient. The ramp's
    kinematics are exact (x(t) of every row); the window means of the two runs, the same bed and
    start, part chaotically like any two realisations, so they are held to the measured paired
    spread on this bed: sd 13 % at 1 m/s (docs/intruder-contact.md, the sphere body and its 4 um
    twin), 4 sd = 50 %. A start-up that left its mark on the window by more than that fails."""
    cfg_p, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_p))
    stl = os.path.join(shapes, "sphere.stl")
    v, ramp_D = 1.0, 0.2
    runs = {}
    for name, ramp in (("impulsive", 0.0), ("ramped", ramp_D)):
        c = json.loads(json.dumps(cfg))
        c["drag"]["ramp_D"] = ramp
        cp = tmp_path / f"{name}.json"; cp.write_text(json.dumps(c))
        run_yade(["yade_scripts/drag.py", cp, bed, stl, repr(v), tmp_path / name], timeout=1800)
        runs[name] = (json.load(open(tmp_path / name / "meta.json")), pd.read_csv(tmp_path / name / "force.csv"))
    D = cfg["derived"]["D"]
    (mi, hi), (mr, hr) = runs["impulsive"], runs["ramped"]
    # kinematics as YADE integrated them: the collider's proxy, moved by the speed the schedule sets
    # each step, ends where the analytic schedule puts the intruder (x = v t^2 / (2 t_r) over the ramp,
    # t_r = 2 ramp_D D / v, then v (t - t_r / 2)) at the last step, to a few steps' travel v dt
    t_r = 2 * ramp_D * D / v
    for m, ramp in ((mi, 0.0), (mr, t_r)):
        t_end = m["steps_driven"] * m["dt"]
        x_end = v * t_end - (0.5 * v * ramp if ramp else 0.0)
        assert m["proxy_travel"] == pytest.approx(x_end, abs=3 * v * m["dt"]), (m["proxy_travel"], x_end)
    assert len(hr) == len(hi) and hr.x.iloc[-1] >= mr["travel"] * (1 - 1e-9)
    rel = mr["F_d_mean"] / mi["F_d_mean"] - 1
    print(f"window F_d: impulsive {mi['F_d_mean']:.4g} +- {mi['F_d_stderr']:.2g} N, ramped {mr['F_d_mean']:.4g} +- "
          f"{mr['F_d_stderr']:.2g} N ({100 * rel:+.1f} %); first 0.1 D: impulsive {hi.F_d[hi.x <= 0.1 * D].mean():.4g} N, "
          f"ramped {hr.F_d[hr.x <= 0.1 * D].mean():.4g} N")
    assert abs(rel) < 0.5


def test_roughest_shape_at_the_finest_mesh(ci_inputs, tmp_path):
    """The roughest ci shape at 0.05 d_p (81,920 faces) against Table 1's 0.1 d_p (20,480), single
    contact, 3 m/s on the ci bed, through studies.mesh (its machinery checked on the way), over
    the loading ramp (0.2 D), where the two meshes compare paired and reproducibly (two starts 4 um
    apart agree within 1 % there); past it the histories part chaotically and the largest overlap of
    a run is an extreme of the jammed bed's load, not of the mesh (over 0.6 D: 0.064 and 0.097 d_p).
    Bounds: finite forces, no sphere missed or pair dropped, no sphere centre through the surface
    (largest overlap below r/2), and no mesh-made spike: the finer mesh's largest overlap within
    1.5x the 0.1 d_p mesh's. A contact's force follows its overlap (linear normal law, no dashpot,
    the tangential force capped at mu F_n), so a spike of the contact shows there. The largest
    row-to-row jump of F_d is not bounded: it is the bed's (contacts made and lost: one at the
    run's largest overlap is tens of newtons), and its ratio between two runs is one of two extremes
    (3.2-6.0 times the median jump at every mesh over four realisations, reference/mesh_ci; a clean
    clone's bed read 2.7 and 5.8 at 0.1 and 0.05 d_p, the largest jump where 2.7 contacts were lost
    and regained at equal overlaps). Measured over 0.2 D (docs/record/convergence.md): overlaps 0.040 and
    0.042 d_p, and 0.050 and 0.050 d_p on another build of the ci bed; the finer mesh reads 5-18 %
    lower in the ramp (a mesh effect on the rough shape, not a spike)."""
    study = tmp_path / "mesh.yaml"
    study.write_text("shapes: [df2.6_rr0.2_s1]\nmeshes_dp: [0.1, 0.05]\nvelocities: [3.0]\nshifts_x_dp: [0.0]\n"
                     "record_interval_D: 0.005\ntravel_D: 0.2\nwindow_D: [0.1, 0.2]\n")
    p = subprocess.run([sys.executable, "-m", "studies.mesh", "--profile", "ci", "--study", str(study),
                        "--out", str(tmp_path / "mesh"), "--jobs", "2"], cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    df = pd.read_csv(tmp_path / "mesh" / "mesh.csv").set_index("mesh_dp")
    print(df[["faces", "F_load", "F_early", "F_window", "max_overlap_dp", "max_jump_N", "max_jump_rel", "multi_patch_steps"]])
    assert set(df.index) == {0.1, 0.05} and df.loc[0.05, "faces"] > 3 * df.loc[0.1, "faces"]
    assert df.finite.all() and (df.missed == 0).all() and (df.dropped_pairs == 0).all()
    assert (df.max_overlap_dp < MAX_OVERLAP_DP).all()
    assert df.loc[0.05, "max_overlap_dp"] < 1.5 * df.loc[0.1, "max_overlap_dp"]
    assert (tmp_path / "mesh" / "report.md").read_text().count("| df2.6_rr0.2_s1 |") == 2
    assert (tmp_path / "mesh" / "mesh.png").stat().st_size > 10000
