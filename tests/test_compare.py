"""studies/compare.py: two sweeps matched point by point (no solver)."""
import math
import subprocess
import sys

import pandas as pd
import pytest
from conftest import ROOT, drawn

from studies.compare import compare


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
    p = subprocess.run([sys.executable, "-m", "studies.compare", str(tmp_path / "a"), str(tmp_path / "b"), "--out",
                        str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode != 0 and "share no (shape, v) point" in p.stderr and not (tmp_path / "out").exists()
    p = subprocess.run([sys.executable, "-m", "studies.compare", str(tmp_path / "a"), str(tmp_path / "nope"), "--out",
                        str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode != 0 and "nope/runs.csv does not exist" in p.stderr


def sweep(root, F_of_x, bed, rid="sphere/v1/x0_y0", wall=100.0):
    """A kept-style sweep folder: runs.csv, bed_summary.json and one run's force.csv and meta.json."""
    import json

    import numpy as np
    d = root / rid
    d.mkdir(parents=True)
    x = np.linspace(0.001, 0.02, 200)
    F = F_of_x(x)
    pd.DataFrame({"x": x, "F_d": F, "steps": 10}).to_csv(d / "force.csv", index=False)
    json.dump({"window": [0.008, 0.02], "config": {"derived": {"D": 0.004}}}, open(d / "meta.json", "w"))
    json.dump(bed, open(root.parent / "bed_summary.json", "w"))
    m = (x > 0.008)
    pd.DataFrame([{"shape": "sphere", "v": 1.0, "shift_x_dp": 0.0, "shift_y_dp": 0.0, "F_d": F[m].mean(),
                   "F_d_se": 50.0, "steady": True, "wall_time_s": wall}]).to_csv(root.parent / "runs.csv", index=False)
    return root.parent


def test_paired_change_cancels_the_common_history(tmp_path, figures):
    """Twin runs whose histories share a large fluctuation and differ by 5 % plus a little noise: the
    paired SE is that of the difference (small), not the runs' block SEs (large)."""
    import numpy as np

    from studies.compare import paired
    common = lambda x: 200 + 80 * np.sin(900 * x)                     # the bed's fluctuation, in both
    noise = np.random.default_rng(1).normal(0, 1, 200)
    a = sweep(tmp_path / "a" / "runs", common, {"phi_interior": 0.596})
    b = sweep(tmp_path / "b" / "runs", lambda x: 1.05 * common(x) + noise, {"phi_interior": 0.596}, wall=50.0)
    p = paired(str(a), str(b), pd.read_csv(a / "runs.csv"), pd.read_csv(b / "runs.csv")).iloc[0]
    assert p.change == pytest.approx(0.05, abs=0.01) and p.change_se < 0.02 and p.wall_b == 50.0
    # both histories drawn, and their means in 0.1 D bands over the whole travel (x up to 5 D here)
    out = tmp_path / "twins"
    from studies import compare, skeleton
    figs = figures(compare)
    assert skeleton.main(compare, [str(a), str(b), "--paired", "--out", str(out)]) == 0
    bands = pd.read_csv(out / "bands.csv")
    x = np.linspace(0.001, 0.02, 200) / 0.004
    # histories.png draws both histories against x / D, A's dashed and B's solid, as the runs recorded them
    hist = [f for f in figs if f.axes and f.axes[0].get_xlabel() == "x / D"]
    (ax,) = hist[0].axes
    (la, xa, ya), (lb, xb, yb) = drawn(ax)
    assert (la, lb) == ("A", "B") and xa == pytest.approx(x) and xb == pytest.approx(x)
    assert ya == pytest.approx(common(x * 0.004)) and yb == pytest.approx(1.05 * common(x * 0.004) + noise)
    band = bands[bands.x0_D.round(6) == 2.0].iloc[0]
    sel = (x >= 2.0 - 1e-9) & (x < 2.1 - 1e-9)
    assert band.F_d_a == pytest.approx(common(x[sel] * 0.004).mean(), rel=1e-9)
    assert band.F_d_b == pytest.approx((1.05 * common(x[sel] * 0.004) + noise[sel]).mean(), rel=1e-9)
    assert bands.x1_D.max() == pytest.approx(5.0) and bands.x0_D.min() == 0.0
    # a different bed build is refused: the pairing would then measure the build, not the knob
    c = sweep(tmp_path / "c" / "runs", common, {"phi_interior": 0.5955})
    proc = subprocess.run([sys.executable, "-m", "studies.compare", str(a), str(c), "--paired", "--out",
                           str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0 and "not the same bed build" in proc.stderr and "phi_interior" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_a_kept_reference_pairs_with_a_sweep(tmp_path):
    """studies.paperbox's runs.csv (velocity, F_d_block_se, run: its folder) reads as a sweep's, and
    its run is found in its own folder when paired with a sweep laid out by analysis.figures."""
    import numpy as np

    from studies.compare import paired, read_runs
    common = lambda x: 200 + 80 * np.sin(900 * x)
    a = sweep(tmp_path / "a" / "runs", common, {"phi_interior": 0.596})
    ref = sweep(tmp_path / "ref" / "runs", lambda x: 0.9 * common(x), {"phi_interior": 0.596}, rid="v1_x0")
    r = pd.read_csv(ref / "runs.csv").drop(columns=["shift_y_dp"])
    r = r.rename(columns={"v": "velocity", "F_d_se": "F_d_block_se"}).assign(run="v1_x0")
    r.to_csv(ref / "runs.csv", index=False)
    got = read_runs(str(ref / "runs.csv"))
    assert {"v", "F_d_se", "shift_y_dp", "run_dir"} <= set(got.columns) and got.v.iloc[0] == 1.0
    p = paired(str(a), str(ref), pd.read_csv(a / "runs.csv"), got).iloc[0]
    assert p.change == pytest.approx(-0.1, abs=1e-9)
    m = compare(pd.read_csv(a / "runs.csv"), got).iloc[0]
    assert m.se_b == 50.0 and m.change == pytest.approx(-0.1, rel=1e-6)
