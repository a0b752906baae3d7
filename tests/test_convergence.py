"""The study machinery on ci: variants as validated overrides, beds shared or tiled, runs over
realisations kept as files (a rerun runs nothing), the summary against the base. Physics is the
study's (make convergence), not this test's."""
import glob
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# a third of ci's travel in every variant: the machinery is the same, the runs cost a third
STUDY = """velocities: [1.0]
realisations: {shifts_x_dp: [0.0, 7.0], shifts_y_dp: [0.0]}
variants:
  - {name: base, knob: base, value: profile, overrides: {drag.travel_D: 0.2, drag.window_D: [0.1, 0.2]}}
  - {name: tile2x1, knob: footprint, value: "2x1 tiles", tiles: [2, 1], overrides: {drag.travel_D: 0.2, drag.window_D: [0.1, 0.2]}}
"""


def conv(tmp_path, *extra, study=STUDY):
    (tmp_path / "study.yaml").write_text(study)
    if "--against" not in extra:   # never the repository's kept paper box: a test's result is its own
        extra = extra + ("--against", str(tmp_path / "no-paperbox.csv"))
    if "--kept" not in extra:    # nor its kept study's runs
        extra = extra + ("--kept", str(tmp_path / "no-kept"))
    return subprocess.run([sys.executable, "-m", "studies.convergence", "--profile", "ci", "--study",
                           str(tmp_path / "study.yaml"), "--out", str(tmp_path / "conv"), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=3600)


def test_bad_study_is_refused_before_any_work(tmp_path):
    bad = STUDY.replace("tiles: [2, 1]", "tiles: [0, 1]")
    p = conv(tmp_path, study=bad)
    assert p.returncode != 0 and "variant tile2x1: tiles[0] = 0 is out of range: allowed >= 1" in p.stderr + p.stdout
    # a misspelt key would otherwise be ignored: the variant run without its knob
    p = conv(tmp_path, study=STUDY.replace("tiles: [2, 1]", "tile: [2, 1]"))
    assert p.returncode != 0 and "variant tile2x1: unknown key 'tile'" in p.stderr
    p = conv(tmp_path, study=STUDY.replace("realisations:", "realisation:"))
    assert p.returncode != 0 and "unknown key 'realisation.shifts_x_dp'" in p.stderr
    p = conv(tmp_path, study=STUDY.replace("value: profile, overrides: {", "value: profile, overrides: {material.young: -1, "))
    assert p.returncode != 0 and "material.young = -1" in p.stderr
    assert not (tmp_path / "conv" / "runs").exists()


def test_window_trend_flags_a_climbing_run():
    from dragcore.steady import window_trend
    rng = np.random.default_rng(2)
    x = np.linspace(0, 0.02, 101)
    flat, t0 = window_trend(x, 200 + rng.normal(0, 10, 101), np.ones(101), [0.008, 0.02])
    climb, t1 = window_trend(x, 100 + 5000 * x + rng.normal(0, 10, 101), np.ones(101), [0.008, 0.02])
    assert abs(flat) < 0.05 and abs(t0) < 3
    assert climb == pytest.approx(60 / 170, rel=0.1) and t1 > 3    # +60 N over the window, mean 170 N


@pytest.mark.yade
def test_study_runs_resumes_and_summarises(ci_inputs, tmp_path):
    p = conv(tmp_path, "--jobs", "2")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    d = tmp_path / "conv"
    runs = pd.read_csv(d / "convergence.csv")
    assert len(runs) == 4 and set(runs.variant) == {"base", "tile2x1"}
    assert (runs.groupby("variant").particles.first()["tile2x1"] ==
            pytest.approx(2 * runs.groupby("variant").particles.first()["base"], rel=0.05))
    s = pd.read_csv(d / "summary.csv").set_index("variant")
    b, t = s.loc["base"], s.loc["tile2x1"]
    assert b.n == 2 and t.n == 2 and math.isnan(b.rel_change)
    # the summary from the runs themselves: the mean over realisations, its SE (the spread of two
    # runs, |a - b| / 2), and the change against the base
    by = runs.groupby("variant").F_d
    assert b.F_d == pytest.approx(by.mean()["base"]) and t.F_d == pytest.approx(by.mean()["tile2x1"])
    assert b.F_d_se == pytest.approx(abs(np.diff(runs[runs.variant == "base"].F_d))[0] / 2)
    assert t.rel_change == pytest.approx(by.mean()["tile2x1"] / by.mean()["base"] - 1)
    # the change's SE: the ratio's, each variant's SE the spread of its two runs
    se_b, se_t = (abs(np.diff(runs[runs.variant == k].F_d))[0] / 2 for k in ("base", "tile2x1"))
    ratio = by.mean()["tile2x1"] / by.mean()["base"]
    assert t.rel_change_se == pytest.approx(ratio * math.hypot(se_t / by.mean()["tile2x1"], se_b / by.mean()["base"]))
    # the base used make's own ci bed; the tiled bed was made from it, not rebuilt
    assert not (d / "beds").exists() or not any((d / "beds").glob("*/bed.txt"))
    assert (d / "report.md").exists() and (d / "convergence.png").stat().st_size > 10000
    mtimes = {f: f.stat().st_mtime for f in d.glob("runs/*/*/meta.json")}
    p = conv(tmp_path, "--jobs", "2")
    assert p.returncode == 0 and "0 to run" in p.stdout
    assert {f: f.stat().st_mtime for f in d.glob("runs/*/*/meta.json")} == mtimes
    f = pd.read_csv(d / "front.csv")
    assert f.error.isna().all()                                   # no paper box given: no error invented
    # against a paper box: error and its SE per variant, the front marked
    ref = tmp_path / "ref.csv"
    pd.DataFrame({"velocity": [1.0], "n": [2], "F_d": [0.5 * b.F_d], "F_d_se": [0.05 * b.F_d]}).to_csv(ref, index=False)
    p = conv(tmp_path, "--report-only", "--against", str(ref))
    assert p.returncode == 0, p.stderr
    f = pd.read_csv(d / "front.csv").set_index("variant")
    assert f.loc["base", "error"] == pytest.approx(1.0)              # twice the paper box
    assert f.loc["base", "error_se"] == pytest.approx(2 * math.hypot(b.F_d_se / b.F_d, 0.1))
    assert f.loc["tile2x1", "error"] == pytest.approx(t.F_d / (0.5 * b.F_d) - 1)
    assert f"## Against {tmp_path.name} (" in (d / "report.md").read_text() and (d / "front.png").exists()


def test_pareto_front_marks_only_the_undominated():
    from studies.convergence import pareto
    # (wall, |error|): 3 is dominated by 2 (cheaper and closer); signs of errors do not matter
    assert pareto([1, 2, 3, 4], [0.5, -0.1, 0.3, 0.05]).tolist() == [True, True, False, True]
    assert pareto([1, 2], [float("nan"), 0.1]).tolist() == [False, True]   # no error known: not on the front


KEEP_STUDY = """velocities: [1.0, 3.0]
realisations: {shifts_x_dp: [0.0, 7.0], shifts_y_dp: [0.0]}
variants:
  - {name: base, knob: base, value: profile, overrides: {bed.seed: 91}}
  - {name: dt0.2, knob: dt, value: "0.2", overrides: {bed.seed: 91, drag.dt_fraction: 0.2}}
  - {name: tile2x1, knob: footprint, value: "2x1 tiles", tiles: [2, 1], overrides: {bed.seed: 91}}
"""


def fake_bed(bdir, phi):
    os.makedirs(bdir, exist_ok=True)
    summ = {"particles": 1000, "phi_interior": phi, "max_overlap_dp": 0.001, "height_dp": 13.0,
            "cell": [1, 1, 1], "fixed": 200}
    with open(os.path.join(bdir, "bed_summary.json"), "w") as fh:
        json.dump(summ, fh)


def fake_run(out, cfg, v, sx, F):
    """A finished sphere-body run as drag.py leaves it (the fields the study reads)."""
    os.makedirs(out, exist_ok=True)
    x = np.linspace(0, 0.02, 51)
    pd.DataFrame({"x": x, "F_d": F + 0 * x, "steps": np.arange(51)}).to_csv(os.path.join(out, "force.csv"), index=False)
    meta = {"config": cfg, "contact": "sphere", "velocity": v, "shift_dp": sx, "shift_y_dp": 0.0, "F_d_mean": F,
            "F_d_stderr": 1.0, "window": [0.008, 0.02], "particles": 1000, "steps_driven": 50, "dt": 1e-6,
            "wall_time_s": 10.0, "us_per_particle_step": 2.0, "drive_wall_time_s": 9.0}
    with open(os.path.join(out, "meta.json"), "w") as fh:
        json.dump(meta, fh)


def test_kept_runs_are_copied_in_and_paired_only_on_their_own_bed_build(tmp_path):
    """No YADE: a study finished on machine A is kept; machine B copies exactly the matching runs
    in, pairs a kept run with one of its own only when both ran on the same bed build, and its own
    --keep adds to the kept folder without losing A's runs."""
    from studies import convergence as c
    (tmp_path / "study.yaml").write_text(KEEP_STUDY)
    study = c.load_study(str(tmp_path / "study.yaml"))
    kept = str(tmp_path / "kept")
    # machine A: every run done, then kept
    a_base, a_beds = str(tmp_path / "A"), str(tmp_path / "A_beds")
    prep_a = c.prepare("ci", study, a_base, a_beds)
    fake_bed(prep_a[0][3], 0.5959)
    for var, cfg, _, _, _ in prep_a:
        for v in study["velocities"]:
            for sx in (0.0, 7.0):
                F = 100.0 * v + {"base": 0, "dt0.2": 20, "tile2x1": 50}[var["name"]]
                fake_run(c.run_dir(a_base, var["name"], v, sx, 0.0), cfg, v, sx, F)
    for f in c.KEPT_OUTPUTS:
        open(os.path.join(a_base, f), "w").write("x")
    c.keep(prep_a, study, str(tmp_path / "study.yaml"), a_base, kept)
    kept_runs = sorted(os.path.relpath(p, kept) for p in glob.glob(os.path.join(kept, "runs", "*", "*")))
    assert len(kept_runs) == 12 and not os.path.exists(kept + ".part")
    assert json.load(open(os.path.join(kept, "runs", "tile2x1", "v1_x0_y0", "variant.json")))["tiles"] == [2, 1]
    # machine B studies only 1 m/s; the kept runs are copied in, meta.json last, nothing else
    (tmp_path / "study_b.yaml").write_text(KEEP_STUDY.replace("[1.0, 3.0]", "[1.0]"))
    study_b = c.load_study(str(tmp_path / "study_b.yaml"))
    b_base, b_beds = str(tmp_path / "B"), str(tmp_path / "B_beds")
    prep_b = c.prepare("ci", study_b, b_base, b_beds)
    assert c.seed_from_kept(prep_b, study_b, b_base, kept) == 6
    assert c.pending(prep_b, study_b, b_base) == []               # no bed to build for them
    assert not os.path.exists(os.path.join(b_base, "runs", "base", "v3_x0_y0"))
    # B's own bed build (phi differs: builds are not bitwise reproducible) and one run of its own
    fake_bed(prep_b[0][3], 0.5955)
    own = c.run_dir(b_base, "base", 1.0, 7.0, 0.0)
    shutil.rmtree(own)
    fake_run(own, prep_b[0][1], 1.0, 7.0, 80.0)
    df = c.collect(prep_b, study_b, b_base)
    assert df.bed_build.nunique() == 2
    s = c.summarise(df).set_index("variant")
    assert s.loc["dt0.2", "pairs"] == 1                           # shift 0 only: shift 7's base ran on B's build
    assert s.loc["dt0.2", "paired_change"] == pytest.approx(120 / 100 - 1)
    # a kept run of another config or another tiling is not copied
    for old, new in (("value: profile, overrides: {bed.seed: 91}", "value: profile, overrides: {bed.seed: 91, drag.settle_steps: 7}"),
                     ("tiles: [2, 1]", "tiles: [3, 1]")):
        (tmp_path / "study_c.yaml").write_text(KEEP_STUDY.replace(old, new))
        study_c = c.load_study(str(tmp_path / "study_c.yaml"))
        c_base = str(tmp_path / f"C{len(new)}")
        prep_c = c.prepare("ci", study_c, c_base, str(tmp_path / "C_beds"))
        assert c.seed_from_kept(prep_c, study_c, c_base, kept) == 8   # the two variants that did not change
    # B keeps: its own run replaces A's at that start, with B's bed summary; A's 3 m/s runs stay
    for f in c.KEPT_OUTPUTS:
        open(os.path.join(b_base, f), "w").write("y")
    c.keep(prep_b, study_b, str(tmp_path / "study_b.yaml"), b_base, kept)
    assert sorted(os.path.relpath(p, kept) for p in glob.glob(os.path.join(kept, "runs", "*", "*"))) == kept_runs
    assert json.load(open(os.path.join(kept, "runs", "base", "v1_x7_y0", "bed_summary.json")))["phi_interior"] == 0.5955
    assert json.load(open(os.path.join(kept, "runs", "base", "v1_x0_y0", "bed_summary.json")))["phi_interior"] == 0.5959
    assert open(os.path.join(kept, "report.md")).read() == "y"


def test_errors_against_each_paper_box_without_yade(tmp_path):
    """--report-only on finished runs: one front row per variant, velocity and paper box, the errors
    against each its own, the Pareto front marked per paper box; a missing paper box is
    skipped and said, a malformed one refused."""
    from studies import convergence as c
    from studies import skeleton
    (tmp_path / "study.yaml").write_text(KEEP_STUDY)
    study = c.load_study(str(tmp_path / "study.yaml"))
    base = str(tmp_path / "conv")
    prep = c.prepare("ci", study, base, os.path.join(base, "beds"))
    fake_bed(prep[0][3], 0.5959)
    for var, cfg, _, _, _ in prep:
        for v in study["velocities"]:
            for sx in (0.0, 7.0):
                F = 100.0 * v + {"base": 0, "dt0.2": 20, "tile2x1": 50}[var["name"]] + sx
                fake_run(c.run_dir(base, var["name"], v, sx, 0.0), cfg, v, sx, F)
    refs = []
    for name, F in (("refA", 50.0), ("refB", 400.0)):
        os.makedirs(tmp_path / name)
        pd.DataFrame({"velocity": [1.0, 3.0], "F_d": [F, 3 * F], "F_d_se": [5.0, 15.0], "wall_time_s": [1e4, 4e3]}).to_csv(
            tmp_path / name / "summary.csv", index=False)
        refs += ["--against", str(tmp_path / name / "summary.csv")]
    args = ["--profile", "ci", "--study", str(tmp_path / "study.yaml"), "--out", base, "--report-only",
            "--kept", str(tmp_path / "no-kept")]
    assert skeleton.main(c, args + refs + ["--against", str(tmp_path / "missing.csv")]) == 0
    f = pd.read_csv(os.path.join(base, "front.csv"))
    assert len(f) == 2 * 3 * 2 and set(f.against) == {"refA", "refB"}
    r = f.set_index(["against", "variant", "velocity"])
    base_1 = 100.0 + 3.5                                            # mean over the starts 0 and 7 d_p
    assert r.loc[("refA", "base", 1.0), "error"] == pytest.approx(base_1 / 50 - 1)
    assert r.loc[("refB", "base", 1.0), "error"] == pytest.approx(base_1 / 400 - 1)
    for _, g in f.groupby(["against", "velocity"]):   # equal walls: the front is the closest variant, per paper box
        assert g[g.pareto].variant.tolist() == [g.loc[g.error.abs().idxmin(), "variant"]]
    assert set(f[f.pareto & (f.against == "refA")].variant) != set(f[f.pareto & (f.against == "refB")].variant)
    # summary.csv carries the first paper box's errors
    s = pd.read_csv(os.path.join(base, "summary.csv")).set_index(["variant", "velocity"])
    assert s.loc[("base", 1.0), "error"] == pytest.approx(base_1 / 50 - 1)
    text = open(os.path.join(base, "report.md")).read()
    assert "Against refA" in text and "Against refB" in text
    assert os.path.getsize(os.path.join(base, "front.png")) > 10000
    (tmp_path / "bad.csv").write_text("velocity,force\n1,2\n")
    with pytest.raises(SystemExit, match="bad.csv: needs the columns"):
        skeleton.main(c, args + ["--against", str(tmp_path / "bad.csv")])


def test_kept_scenes_are_the_liggghts_studies_only(tmp_path):
    """reference/ holds LIGGGHTS scenes (study.yaml with a law and tiles) beside kept convergence
    studies with a summary.csv and study.yaml of their own: only the scenes join the front, and
    never the paper box the errors are taken against."""
    from studies.convergence import kept_scenes
    summ = "velocity,n,F_d,F_d_se,wall_time_s,us_per_particle_step\n3.0,1,2000.0,260.0,2300.0,0.28\n"
    for name, study in (("scene", "law: matched\ntiles: [4, 4]\noverrides: {validation.rolling_damping: 0.0}\n"),
                        ("the_ref", "law: matched_damped\ntiles: [4, 4]\n"),
                        ("convergence_quick", KEEP_STUDY)):
        os.makedirs(tmp_path / name)
        (tmp_path / name / "summary.csv").write_text(summ)
        (tmp_path / name / "study.yaml").write_text(study)
    rows = kept_scenes(str(tmp_path), "the_ref")
    assert rows.variant.tolist() == ["liggghts:scene"]
    assert "validation.rolling_damping=0.0" in rows.value.iloc[0] and math.isnan(rows.F_d_se.iloc[0])


def test_targets_are_met_only_inside_the_error_bars_and_priced_from_the_paper_box_runs(tmp_path):
    """The report's targets section: a point meets the 10 % target only when |error| + SE <= 10 %
    (an unknown SE never meets it); the paper box's cost is its runs' particle-steps at the
    base variant's fastest rate; the solid-fraction slope is d ln F / d phi from the beds' phi."""
    from studies import convergence as c
    ref_dir = tmp_path / "refX"
    os.makedirs(ref_dir)
    pd.DataFrame({"velocity": [1.0, 3.0], "particles": [1000, 1000], "steps": [30000, 10000],
                  "wall_time_s": [36.0, 12.0], "ranks": [2, 2]}).to_csv(ref_dir / "runs.csv", index=False)
    front = pd.DataFrame({"variant": ["base", "close", "liggghts:scene", "base", "close"],
                          "velocity": [1.0, 1.0, 1.0, 3.0, 3.0],
                          "error": [-0.30, -0.05, 0.0, -0.08, -0.12], "error_se": [0.02, 0.03, 0.0, 0.04, math.nan],
                          "against": "refX"})
    s = pd.DataFrame({"variant": ["base", "phi", "base", "phi", "E", "E"],
                      "knob": ["base", "solid fraction"] * 2 + ["stiffness"] * 2, "value": "v",
                      "velocity": [1.0, 1.0, 3.0, 3.0, 1.0, 3.0], "F_d": [100.0, 100.0 * math.exp(-0.5), 200.0, 100.0, 500.0, 210.0],
                      "rel_change": [math.nan] * 4 + [4.0, 0.05], "rel_change_se": [math.nan] * 4 + [0.5, 0.03]})
    df = pd.DataFrame({"variant": ["base", "base", "phi", "phi"], "velocity": [1.0, 3.0, 1.0, 3.0],
                       "us_per_particle_step": [3.0, 2.0, 9.0, 9.0], "phi": [0.596, 0.596, 0.586, 0.586]})
    text = "\n".join(c.targets(s, df, front, [("refX", str(ref_dir / "summary.csv"), None)], "ci"))
    rows = {line.split("|")[2].strip(): line for line in text.splitlines() if line.startswith("| refX |")}
    assert "| close | -5.0% ± 3.0% | yes |" in rows["1"]          # the LIGGGHTS scene is never the closest variant
    assert "| base | -8.0% ± 4.0% | **no** |" in rows["3"]       # 8 % + 4 % > 10 %
    assert "variants that meet it at 1 and 3 m/s together: **none**; at one velocity only: close (1 m/s only)" in text
    # 1000 x 30000 particle-steps at 2 us (the fastest base run) = 60 s = 0.0167 h
    assert "3e+07 particle-steps: YADE ≈ 0.0167 h a run" in text
    assert "phi, 1 m/s: φ 0.5960 → 0.5860: +50" in text and "a factor 1.65 per 0.01" in text
    assert "E (v), 1 m/s: F̄_d × 5 ± 0.5 against the base: **not** in the limit" in text
    assert "E (v), 3 m/s: F̄_d × 1.05 ± 0.03 against the base: inside it." in text   # 5 % + 3 % <= 10 %


def test_shape_effect_cost_scales_the_realisations_by_the_measured_z():
    from analysis.figures import shape_effect_cost
    rows = []
    for v, (f_sp, f_ex, se, n) in {0.1: (100.0, 90.0, 5.0, 2), 1.0: (100.0, 100.0 + 1.5 * math.sqrt(2) * 10, 10.0, 2),
                                   3.0: (100.0, 200.0, 5.0, 3), 5.0: (100.0, 300.0, 5.0, 1)}.items():
        for shape, D_f, R_r, F in (("sphere", math.nan, 0.0, f_sp), ("df2.6_rr0.2_s1", 2.6, 0.2, f_ex)):
            rows.append({"shape": shape, "D_f": D_f, "R_r": R_r, "v": v, "n": n, "F_d": F, "F_d_se": se,
                         "se_kind": "realisations" if n > 1 else "block", "wall_time_s": 1800.0})
    text = shape_effect_cost(pd.DataFrame(rows))
    assert "0.1 m/s none" in text and "3 m/s resolved with 3" in text
    assert "1 m/s ≈ 8 (≈ 8.0 h" in text          # z = 1.5 on 2 realisations: 2 (3 / 1.5)^2; 8 x 2 runs x 0.5 h
    assert "5 m/s" not in text                    # one realisation: its block SE does not scale with n
    assert shape_effect_cost(pd.DataFrame([r for r in rows if r["v"] == 5.0])) is None


def test_each_knobs_verdict_says_within_moves_or_unresolved():
    """A knob is within the 10 % target when |change| + SE <= 10 %, moves F_d when |change| - SE > 10 %,
    and is left undecided when its error bar straddles the target; the paired change is read first."""
    from studies.convergence import verdicts
    nan = math.nan
    rows = [("base", 1.0, nan, nan, nan, nan), ("a", 1.0, 0.03, 0.02, nan, nan), ("a", 3.0, nan, nan, -0.05, 0.04),
            ("b", 1.0, 0.30, 0.05, nan, nan), ("b", 3.0, 0.02, 0.01, nan, nan),
            ("c", 1.0, 0.08, 0.08, nan, nan), ("d", 1.0, 0.5, nan, nan, nan)]
    s = pd.DataFrame([{"variant": v, "knob": "k", "value": "x", "velocity": u, "rel_change": c, "rel_change_se": e,
                       "paired_change": pc, "paired_change_se": pe} for v, u, c, e, pc, pe in rows])
    text = "\n".join(verdicts(s))
    assert "- a (k: x): converged" in text and "3 m/s -5% ± 4% paired (within)" in text
    assert "- b (k: x): **moves F̄_d** at 1 m/s;" in text and "3 m/s +2% ± 1% (within)" in text
    assert "- c (k: x): not decided: error bars wider than the target;" in text
    assert "- d (k: x): not decided: error bars wider than the target or one realisation;" in text
    assert "- base" not in text


def test_a_variant_on_another_variants_bed_is_paired_with_it(tmp_path):
    """bed_of: a drag-stage knob (the stiffness) run on the base's own bed, so its change is paired
    run by run; the bed is built under its owner's config; a bad bed_of is refused by name."""
    from studies import convergence as c
    text = KEEP_STUDY.replace("tile2x1, knob: footprint, value: \"2x1 tiles\", tiles: [2, 1]",
                              "E1e9, knob: stiffness, value: \"1e9\", bed_of: base")
    (tmp_path / "study.yaml").write_text(text.replace("bed_of: base, overrides: {bed.seed: 91}",
                                                      "bed_of: base, overrides: {bed.seed: 91, material.young: 1.0e+9}"))
    study = c.load_study(str(tmp_path / "study.yaml"))
    prep = c.prepare("ci", study, str(tmp_path / "A"), str(tmp_path / "beds"))
    by = {var["name"]: (cfg, bdir, bed) for var, cfg, _, bdir, bed in prep}
    assert by["E1e9"][1:] == by["base"][1:] and c.bed_key(by["E1e9"][0]) != c.bed_key(by["base"][0])   # its own key differs
    assert by["E1e9"][0]["material"]["young"] == 1e9
    assert c.BED_CONFIG[by["base"][1]][0]["material"]["young"] == by["base"][0]["material"]["young"]
    fake_bed(by["base"][1], 0.5959)
    for name, F in (("base", 100.0), ("E1e9", 110.0)):
        for sx in (0.0, 7.0):
            fake_run(c.run_dir(str(tmp_path / "A"), name, 1.0, sx, 0.0), by[name][0], 1.0, sx, F + sx)
    s = c.summarise(c.collect(prep, study, str(tmp_path / "A"))).set_index(["variant", "velocity"])
    assert s.loc[("E1e9", 1.0), "pairs"] == 2
    for bad, why in (("bed_of: base", "bed_of: nobody"), ("bed_of: base", "bed_of: E1e9")):
        (tmp_path / "bad.yaml").write_text(text.replace(bad, why))
        with pytest.raises(SystemExit) as e:
            c.load_study(str(tmp_path / "bad.yaml"))
        assert "bed_of" in str(e.value) and "allowed: the name of another variant" in str(e.value)


def test_the_summary_of_known_runs_without_yade():
    """Known runs: two realisations of the base and a variant on the base's bed, a third variant on
    another bed build. The summary is the mean, the SE over realisations (|a - b| / 2 for two), the
    change with its SE in quadrature, and the paired change only where the beds are the same build."""
    from studies.convergence import summarise
    rows = []
    for var, bed_build, (f1, f2) in (("base", "A", (100.0, 120.0)), ("knob", "A", (130.0, 138.0)),
                                     ("other", "B", (90.0, 96.0))):
        for (sx, f) in ((0.0, f1), (7.0, f2)):
            rows.append({"variant": var, "knob": var, "value": "-", "velocity": 1.0, "F_d": f, "F_d_block_se": 1.0,
                         "steady": True, "particles": 100, "wall_time_s": 10.0, "us_per_particle_step": 1.0,
                         "shift_x_dp": sx, "shift_y_dp": 0.0, "bed": "bed.txt", "bed_build": bed_build})
    s = summarise(pd.DataFrame(rows)).set_index("variant")
    b, k, o = s.loc["base"], s.loc["knob"], s.loc["other"]
    assert (b.F_d, b.F_d_se, k.F_d, k.F_d_se) == (110.0, 10.0, 134.0, 4.0)
    assert k.rel_change == pytest.approx(134 / 110 - 1)
    assert k.rel_change_se == pytest.approx(134 / 110 * math.hypot(4 / 134, 10 / 110))
    # paired on the same build: 130/100 - 1 and 138/120 - 1, their mean and SE
    assert k.pairs == 2 and k.paired_change == pytest.approx((0.30 + 0.15) / 2)
    assert k.paired_change_se == pytest.approx(abs(0.30 - 0.15) / 2)
    assert math.isnan(o.paired_change) and math.isnan(b.rel_change)
