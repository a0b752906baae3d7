"""Issue 15's study machinery on ci: variants as validated overrides, beds shared or tiled, runs over
realisations kept as files (a rerun runs nothing), the summary against the base. Physics is the
study's (make convergence), not this test's."""
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

STUDY = """velocities: [1.0]
realisations: {shifts_x_dp: [0.0, 7.0], shifts_y_dp: [0.0]}
variants:
  - {name: base, knob: base, value: profile}
  - {name: tile2x1, knob: footprint, value: "2x1 tiles", tiles: [2, 1]}
"""


def conv(tmp_path, *extra, study=STUDY):
    (tmp_path / "study.yaml").write_text(study)
    if "--reference" not in extra:   # never the kept reference of the repository: a test's result is its own
        extra = extra + ("--reference", str(tmp_path / "no-reference.csv"))
    return subprocess.run([sys.executable, "-m", "analysis.convergence", "--profile", "ci", "--study",
                           str(tmp_path / "study.yaml"), "--out", str(tmp_path / "conv"), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=3600)


def test_bad_study_is_refused_before_any_work(tmp_path):
    bad = STUDY.replace("tiles: [2, 1]", "tiles: [0, 1]")
    p = conv(tmp_path, study=bad)
    assert p.returncode != 0 and "tiles [0, 1]" in p.stderr + p.stdout
    p = conv(tmp_path, study=STUDY.replace("knob: base, value: profile}", "knob: base, value: profile, overrides: {material.young: -1}}"))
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
    assert t.rel_change == pytest.approx(t.F_d / b.F_d - 1)
    assert t.rel_change_se > 0
    # the base used make's own ci bed; the tiled bed was made from it, not rebuilt
    assert not (d / "beds").exists() or not any((d / "beds").glob("*/bed.txt"))
    assert (d / "report.md").exists() and (d / "convergence.png").stat().st_size > 10000
    mtimes = {f: f.stat().st_mtime for f in d.glob("runs/*/*/meta.json")}
    p = conv(tmp_path, "--jobs", "2")
    assert p.returncode == 0 and "0 to run" in p.stdout
    assert {f: f.stat().st_mtime for f in d.glob("runs/*/*/meta.json")} == mtimes
    f = pd.read_csv(d / "front.csv")
    assert f.error.isna().all()                                   # no reference given: no error invented
    # against a reference: error and its SE per variant, the front marked
    ref = tmp_path / "ref.csv"
    pd.DataFrame({"velocity": [1.0], "n": [2], "F_d": [0.5 * b.F_d], "F_d_se": [0.05 * b.F_d]}).to_csv(ref, index=False)
    p = conv(tmp_path, "--report-only", "--reference", str(ref))
    assert p.returncode == 0, p.stderr
    f = pd.read_csv(d / "front.csv").set_index("variant")
    assert f.loc["base", "error"] == pytest.approx(1.0)              # twice the reference
    assert f.loc["base", "error_se"] == pytest.approx(2 * math.hypot(b.F_d_se / b.F_d, 0.1))
    assert f.loc["tile2x1", "error"] == pytest.approx(t.F_d / (0.5 * b.F_d) - 1)
    cheaper = f.wall_time_s.idxmin()
    assert f.loc[cheaper, "pareto"]                                  # the cheapest is always on the front
    assert "Against the reference" in (d / "report.md").read_text() and (d / "front.png").exists()


def test_pareto_front_marks_only_the_undominated():
    from analysis.convergence import pareto
    # (wall, |error|): 3 is dominated by 2 (cheaper and closer); signs of errors do not matter
    assert pareto([1, 2, 3, 4], [0.5, -0.1, 0.3, 0.05]).tolist() == [True, True, False, True]
    assert pareto([1, 2], [float("nan"), 0.1]).tolist() == [False, True]   # no error known: not on the front
