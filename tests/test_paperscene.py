"""studies.paperscene: the paper's claims in its own scene from kept reference studies, judged on
drag laws whose answer is known (an exact quadratic above 1 m/s, and a linear law)."""
import json
import math

import pandas as pd
import pytest
import yaml

from analysis import fits
from studies import paperscene, skeleton

RUNS_HEAD = "velocity,shift_x_dp,F_d,F_d_block_se,trend_rel,F_top_over_pA,F_bottom_over_pA"   # studies.paperbox's runs.csv, in part


def _study(tmp_path, name, F, shape="sphere"):
    d = tmp_path / name
    d.mkdir(parents=True)
    (d / "study.yaml").write_text(yaml.safe_dump({"name": name, "profile": "paper", "shape": shape,
                                                  "overrides": {"drag.travel_D": 1.2, "drag.window_D": [0.4, 1.2]}}))
    rows = ["velocity,n,F_d,F_d_se,se_kind,not_steady,particles,wall_time_s,us_per_particle_step"]
    runs = [RUNS_HEAD]
    for v, f in F.items():
        rows.append(f"{v},1,{f},{0.01 * f},one run's block SE (understates the spread),0,100,10.0,0.2")
        runs.append(f"{v},0.0,{f},{0.01 * f},0.0,,")
    (d / "summary.csv").write_text("\n".join(rows) + "\n")
    (d / "runs.csv").write_text("\n".join(runs) + "\n")
    return str(d)


def test_an_exact_eq3_above_1_m_s_is_judged_quadratic(tmp_path):
    # F = F_0 + a2 v^2 above 1 m/s, F_0 the 1 m/s point: the fit returns a2 and R^2 = 1, the local
    # exponents of F - F_0 are 2
    F0, a2 = 500.0, 60.0
    F = {1.0: F0, **{v: F0 + a2 * v ** 2 for v in (3.0, 5.0, 10.0)}}
    cfg, t = paperscene.load_study(_study(tmp_path, "quad", F))
    a, s, r2 = fits.eq3_from(t, paperscene.F0_AT)
    assert a == pytest.approx(a2, rel=1e-9) and r2 == pytest.approx(1.0)
    # the drag's own exponent, F_0 left in: below 2 by F_0's share
    want = [math.log(F[b] / F[a]) / math.log(b / a) for a, b in ((1.0, 3.0), (3.0, 5.0), (5.0, 10.0))]
    assert [e[2] for e in fits.raw_exponents(t)] == pytest.approx(want)
    text, _ = paperscene.summary(cfg, t, ["quad"])
    assert "sphere 3-5 m/s: 2.00 ± " in text and "sphere 5-10 m/s: 2.00 ± " in text and "| yes (every exponent within 1.6-2.4" in text
    assert "sphere " + ", ".join(f"{a:g}-{b:g} m/s {e:.2f}" for a, b, e in zip((1, 3, 5), (3, 5, 10), want)) + "." in text
    assert "no point below 1 m/s" in text and "no common steady velocity" in text


def test_a_linear_law_is_not_quadratic(tmp_path):
    # F - F_0 = 200 (v - 1): the exponent between v1 and v2 is ln((v2 - 1) / (v1 - 1)) / ln(v2 / v1)
    cfg, t = paperscene.load_study(_study(tmp_path, "lin", {v: 500.0 + 200.0 * (v - 1) for v in (1.0, 3.0, 5.0, 10.0)}))
    want = [math.log(4 / 2) / math.log(5 / 3), math.log(9 / 4) / math.log(10 / 5)]
    text, _ = paperscene.summary(cfg, t, ["lin"])
    assert f"sphere 3-5 m/s: {want[0]:.2f}" in text and f"sphere 5-10 m/s: {want[1]:.2f}" in text
    assert "| **no** (every exponent within 1.6-2.4" in text


def test_the_shape_effect_is_judged_in_combined_se(tmp_path, monkeypatch):
    monkeypatch.setenv("INTRUDER_RESULTS", str(tmp_path / "results"))
    side = tmp_path / "results" / "paper" / "shapes"
    side.mkdir(parents=True)
    (side / "df2.6_rr0.2_s1.json").write_text(json.dumps({"A_p": 4e-4}))
    cfg, ts = paperscene.load_study(_study(tmp_path, "s", {1.0: 100.0, 3.0: 300.0}))
    _, tr = paperscene.load_study(_study(tmp_path, "r", {1.0: 101.0, 3.0: 400.0}, shape="df2.6_rr0.2_s1"))
    assert ts.A_p.iloc[0] == pytest.approx(math.pi * cfg["derived"]["R_eq"] ** 2) and tr.A_p.iloc[0] == 4e-4
    text, _ = paperscene.summary(cfg, pd.concat([ts, tr]), ["s", "r"])
    # SEs are 1 % of F: 1 m/s +1 N over hypot(1, 1.01) = +0.7 SE, 3 m/s +100 N over 5 N = +20 SE
    assert "1 m/s: +1 N (+0.7 SE), 3 m/s: +100 N (+20.0 SE) | unresolved (" in text


def test_a_rough_shape_without_its_area_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("INTRUDER_RESULTS", str(tmp_path / "results"))
    with pytest.raises(SystemExit) as e:
        paperscene.load_study(_study(tmp_path, "r", {1.0: 101.0}, shape="df2.6_rr0.2_s1"))
    assert "no A_p" in str(e.value)


def test_a_folder_that_is_no_kept_study_is_refused(tmp_path):
    with pytest.raises(SystemExit) as e:
        skeleton.main(paperscene, ["--from", str(tmp_path)])
    assert "not a kept reference study" in str(e.value)


