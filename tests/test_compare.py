"""analysis/compare.py: two sweeps matched point by point (no solver)."""
import math
import subprocess
import sys

import pandas as pd
import pytest

from conftest import ROOT
from analysis.compare import compare


def runs(rows):
    return pd.DataFrame([{"shape": s, "v": v, "F_d": f, "F_d_se": se, "steady": True} for s, v, f, se in rows])


def test_change_and_shape_effect_with_their_errors():
    a = runs([("sphere", 1.0, 100, 10), ("rough", 1.0, 200, 10), ("sphere", 3.0, 300, 30)])
    # b: two realisations of the sphere at 1 m/s (its SE is theirs, not the block SE), rough alone
    b = runs([("sphere", 1.0, 90, 50), ("sphere", 1.0, 110, 50), ("rough", 1.0, 150, 20), ("rough", 5.0, 1, 1)])
    m = compare(a, b).set_index(["shape", "v"])
    assert len(m) == 2                                            # only the shared points
    s, r = m.loc[("sphere", 1.0)], m.loc[("rough", 1.0)]
    assert s.F_d_b == 100 and s.n_b == 2 and s.se_b == pytest.approx(10.0)     # sd 14.14 / sqrt 2
    assert s.change == 0 and s.change_se == pytest.approx(math.hypot(0.1, 0.1))
    assert r.change == pytest.approx(-0.25) and r.change_se == pytest.approx(0.75 * math.hypot(10 / 200, 20 / 150))
    assert r.effect_a == 100 and r.effect_b == 50 and r.effect_se_b == pytest.approx(math.hypot(20, 10))
    assert math.isnan(s.effect_a)


def test_no_shared_point_is_an_error(tmp_path):
    (tmp_path / "a").mkdir(); (tmp_path / "b").mkdir()
    runs([("sphere", 1.0, 100, 10)]).to_csv(tmp_path / "a" / "runs.csv", index=False)
    runs([("sphere", 3.0, 100, 10)]).to_csv(tmp_path / "b" / "runs.csv", index=False)
    p = subprocess.run([sys.executable, "-m", "analysis.compare", str(tmp_path / "a"), str(tmp_path / "b"), "--out",
                        str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode != 0 and "share no (shape, v) point" in p.stderr and not (tmp_path / "out").exists()
    p = subprocess.run([sys.executable, "-m", "analysis.compare", str(tmp_path / "a"), str(tmp_path / "nope"), "--out",
                        str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode != 0 and "nope/runs.csv does not exist" in p.stderr
