"""studies/travel.py: the travel and window knob read from finished runs (no YADE)."""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT

from dragcore.steady import FORCE_COLUMNS
from studies import skeleton, travel

D = 0.02


def fake_run(d, v=1.0, travel_D=1.0, window_D=(0.4, 1.0), F=lambda x: 100.0 + 0 * x, shape="sphere", wall=100.0,
             drive_wall=90.0):
    """A finished run folder: 100 equal rows over travel_D, drive wall time drive_wall of wall."""
    os.makedirs(d, exist_ok=True)
    x = np.linspace(travel_D * D / 100, travel_D * D, 100)
    rows = np.zeros((100, len(FORCE_COLUMNS)))
    rows[:, 1], rows[:, 2], rows[:, 11] = x, F(x / D), 50
    pd.DataFrame(rows, columns=FORCE_COLUMNS).to_csv(os.path.join(d, "force.csv"), index=False)
    meta = {"config": {"derived": {"D": D}}, "travel": travel_D * D, "window": [w * D for w in window_D],
            "velocity": v, "shape": {"name": shape}, "wall_time_s": wall, "drive_wall_time_s": drive_wall,
            "shift_dp": 0.0, "particles": 10}
    json.dump(meta, open(os.path.join(d, "meta.json"), "w"))


def test_candidate_window_and_cost_are_read_off_the_run(tmp_path):
    # F = 100 N up to 0.6 D, 200 N after: the 0.3-0.6 D window reads 100, the own 0.4-1 D window
    # (rows equally weighted) 100 * 0.2/0.6 + 200 * 0.4/0.6
    fake_run(tmp_path / "r", F=lambda x: np.where(x <= 0.6 + 1e-9, 100.0, 200.0))
    meta, h = travel.read_run(str(tmp_path / "r"))
    r = travel.compare(meta, h, {"name": "c", "travel_D": 0.6, "window_D": [0.3, 0.6]}, "profile", "r")
    own = (100 * 20 + 200 * 40) / 60
    assert r["F_own"] == pytest.approx(own) and r["F_cand"] == pytest.approx(100.0)
    assert r["rel_change"] == pytest.approx(100.0 / own - 1)
    assert r["drive_fraction"] == pytest.approx(0.6)
    assert r["wall_cand_s"] == pytest.approx(10 + 90 * 0.6)       # set-up kept, drive cut
    assert travel.compare(meta, h, {"name": "long", "travel_D": 1.2, "window_D": [0.4, 1.2]}, "p", "r") is None


def test_makespan_schedules_longest_first():
    assert travel.makespan([30, 30, 20, 10, 10], 2) == 50
    assert travel.makespan([30, 30, 20, 10, 10], 1) == 100


@pytest.mark.parametrize("cand, words", [
    ({"name": "a", "travel_D": 0.0, "window_D": [0.1, 0.2]}, "candidate a: travel_D = 0.0 is out of range: allowed > 0 and <= 100.0"),
    ({"name": "a", "travel_D": 0.6, "window_D": [0.3, 0.8]}, "candidate a: window_D[1] = 0.8 is out of range: allowed >= 0.0 and <= 0.6"),
    ({"name": "a", "travel_D": 0.6, "window_D": [0.5, 0.4]}, "window_D = [0.5, 0.4] (allowed: [start, end] with start < end"),
])
def test_bad_candidates_are_refused(tmp_path, cand, words):
    p = tmp_path / "s.yaml"
    p.write_text(json.dumps({"candidates": [cand]}))
    r = subprocess.run([sys.executable, "-m", "studies.travel", "--config", str(tmp_path / "c.json"), "--study", str(p)],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0 and words in r.stderr
    assert not (tmp_path / "travel").exists()


def test_report_lists_unfinished_runs_and_reads_extra_folders(tmp_path, figures):
    res = tmp_path / "prof"
    cfg = {"profile": "t", "drag": {"shifts_x_dp": [0.0], "shifts_y_dp": [0.0], "velocities": [1.0, 3.0]},
           "derived": {"shapes": ["sphere"], "D": D}}
    os.makedirs(res)
    json.dump(cfg, open(res / "config.json", "w"))
    # drags that rise along the travel, so each candidate window reads its own change
    fake_run(res / "runs" / "sphere" / "v1" / "x0_y0", F=lambda x: 100.0 + 20 * x)   # v = 3 not finished
    fake_run(tmp_path / "kept" / "study" / "runs" / "v3_x0", v=3.0, travel_D=1.2, window_D=(0.4, 1.2), F=lambda x: 80.0 + 40 * x)
    figs = figures(travel)
    skeleton.main(travel, ["--config", str(res / "config.json"), "--runs", str(tmp_path / "kept")])
    rep = (res / "travel" / "report.md").read_text()
    assert "1 of the profile's runs are not finished" in rep and "sphere/v3/x0_y0" in rep
    s = pd.read_csv(res / "travel" / "summary.csv")
    assert set(s.source) == {"profile", "kept/study"}
    # travel.png: a panel per source, a point per run and candidate at its change in % (travel.csv's)
    t = pd.read_csv(res / "travel" / "travel.csv")
    (fig,) = figs
    assert [ax.get_title().split(":")[0] for ax in fig.axes] == ["profile", "kept/study"]
    for ax, src in zip(fig.axes, ["profile", "kept/study"]):
        got = sorted(float(y) for line in ax.get_lines() if line.get_marker() == "o" for y in line.get_ydata())
        assert got == pytest.approx(sorted(100 * t[t.source == src].rel_change))
        assert any(abs(y) > 1 for y in got)        # the windows part by more than a per cent: a scale would show


def test_kept_runs_alone_are_read_without_a_profile(tmp_path):
    # a long run read window by window: 100 N to 1.2 D, 60 N after; no profile's config
    fake_run(tmp_path / "kept" / "long" / "runs" / "v10_x0", v=10.0, travel_D=3.0, window_D=(0.4, 3.0),
             F=lambda x: np.where(x <= 1.2 + 1e-9, 100.0, 60.0))
    p = tmp_path / "s.yaml"
    p.write_text(json.dumps({"candidates": [{"name": "early", "travel_D": 1.2, "window_D": [0.4, 1.2]},
                                            {"name": "late", "travel_D": 3.0, "window_D": [1.2, 3.0]}]}))
    base = [sys.executable, "-m", "studies.travel", "--study", str(p), "--runs", str(tmp_path / "kept")]
    r = subprocess.run(base, cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0 and "give --runs DIR and --out DIR" in r.stderr
    r = subprocess.run(base + ["--out", str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    s = pd.read_csv(tmp_path / "out" / "travel.csv").set_index("candidate")
    assert s.loc["early", "F_cand"] == pytest.approx(100.0) and s.loc["late", "F_cand"] == pytest.approx(60.0)
    assert "profile's sweep" not in (tmp_path / "out" / "report.md").read_text()