def test_a_shape_effect_on_fewer_velocities_says_so(tmp_path, monkeypatch):
    """The rough shape run at one of the sphere's velocities: resolved there is not "every velocity"
    (not judged yet, naming the ones not run; studies.scenes then counts it as unjudged); a miss
    where it was run is a no."""
    monkeypatch.setenv("INTRUDER_RESULTS", str(tmp_path / "results"))
    side = tmp_path / "results" / "paper" / "shapes"
    side.mkdir(parents=True)
    (side / "df2.6_rr0.2_s1.json").write_text(json.dumps({"A_p": 4e-4}))
    cfg, ts = paperscene.load_study(_study(tmp_path, "s", {1.0: 100.0, 3.0: 300.0, 10.0: 1000.0}))
    _, tr = paperscene.load_study(_study(tmp_path, "r", {10.0: 2000.0}, shape="df2.6_rr0.2_s1"))
    text, _ = paperscene.summary(cfg, pd.concat([ts, tr]), ["s", "r"])
    assert "10 m/s: +1e+03 N (+44.7 SE); run for one of the two only: 1, 3 m/s | unresolved (" in text
    _, tr = paperscene.load_study(_study(tmp_path, "r2", {10.0: 1001.0}, shape="df2.6_rr0.2_s1"))
    text, _ = paperscene.summary(cfg, pd.concat([ts, tr]), ["s", "r2"])
    assert "10 m/s: +1 N (+0.1 SE); run for one of the two only: 1, 3 m/s | unresolved (" in text


def test_two_realisations_give_their_spread_and_the_box_over_both(tmp_path):
    """A point with two realisations: the summary states their SD over one run's block SE, and the
    box's layer load is the mean over the runs that recorded it (a run from before the box was
    recorded is left out, not read as zero)."""
    d = tmp_path / "two"
    _study(tmp_path, "two", {1.0: 100.0, 3.0: 300.0})
    rows = (d / "summary.csv").read_text().replace("3.0,1,300.0,3.0,one run's block SE (understates the spread)",
                                                   "3.0,3,300.0,10.0,realisations")
    (d / "summary.csv").write_text(rows)
    # runs.csv as studies.paperbox writes it: the box over p Lx Ly, blank for a run from before it was recorded
    (d / "runs.csv").write_text(RUNS_HEAD + "\n1.0,0.0,100.0,1.0,-1.12,,\n3.0,0.0,290.0,4.0,-0.5,2.0,3.0\n"
                                "3.0,7.5,310.0,6.0,0.25,4.0,5.0\n3.0,3.0,300.0,5.0,0.0,,\n")
    cfg, t = paperscene.load_study(str(d))
    r = t.set_index("v").loc[3.0]
    assert r.trends == "-50%, +25%, +0%" and t.set_index("v").loc[1.0].trends == "-112%"
    assert r.sd_over_block_se == pytest.approx(10.0 / 5.0)       # SD of 290, 300, 310 over the mean block SE
    assert r.F_top_over_pA == pytest.approx(3.0) and r.F_bottom_over_pA == pytest.approx(4.0)
    assert math.isnan(t.set_index("v").loc[1.0].sd_over_block_se)
    text, _ = paperscene.summary(cfg, t, ["two"])
    assert "their SD over one run's block SE (mean of theirs): sphere 3 m/s 2 (n = 3)." in text
    assert "| sphere | 3 | 3 | 300 | 10 | realisations | -50%, +25%, +0% | 0 |" in text


def test_a_long_runs_steady_window_replaces_its_points_early_one(tmp_path):
    """--long: the point's early and steady windows in a table, and the claims judged again with the steady
    value in its place (a steady value planted 10 % below the early one shows in both)."""
    import os

    import pandas as pd

    from studies import paperscene, skeleton
    ref = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "reference")
    studies = [os.path.join(ref, s) for s in ("paper_sphere_norolldamp", "paper_df2.6_rr0.2_norolldamp")]
    row = {"run": "x/v10_x0", "solver": "liggghts", "shape": "sphere", "v": 10.0, "shift_x_dp": 0.0, "travel_D": 8.0,
           "early_window_D": "0.4-1.2", "F_early": 6341.0, "se_early": 316.0, "trend_early": -0.28, "steady_early": True,
           "start_D": 3.0, "F_steady": 5706.9, "se_steady": 50.0, "steady_over_early": -0.1,
           "F_top_over_pA_steady": 700.0, "F_bottom_over_pA_steady": 710.0, "wall_s": 1.0}
    pd.DataFrame([row]).to_csv(tmp_path / "long.csv", index=False)
    args = [a for s in studies for a in ("--from", s)]
    skeleton.main(paperscene, args + ["--long", str(tmp_path / "long.csv"), "--out", str(tmp_path / "ps")])
    text = (tmp_path / "ps" / "summary.md").read_text(encoding="utf-8")
    assert "| sphere | 10 | x/v10_x0 | 8 | 0.4-1.2 | 6341 ± 3.2e+02 | 3 | 5707 ± 50 | -10.0 % | 700 |" in text
    second = text[text.index("The claims with the steady window in place of the early one at sphere 10 m/s"):]
    assert "10 m/s: " in second and "|" in second                     # a claims table follows, with the swapped point
    # the shape effect at 10 m/s from the steady sphere: 15,210 (the rough shape's) - 5,706.9 N
    assert f"10 m/s: {15210 - 5706.9:+.3g} N" in second and f"10 m/s: {15210 - 5706.9:+.3g} N" not in text[:text.index("## Long")]
    with pytest.raises(SystemExit, match="no such steady-start summary"):
        skeleton.main(paperscene, args + ["--long", str(tmp_path / "none.csv"), "--out", str(tmp_path / "bad")])
