"""studies.noise: realisations needed to tell two shapes apart, and when a longer window can stand in."""
import math

import pandas as pd
import pytest

from studies import noise, skeleton


def _runs(Fa, Fb, steady=True, block_se=1.0, v=1.0):
    rows = [{"shape": "sphere", "v": v, "F_d": f, "F_d_se": block_se, "steady": True, "wall_time_s": 100.0,
             "trend_rel": 0.0} for f in Fa]
    rows += [{"shape": "rough", "v": v, "F_d": f, "F_d_se": block_se, "steady": steady, "wall_time_s": 50.0,
              "trend_rel": 0.0 if steady else 0.5} for f in Fb]
    return pd.DataFrame(rows)


def test_the_variance_interval_has_its_closed_form_at_two_degrees_of_freedom():
    # chi-square with 2 dof is exponential: ppf(q) = -2 ln(1 - q)
    lo, hi = noise.chi2_interval(1.0, 2)
    assert lo == pytest.approx(2 / (-2 * math.log(0.16)), rel=1e-9)
    assert hi == pytest.approx(2 / (-2 * math.log(0.84)), rel=1e-9)


@pytest.mark.parametrize("s2,dF", [(4.0, 2.0), (1.0, 0.3), (0.25, 5.0), (9.0, -4.0)])
def test_the_realisations_needed_are_the_fewest_that_put_the_difference_three_se_clear(s2, dF):
    n = noise.needed(s2, dF, 3.0)
    assert n >= 2
    assert math.sqrt(2 * s2 / n) <= abs(dF) / 3 + 1e-12        # enough
    if n > 2:
        assert math.sqrt(2 * s2 / (n - 1)) > abs(dF) / 3       # and no more than enough


def test_pair_table_pools_the_spread_and_prices_the_runs():
    # SD 2 in both shapes (values known by hand), difference 2 N: 9 * 2 * 4 / 4 = 18 realisations
    t = noise.pair_table(_runs([10, 12, 14], [12, 14, 16], block_se=2.0), "sphere", "rough", 3.0)
    r = t.iloc[0]
    assert r.sd_pooled == pytest.approx(2.0) and r.dof == 4 and r.dF == pytest.approx(2.0)
    assert r.n_needed == 18
    assert r.n_needed_lo <= 18 <= r.n_needed_hi
    assert r.wall_needed_s == pytest.approx(18 * 150.0)
    assert r.window_route.startswith("open")


def test_the_window_route_closes_on_a_trend_or_on_a_spread_beyond_the_window_noise():
    trending = noise.pair_table(_runs([10, 12, 14], [12, 14, 16], steady=False, block_se=2.0), "sphere", "rough", 3.0)
    assert trending.iloc[0].window_route.startswith("closed: not stationary")
    structured = noise.pair_table(_runs([10, 12, 14], [12, 14, 16], block_se=0.2), "sphere", "rough", 3.0)
    assert structured.iloc[0].window_route.startswith("closed: realisations differ")


def test_one_realisation_a_shape_gives_no_number(tmp_path):
    t = noise.pair_table(_runs([10], [12]), "sphere", "rough", 3.0)
    assert math.isnan(t.iloc[0].n_needed) and t.iloc[0].window_route.startswith("unknown")


def test_a_folder_without_a_sweep_is_refused(tmp_path):
    with pytest.raises(SystemExit) as e:
        skeleton.main(noise, ["--results", str(tmp_path)])
    assert "config.json" in str(e.value)
    with pytest.raises(SystemExit) as e:
        skeleton.main(noise, ["--results", str(tmp_path), "--sigmas", "0"])
    assert "--sigmas 0.0 is out of range" in str(e.value)
