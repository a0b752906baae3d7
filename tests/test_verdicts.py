"""The verdict rules on inputs whose answer is known: each statistic, its SE and the word it gives."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis import claims, fits, verdicts
from analysis.verdicts import above, every, weighted_slope, within


def test_the_words_of_a_statistic_against_a_threshold_and_a_band():
    assert above(1.0, 0.4).word == "yes" and above(1.0, 0.6).word == "unresolved" and above(-1.0, 0.4).word == "no"
    assert above(1.0, math.nan).word == "n/a" and "no SE" in above(1.0, math.nan).rule
    assert within(2.0, 0.1, 1.6, 2.4) == "yes" and within(1.0, 0.1, 1.6, 2.4) == "no" and within(1.7, 0.1, 1.6, 2.4) == "unresolved"
    assert every(["yes", "yes"]) == "yes" and every(["yes", "unresolved"]) == "unresolved"
    assert every(["yes", "no", "unresolved"]) == "no" and every(["n/a"]) == "n/a"
    assert above(1.0, 0.4).cell().startswith("yes (") and above(-1.0, 0.4).cell().startswith("**no** (")


def grid(alpha, sigma=0.05, sphere=0.8):
    """A fit table (claims' ctab) of the sphere and a 2 x 2 grid of (D_f, R_r) -> alpha2."""
    rows = [{"shape": "sphere", "D_f": np.nan, "R_r": 0.0, "alpha2": sphere, "alpha2_sigma": sigma}]
    rows += [{"shape": f"df{d}_rr{r}_s1", "D_f": d, "R_r": r, "alpha2": a, "alpha2_sigma": sigma} for (d, r), a in alpha.items()]
    return pd.DataFrame(rows)


def test_a_grid_where_the_roughness_moves_alpha2_twice_as_much_as_the_fractal_dimension():
    # alpha2 = 1 + 1.0 (R_r step) + 0.5 (D_f step): the R_r effect 1.0, the D_f effect 0.5, the gap 0.5;
    # the gap is alpha2(2.2, 0.2) - alpha2(2.6, 0.1) once the shared corners cancel, SE sqrt(2) sigma
    exact = {(2.2, 0.1): 1.0, (2.2, 0.2): 2.0, (2.6, 0.1): 1.5, (2.6, 0.2): 2.5}
    d_rr, s_rr, d_df, s_df, gap, s_gap, rspan, fspan = claims.rr_over_df(grid(exact))
    assert (d_rr, d_df, gap) == pytest.approx((1.0, 0.5, 0.5))
    assert s_rr == pytest.approx(0.05) and s_df == pytest.approx(0.05) and s_gap == pytest.approx(math.sqrt(2) * 0.05)
    assert rspan == (0.1, 0.2) and fspan == (2.2, 2.6)
    assert "| yes (" in claims.rr_over_df_row(grid(exact))
    # the gap's SE against noise drawn at that sigma: its SD over many draws
    rng = np.random.default_rng(7)
    gaps = [claims.rr_over_df(grid({k: v + rng.normal(0, 0.05) for k, v in exact.items()}))[4] for _ in range(2000)]
    assert np.mean(gaps) == pytest.approx(0.5, abs=0.005) and np.std(gaps) == pytest.approx(s_gap, rel=0.05)
    # D_f the larger step: no; the same numbers ten times as noisy: unresolved; one D_f: n/a
    swapped = {(2.2, 0.1): 1.0, (2.2, 0.2): 1.5, (2.6, 0.1): 2.0, (2.6, 0.2): 2.5}
    assert "| **no** (" in claims.rr_over_df_row(grid(swapped))
    assert "| unresolved (" in claims.rr_over_df_row(grid(exact, sigma=0.5))
    assert "| n/a (" in claims.rr_over_df_row(grid({k: v for k, v in exact.items() if k[0] == 2.6}))


def test_a_monotonic_alpha1_rises_and_a_non_monotonic_one_is_unresolved():
    def ctab(a, s):
        return pd.DataFrame({"shape": ["sphere", "df2.6_rr0.1_s1", "df2.6_rr0.2_s1", "df2.6_rr0.3_s1"], "D_f": [np.nan, 2.6, 2.6, 2.6],
                             "R_r": [0.0, 0.1, 0.2, 0.3], "alpha1": a, "alpha1_sigma": s})
    mono = ctab([1.0, 1.5, 2.0, 2.5], [0.1] * 4)                 # slope 5, exact: the fit's SE alone
    b, s = weighted_slope(mono.R_r, mono.alpha1, mono.alpha1_sigma)
    assert b == pytest.approx(5.0) and s == pytest.approx(0.1 / math.sqrt(0.05))
    assert "| yes (" in claims.alpha_rises_row(mono, "alpha1")
    # the held scene's pattern (up, down, down, up): the line's slope is small beside its scatter,
    # which the Birge factor carries into the SE
    zig = ctab([1.04, -0.23, -0.86, 1.19], [0.1] * 4)
    b, s = weighted_slope(zig.R_r, zig.alpha1, zig.alpha1_sigma)
    assert abs(b) < 2 * s and s > 10 * (0.1 / math.sqrt(0.05))
    assert "| unresolved (" in claims.alpha_rises_row(zig, "alpha1")
    assert "| **no** (" in claims.alpha_rises_row(ctab([2.5, 2.0, 1.5, 1.0], [0.1] * 4), "alpha1")


def point_table(F, steady=None):
    rows = []
    for (shape, df, rr), Fv in F.items():
        for v, f in Fv.items():
            rows.append({"shape": shape, "D_f": df, "R_r": rr, "v": v, "n": 2, "F_d": f, "F_d_se": 0.02 * f,
                         "steady": True if steady is None else (shape, v) not in steady, "trend_rel": 0.0})
    return pd.DataFrame(rows)


def test_a_transient_point_is_left_out_and_the_verdict_says_so():
    vs = (0.3, 1.0, 3.0)
    t = point_table({("sphere", np.nan, 0.0): {v: 10.0 * v for v in vs},
                     ("df2.6_rr0.2_s1", 2.6, 0.2): {v: 20.0 * v for v in vs}}, steady={("sphere", 3.0)})
    used, out = claims.steady_points(t)
    assert len(used) == 5 and list(zip(out["shape"], out["v"])) == [("sphere", 3.0)]
    # every steady velocity resolved, but one is left out: not a yes "at every velocity"
    row = claims.shape_effect_row(used, out)
    assert "left out as not steady: 3 m/s" in row and "| unresolved (" in row
    assert "| yes (" in claims.shape_effect_row(t)                   # the flag that takes them in
    assert "sphere 3 m/s" in claims.left_out_line(out)
    assert claims.left_out_line(out.iloc[0:0]).startswith("Every point passed")


def test_an_exact_eq3_is_fitted_exactly_and_judged_quadratic():
    # F_0 at the lowest velocity, F_0 + alpha1 v up to the split at 2 m/s, F_0 + alpha2 v^2 from it
    # (alpha1 = 2 alpha2 makes the split point lie on both): both prefactors and R^2 = 1
    F0, a1, a2 = 4.0, 1.0, 0.5
    v = np.array([0.1, 0.3, 1.0, 2.0, 3.0, 5.0])
    F = np.where(v <= 2.0, F0 + a1 * v, F0 + a2 * v ** 2)
    F[0] = F0
    f = fits.fit_at_split(v, F, 0.01 * F, 2.0)
    assert (f["F0"], f["alpha1"], f["alpha2"]) == pytest.approx((F0, a1, a2))
    assert f["R2_lin"] == pytest.approx(1.0) and f["R2_quad"] == pytest.approx(1.0)
    assert fits.common_split([(v, F, 0.01 * F), (v, 2 * F, 0.01 * F)]) == 2.0
    t = point_table({("sphere", np.nan, 0.0): {1.0: 500.0, **{x: 500.0 + 60.0 * x ** 2 for x in (3.0, 5.0, 10.0)}}})
    row = claims.quad_row(t, 1.0)
    assert "3-5 m/s: 2.00" in row and "5-10 m/s: 2.00" in row and "| yes (" in row
    lin = point_table({("sphere", np.nan, 0.0): {x: 500.0 + 200.0 * (x - 1) for x in (1.0, 3.0, 5.0, 10.0)}})
    assert "| **no** (" in claims.quad_row(lin, 1.0)


def test_the_excess_exponent_carries_f0s_error_at_both_ends():
    # d ln(F - F0) / d ln v between 3 and 5 m/s; F0's error enters with 1/d1 - 1/d2
    rng = np.random.default_rng(3)
    v, F, se, F0, se0 = [3.0, 5.0], np.array([1040.0, 2000.0]), np.array([10.0, 10.0]), 500.0, 50.0
    (_, _, e, s), = verdicts.excess_exponents(v, F, se, F0, se0)
    draws = []
    for _ in range(20000):
        f0 = F0 + rng.normal(0, se0)
        f = F + rng.normal(0, se)
        draws.append(math.log((f[1] - f0) / (f[0] - f0)) / math.log(5 / 3))
    assert e == pytest.approx(math.log(1500 / 540) / math.log(5 / 3)) and np.std(draws) == pytest.approx(s, rel=0.05)


def test_the_inertial_gap_has_its_scatter_as_se():
    gap, se = verdicts.regime_gap([0.02, 0.08, 0.07], [0.2, 0.05, 0.08])
    assert gap == pytest.approx(np.mean([0.2, 0.05, 0.08]) - np.mean([0.02, 0.08, 0.07]))
    se_a, se_b = (np.std(x, ddof=1) / math.sqrt(3) for x in ([0.02, 0.08, 0.07], [0.2, 0.05, 0.08]))
    assert se == pytest.approx(math.hypot(se_a, se_b))
    assert math.isnan(verdicts.regime_gap([0.1], [0.2, 0.3])[1])
