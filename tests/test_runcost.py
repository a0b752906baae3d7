"""studies.runcost reads a run's cost along its travel from meta.json's row_cost (no YADE)."""
import json

import pandas as pd
import pytest
from conftest import drawn

from studies import runcost, skeleton


def write_meta(d, rows, steps=1000, particles=500, travel=0.02, D=0.02, window=(0.008, 0.02), row_cost=True):
    d.mkdir(parents=True)
    m = {"velocity": 1.0, "steps_driven": steps, "particles": particles, "travel": travel, "window": list(window),
         "config": {"derived": {"D": D}}, "us_per_particle_step": 3.0, "wall_time_s": 30.0, "drive_wall_time_s": 25.0}
    if row_cost:
        m["row_cost"] = {"columns": ["wall_s", "python_s", "interactions", "real"], "rows": rows}
    (d / "meta.json").write_text(json.dumps(m))


def test_first_tenth_and_window_from_known_rows(tmp_path, figures):
    # 10 rows of 100 steps x 500 spheres: 0.05 s a row at first, 0.1 s in the window (x > 0.4 D)
    rows = [[0.05 if k < 4 else 0.1, 0.01 if k < 4 else 0.05, 1000, 400 if k < 4 else 600] for k in range(10)]
    write_meta(tmp_path / "runs" / "sphere" / "v1" / "x0_y0", rows)
    write_meta(tmp_path / "runs" / "sphere" / "v3" / "x0_y0", rows, row_cost=False)
    figs = figures(runcost)
    assert skeleton.main(runcost, ["--results", str(tmp_path)]) == 0
    t = pd.read_csv(tmp_path / "runcost" / "runcost.csv")
    assert len(t) == 1   # the run without the record is skipped, and named
    r = t.iloc[0]
    assert r.us_first == pytest.approx(1e6 * 0.05 / (100 * 500))
    assert r.us_window == pytest.approx(1e6 * 0.1 / (100 * 500))
    assert r.python_first == pytest.approx(0.2) and r.python_window == pytest.approx(0.5)
    assert r.real_first == 400 and r.real_window == 600 and r.settle_setup_s == pytest.approx(5.0)
    md = (tmp_path / "runcost" / "runcost.md").read_text()
    assert "2.00x the first tenth" in md and "sphere/v3/x0_y0" in md
    # the picture: one run's cost per row (1 us per particle-step for 4 rows, then 2) and its Python share
    (fig,) = figs
    cost, share = fig.axes
    (_, x, us), *legend = drawn(cost)
    assert x == pytest.approx([(k + 1) / 10 for k in range(10)])
    assert us == pytest.approx([1.0] * 4 + [2.0] * 6)
    assert [lab for lab, *_ in legend] == ["1 m/s"]
    assert drawn(share)[0][2] == pytest.approx([20.0] * 4 + [50.0] * 6)


def test_no_record_anywhere_is_an_error_and_writes_nothing(tmp_path):
    write_meta(tmp_path / "runs" / "sphere" / "v1" / "x0_y0", [], row_cost=False)
    with pytest.raises(SystemExit) as e:
        skeleton.main(runcost, ["--results", str(tmp_path)])
    assert "row_cost" in str(e.value)
    assert not (tmp_path / "runcost").exists()
