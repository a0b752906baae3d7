"""dragcore.steadystart.steady_start on histories whose steady start is known, and studies.steadystart
on a synthetic run folder."""
import json
import math
import os

import numpy as np
import pytest

from dragcore.steady import FORCE_COLUMNS
from dragcore.steadystart import steady_start

D = 0.02
X = np.arange(1, 801) * 0.01 * D          # 8 D in rows of 0.01 D
W = np.full(X.shape, 100.0)


def noisy(F, sd, seed=1):
    return F + np.random.default_rng(seed).normal(0.0, sd, F.shape)


def test_constant_is_steady_from_the_first_start():
    start, mean, se, pairs = steady_start(X, noisy(np.full(X.shape, 100.0), 5.0), W, D)
    assert start == pytest.approx(0.4)
    assert abs(mean - 100.0) < 3 * se and se < 1.0
    assert pairs[0]["agree"] and pairs[0]["rest_steady"]


def test_a_step_settles_where_both_windows_are_past_it():
    # 200 N to 3 D, 100 N after: every start before 3 D has its first window over the step
    F = noisy(np.where(X <= 3.0 * D, 200.0, 100.0), 3.0)
    start, mean, se, pairs = steady_start(X, F, W, D)
    assert start == pytest.approx(3.0)
    assert mean == pytest.approx(100.0, abs=3 * se + 0.5)
    # windows straddling the step disagree; those before it agree (200 N both) but the rest of the
    # run from there falls through the step: the remainder's trend rejects them
    assert not any(p["agree"] for p in pairs if 1.01 < p["a_D"] < 2.99)
    early = [p for p in pairs if p["a_D"] < 1.01]
    assert early and all(p["agree"] and not p["rest_steady"] for p in early)


def test_a_steady_decline_never_settles():
    # 15 % of the mean per D: consecutive 1 D windows differ by more than 5 %
    start, mean, se, pairs = steady_start(X, noisy(200.0 - 15.0 * X / D, 3.0), W, D)
    assert math.isnan(start) and math.isnan(mean)
    assert len(pairs) == 29 and not any(p["agree"] for p in pairs)


def test_a_run_shorter_than_two_windows_has_no_pair():
    x = X[X <= 2.3 * D]
    start, _, _, pairs = steady_start(x, np.full(x.shape, 1.0), W[:len(x)], D)
    assert math.isnan(start) and pairs == []


def test_study_reads_a_run_folder(tmp_path):
    from studies import skeleton, steadystart
    run = tmp_path / "runs" / "v10_x0"
    run.mkdir(parents=True)
    F = noisy(np.where(X <= 2.0 * D, 300.0, 150.0), 3.0)
    rows = np.zeros((len(X), len(FORCE_COLUMNS)))
    rows[:, 1], rows[:, 2], rows[:, 11] = X, F, W
    np.savetxt(run / "force.csv", rows, delimiter=",", header=",".join(FORCE_COLUMNS), comments="")
    cfg = {"intruder": {"diameter_dp": 5.0}, "bed": {"d_p": 0.004, "pressure": 1000.0}}
    json.dump({"config": cfg, "velocity": 10.0, "stl": "sphere.stl", "solver": "liggghts", "cell": [0.1, 0.1, 0.1]},
              open(run / "meta.json", "w"))
    out = tmp_path / "out"
    skeleton.main(steadystart, ["--runs", str(tmp_path / "runs"), "--out", str(out)])
    s = __import__("pandas").read_csv(out / "summary.csv")
    assert s.start_D.iloc[0] == pytest.approx(2.0)
    assert s.steady_over_early.iloc[0] == pytest.approx(-0.5, abs=0.02)
    assert os.path.getsize(out / "steadystart.png") > 0 and "| 2 |" in (out / "report.md").read_text()
