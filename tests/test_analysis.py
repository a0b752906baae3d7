"""Analysis on synthetic data with known answers."""
import json
import math
import os

import numpy as np
import pandas as pd
import pytest

from analysis import claims, figures, fits, results
from analysis.config import resolve, run_list
from dragcore.names import velocity_tag
from dragcore.steady import LOADING_D, loading_mean, steady_mean


def test_fits_recover_known_prefactors():
    F0, a1, a2 = 2.0, 3.0, 1.5
    v = np.array([0.01, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 2.0, 3.0, 5.0, 7.0, 10.0])
    # the paper's picture: Eq. 2 up to the split, Eq. 3 above; distinct alpha1, alpha2 (continuous at
    # v = 2 m/s: a1 * 2 = a2 * 4), so swapped outputs or a wrong split fail
    truth = np.where(v <= 2.0, F0 + a1 * v, F0 + a2 * v ** 2)
    truth[0] = F0  # the paper defines F_0 as the drag at 0.01 m/s
    se = np.full(v.size, 0.02)
    hits = 0
    for seed in range(50):
        F = truth + np.random.default_rng(seed).normal(0, se)
        f = fits.fit_shape(v, F, se)
        assert f["v_split"] == 2.0 and f["F0"] == F[0]
        assert f["linear_range"] == [0.1, 2.0] and f["quadratic_range"] == [2.0, 10.0]
        # within 3 sigma of the stated uncertainty (a 0.3 % chance each to fail by luck)
        assert abs(f["alpha1"] - a1) < 3 * f["alpha1_sigma"]
        assert abs(f["alpha2"] - a2) < 3 * f["alpha2_sigma"]
        hits += abs(f["alpha1"] - a1) < f["alpha1_sigma"]
        assert f["R2_lin"] > 0.99 and f["R2_quad"] > 0.99
    assert 25 <= hits <= 45  # about 68 % inside one sigma: the stated sigma is the real spread


def test_single_prefactor_fit_exact_and_its_uncertainty():
    rng = np.random.default_rng(1)
    v = np.linspace(2, 10, 6)
    sig = 0.5
    est = []
    for _ in range(400):
        F = 1.0 + 0.8 * v ** 2 + rng.normal(0, sig, v.size)
        a, s, r2, _ = fits.fit_prefactor(v, F, np.full(v.size, sig), 1.0, 0.0, 2)
        est.append(a)
    # the spread of the estimates is the stated sigma (within the sampling error of 400 draws, ~4 %)
    assert np.std(est) == pytest.approx(s, rel=0.12)
    assert np.mean(est) == pytest.approx(0.8, abs=3 * s / math.sqrt(400))
    a, s, r2, chi2 = fits.fit_prefactor(v, 1.0 + 0.8 * v ** 2, np.full(v.size, sig), 1.0, 0.0, 2)
    assert a == pytest.approx(0.8, rel=1e-12) and r2 == pytest.approx(1.0) and chi2 == pytest.approx(0.0, abs=1e-20)


def test_r2_hand_computed():
    v = np.array([1.0, 2.0, 3.0])
    F = np.array([2.0, 3.0, 5.0])  # F0 = 0 fixed, F = a v
    a, s, r2, _ = fits.fit_prefactor(v, F, np.ones(3), 0.0, 0.0, 1)
    assert a == pytest.approx((2 + 6 + 15) / 14)
    pred = a * v
    assert r2 == pytest.approx(1 - np.sum((F - pred) ** 2) / np.sum((F - F.mean()) ** 2))


def test_cd_and_froude_hand_computed():
    # F = 1 N, v = 2 m/s, A_p = pi (0.01)^2, rho = 2460, phi = 0.59
    Cd = fits.drag_coefficient(1.0, 2.0, math.pi * 1e-4, 2460.0, 0.59)
    assert float(Cd) == pytest.approx(1.0 / (0.5 * 2460 * 0.59 * 4 * math.pi * 1e-4), rel=1e-12)
    assert float(fits.froude(2.0, 9.81, 0.01)) == pytest.approx(4 / math.sqrt(0.0981), rel=1e-12)


def test_cd_levels_where_the_drag_is_quadratic_and_not_where_it_is_linear():
    # C_d ~ F / v^2 against Fr ~ v: F = a v^2 gives slope 0 (levels), F = b v slope -1 (falls);
    # the points below Fr 10 (0.1 and 1 m/s here) do not count
    v = np.array([0.1, 1.0, 3.0, 5.0, 10.0])
    A, R = math.pi * 1e-4, 0.01
    Fr = fits.froude(v, 9.81, R)
    assert Fr[1] < fits.CD_LEVEL_FR <= Fr[2]

    def cdt(shape, F):
        return pd.DataFrame({"shape": shape, "v": v, "Fr": Fr, "C_d": fits.drag_coefficient(F, v, A, 2460.0, 0.59)})
    quad, lin = cdt("quad", 40.0 * v ** 2 + 1e-3), cdt("lin", 100.0 * v)
    s, ok = fits.cd_levels(quad)
    assert ok is True and len(s) == 2 and all(abs(x[3]) < 1e-4 for x in s)
    s, ok = fits.cd_levels(lin)
    assert ok is False and [round(x[3], 12) for x in s] == [-1.0] * 2
    s, ok = fits.cd_levels(pd.concat([quad, lin]))          # one shape falling is a no
    assert ok is False and {x[0] for x in s} == {"quad", "lin"}
    assert fits.cd_levels(quad[quad.Fr < fits.CD_LEVEL_FR])[1] is None
    # F ~ v^2.3: inside the quadratic claim's band (1.6-2.4), so C_d levels; v^1.5 does not
    assert fits.cd_levels(cdt("a", 5.0 * v ** 2.3))[1] is True
    assert fits.cd_levels(cdt("b", 5.0 * v ** 1.5))[1] is False
    lin = lin.assign(F_d=100.0 * v, F_d_se=1.0)
    row = claims.cd_levels_row(lin)
    assert row.startswith("| C_d levels above Fr ~ 10 |") and row.count(" | ") == 2 and "| **no** (" in row


def test_window_average_ignores_startup_peak():
    rng = np.random.default_rng(2)
    x = np.linspace(0.0005, 0.06, 150)
    F = 5.0 + rng.normal(0, 0.2, x.size) + 20 * np.exp(-x / 0.004)  # start-up peak, then mean 5
    w = np.full(x.size, 100)
    m, se, nb = steady_mean(x, F, w, (0.02, 0.06))
    assert nb == 5
    assert m == pytest.approx(5.0, abs=4 * 0.2 / math.sqrt(100))  # 100 rows in the window
    # the block SE by hand: the window's 101 rows in 5 contiguous blocks (21, 20, 20, 20, 20), SD of
    # the block means / sqrt(5)
    blocks = np.array([b.mean() for b in np.array_split(F[(x > 0.02) & (x <= 0.06)], 5)])
    assert se == pytest.approx(blocks.std(ddof=1) / math.sqrt(5), rel=1e-12)
    # and the estimator is unbiased for independent rows: over 400 histories the mean SE^2 is
    # sigma^2 / 101 (its relative SD there is sqrt(2 / 4) / sqrt(400) = 3.5 %)
    se2 = [steady_mean(x, 5.0 + np.random.default_rng(k).normal(0, 0.2, x.size), w, (0.02, 0.06))[1] ** 2
           for k in range(400)]
    assert np.mean(se2) == pytest.approx(0.2 ** 2 / 101, rel=0.12)
    assert steady_mean(x, F, w, (0.0595, 0.06))[2] == 0  # too few rows: no number invented


def _fake_results(tmp_path, cfg, drop=()):
    R = tmp_path / "res"
    for s in cfg["derived"]["shapes"]:
        sh = R / "shapes"
        sh.mkdir(parents=True, exist_ok=True)
        for v in cfg["drag"]["velocities"]:
            if (s, v) in drop:
                continue
            for sx in cfg["drag"]["shifts_x_dp"]:
                d = R / "runs" / s / velocity_tag(v) / f"x{sx:g}_y0"
                d.mkdir(parents=True)
                Fm = 1.0 + 0.5 * v + (0.3 * v * v if v > 1 else 0) + (0.2 if s != "sphere" else 0)
                x = np.linspace(0.0004, cfg["derived"]["travel"], 60)
                pd.DataFrame({"t": x / v, "x": x, "F_d": Fm + 0.01 * np.sin(x * 1e3), "Fx": -Fm, "Fy": 0, "Fz": 0,
                              "Tx": 0, "Ty": 0, "Tz": 0, "contacts": 10, "KE_bed": 0, "steps": 100}).to_csv(d / "force.csv", index=False)
                json.dump({"F_d_mean": Fm, "F_d_stderr": 0.01, "shape": {"A_p": math.pi * 1e-4 * (1.2 if s != "sphere" else 1)},
                           "wall_time_s": 1, "us_per_particle_step": 1, "particles": 10, "removed": 1}, open(d / "meta.json", "w"))
    return R


def test_figures_written_and_missing_runs_reported(tmp_path):
    cfg = resolve("quick")
    miss = (("sphere", 2.0),)
    R = _fake_results(tmp_path, cfg, drop=miss)
    cfg_path = tmp_path / "config.json"
    cfg_path.write_text(json.dumps(cfg))
    assert figures.main(["--config", str(cfg_path), "--results", str(R)]) == 0
    for f in ("figure3", "figure4", "figure5"):
        for ext in ("png", "pdf", "csv"):
            p = R / "figures" / f"{f}.{ext}"
            assert p.exists() and p.stat().st_size > 1000 or (ext == "csv" and p.stat().st_size > 100), p
    s = (R / "summary.md").read_text()
    assert "1 missing (sphere/v2/x0_y0)" in s
    t = pd.read_csv(R / "figures" / "figure3.csv")
    assert not ((t["shape"] == "sphere") & (t["v"] == 2.0)).any()  # no invented point
    table, hist, missing = results.load(cfg, str(R))
    assert missing == ["sphere/v2/x0_y0"]


def test_points_are_means_over_realisations_with_their_spread(tmp_path):
    """Figure 3's point is the mean over the realisations and its error bar their SE, not one run's
    block SE; the fits see the same numbers."""
    cfg = resolve("quick", overrides={"drag.shifts_x_dp": [0.0, 7.0, 3.5]})
    R = _fake_results(tmp_path, cfg)
    rng = np.random.default_rng(5)
    truth = {}
    for s, v, sx, sy, rid in run_list(cfg):
        meta_p = R / "runs" / rid / "meta.json"
        m = json.load(open(meta_p))
        m["F_d_mean"] += rng.normal(0, 0.3)             # realisation spread 30x the block SE of 0.01
        json.dump(m, open(meta_p, "w"))
        truth.setdefault((s, v), []).append(m["F_d_mean"])
    cfg_path = tmp_path / "config.json"
    cfg_path.write_text(json.dumps(cfg))
    assert figures.main(["--config", str(cfg_path), "--results", str(R), "--only", "figure3"]) == 0
    t = pd.read_csv(R / "figures" / "figure3.csv")
    assert len(t) == len(truth) and set(t.n) == {3} and set(t.se_kind) == {"realisations"}
    for r in t.itertuples():
        F = np.array(truth[(r.shape, r.v)])
        assert r.F_d == pytest.approx(F.mean()) and r.F_d_se == pytest.approx(F.std(ddof=1) / math.sqrt(3))
    assert len(pd.read_csv(R / "figures" / "runs.csv")) == 3 * len(truth)
    assert np.allclose(t.F_d_block_se, 0.01)
    assert figures.main(["--config", str(cfg_path), "--results", str(R)]) == 0   # summary.md: the spread said
    ratio = np.median([np.std(F, ddof=1) / 0.01 for F in truth.values()])
    s = (R / "summary.md").read_text()
    assert f"the SD over realisations is {ratio:.2g}× the runs' block SE" in s
    assert "2 degree(s) of freedom: a 95 % interval is ± 4.3 SE" in s
    assert "Realisations a point would need to resolve the shape effect" in s   # its cost, from these realisations
    f = figures.fit_table(t).set_index("shape")
    assert f.loc["sphere", "F0"] == pytest.approx(t[(t["shape"] == "sphere") & (t.v == 0.1)].F_d.iloc[0])
    assert f.loc["sphere", "F0_se"] == pytest.approx(t[(t["shape"] == "sphere") & (t.v == 0.1)].F_d_se.iloc[0])


def _inbed_frame(rng, n, means, sd):
    """Synthetic in-bed runs: per realisation, each variant's F_d drawn around its mean."""
    rows = []
    for k in range(n):
        for var, mu in means.items():
            rows.append({"variant": var, "velocity": 1.0, "shift_x_dp": float(k), "shift_y_dp": 0.0,
                         "F_d_mean": rng.normal(mu, sd), "F_d_stderr": 1.0, "loading_mean": 50.0,
                         "removed": 100, "particles": 2000, "missed": 0, "wall_time_s": 1.0,
                         "us_per_particle_step": 2.0 if var == "single" else 1.0})
    return pd.DataFrame(rows)


def test_inbed_comparison_passes_noise_and_flags_a_bias():
    """studies.inbed.compare: over 200 synthetic checks of 8 realisations with a 15 % spread,
    an unbiased variant passes about 95 % of the time (2 SE), one biased by 40 % (about 4
    detectable-bias units here) almost never does."""
    from studies import inbed
    rng = np.random.default_rng(7)
    passed_null = passed_bias = 0
    for _ in range(200):
        df = _inbed_frame(rng, 8, {"sphere": 200.0, "single": 200.0, "facets": 280.0}, 30.0)
        comp = {c["variant"]: c for c in inbed.compare(df, inbed.summarise(df))}
        passed_null += comp["single"]["within"]
        passed_bias += comp["facets"]["within"]
        assert comp["single"]["cost_ratio"] == pytest.approx(2.0)
    assert 0.88 <= passed_null / 200 <= 0.99
    assert passed_bias / 200 <= 0.05


def test_inbed_comparison_uses_the_relative_floor_when_the_spread_is_small():
    from studies import inbed
    df = _inbed_frame(np.random.default_rng(1), 4, {"sphere": 200.0, "single": 205.0}, 0.5)
    c = inbed.compare(df, inbed.summarise(df))[0]
    assert c["tolerance"] == pytest.approx(0.03 * c["ref_mean"])  # 3 % of the sphere body's
    assert c["within"] and c["paired_mean"] == pytest.approx(0.025, abs=0.01)


def test_a_climbing_run_is_flagged_not_averaged_silently(tmp_path):
    cfg = resolve("quick")
    R = _fake_results(tmp_path, cfg)
    d = R / "runs" / "sphere" / velocity_tag(0.1) / "x0_y0"
    h = pd.read_csv(d / "force.csv")
    h["F_d"] = 1.0 + 100.0 * h["x"]                     # +1.2 N over the 0.012 m window, mean ~2.4 N
    h.to_csv(d / "force.csv", index=False)
    cfg_path = tmp_path / "config.json"
    cfg_path.write_text(json.dumps(cfg))
    assert figures.main(["--config", str(cfg_path), "--results", str(R), "--only", "figure3"]) == 0
    t = pd.read_csv(R / "figures" / "figure3.csv")
    flagged = t[~t.steady.astype(bool)]
    assert list(zip(flagged["shape"], flagged["v"])) == [("sphere", 0.1)]
    assert flagged.trend_rel.iloc[0] == pytest.approx(1.2 / 2.4, rel=0.05)
    assert figures.main(["--config", str(cfg_path), "--results", str(R)]) == 0
    text = (R / "summary.md").read_text()
    assert "Steady window: 17 of 18 points steady" in text
    assert "Left out of the fits and verdicts as not steady" in text and "sphere 0.1 m/s (+50%)" in text


def test_figure3_draws_every_point_and_the_fits_where_figure4_says(tmp_path, monkeypatch):
    """Figure 3's content, read from the drawn axes: every point of figure3.csv is drawn at its
    (v, F_d) with its error bar, and the sphere's Eq. 2 and Eq. 3 lines are F0 + alpha v^k with the
    figure4.csv fit values, not only files of some size."""
    cfg = resolve("quick")
    R = _fake_results(tmp_path, cfg)
    cfg_path = tmp_path / "config.json"
    cfg_path.write_text(json.dumps(cfg))
    drawn = {}
    real_save = figures.save

    def capture(fig, base):
        drawn[os.path.basename(base)] = [[(np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float),
                                           ln.get_linestyle(), ln.get_color()) for ln in ax.lines] for ax in fig.axes]
        real_save(fig, base)
    monkeypatch.setattr(figures, "save", capture)
    assert figures.main(["--config", str(cfg_path), "--results", str(R)]) == 0
    t = pd.read_csv(R / "figures" / "figure3.csv")
    f = pd.read_csv(R / "figures" / "figure4.csv").set_index("shape")
    b = drawn["figure3"][1]                                   # panel (b): F_d against v
    pts = {(round(x, 9), round(y, 9)) for xs, ys, ls, _ in b if ls in ("None", "") for x, y in zip(xs, ys)}
    assert len(t) == len(cfg["derived"]["shapes"]) * len(cfg["drag"]["velocities"])
    for r in t.itertuples():
        assert (round(r.v, 9), round(r.F_d, 9)) in pts, (r.shape, r.v)
    s = f.loc["sphere"]
    assert s.alpha1 != pytest.approx(s.alpha2)                  # the fake data tell the two fits apart
    for style, alpha, k in (("--", s.alpha1, 1), (":", s.alpha2, 2)):
        lines = [(xs, ys) for xs, ys, ls, c in b if ls == style and c == "black"]
        assert len(lines) == 1, style
        xs, ys = lines[0]
        assert ys == pytest.approx(s.F0 + alpha * xs ** k, rel=1e-9)


@pytest.mark.parametrize("overshoot", [0.0, 1e-3, 0.3])
@pytest.mark.parametrize("interval_D", [0.02, 0.01, 0.025, 1 / 30])
def test_loading_ramp_takes_the_rows_up_to_its_extent_whatever_the_record_interval(interval_D, overshoot):
    """One loading-ramp definition (validate and inbed): the rows up to LOADING_D D, the same rows
    whether labelled k * interval exactly (LIGGGHTS, with round-off) or a little past it (YADE closes
    a row at the first step beyond it: up to v dt, here up to 0.3 interval). Seen failing on CI with
    an exact x <= extent rule: YADE's ramp lost its last row and read 21-27 % below LIGGGHTS'."""
    D = 0.02
    k = np.arange(1, 61)
    x = (k + overshoot) * interval_D * D
    F = k.astype(float)                        # row k carries F = k: the mean tells which rows
    n = int(math.floor(LOADING_D / interval_D + 1e-9))
    assert loading_mean(x, F, D) == pytest.approx(F[:n].mean(), rel=1e-15)
    assert loading_mean(x, F, D, extent_D=0.2) == pytest.approx(F[:int(math.floor(0.2 / interval_D + 1e-9))].mean())
    assert math.isnan(loading_mean(x, F, D, extent_D=0.4 * interval_D))   # no row reaches it


def test_a_sweep_with_some_second_realisations_says_which_points_have_them(tmp_path):
    """quick-r2 part-way: the rough shapes have both realisations, the sphere only the first. Each
    point says what its error bar is; the run count is of runs, not points."""
    import shutil
    cfg = resolve("quick", overrides={"drag.shifts_x_dp": [0.0, 10.0]})
    R = _fake_results(tmp_path, cfg)
    for v in cfg["drag"]["velocities"]:
        shutil.rmtree(R / "runs" / "sphere" / velocity_tag(v) / "x10_y0")
    cfg_path = tmp_path / "config.json"
    cfg_path.write_text(json.dumps(cfg))
    assert figures.main(["--config", str(cfg_path), "--results", str(R)]) == 0
    t = pd.read_csv(R / "figures" / "figure3.csv")
    assert set(t[t["shape"] == "sphere"].n) == {1} and set(t[t["shape"] != "sphere"].n) == {2}
    assert set(t[t["shape"] == "sphere"].se_kind) == {"block"}
    s = (R / "summary.md").read_text()
    assert "Runs: 30 finished (18 points), 6 missing" in s
    assert "12 of 18 points are means over 2-2 realisations" in s and "the other 6 have one run" in s


def test_mean_se_of_known_values():
    from dragcore.steady import mean_se
    m, se = mean_se([1.0, 3.0])
    assert (m, se) == (2.0, 1.0)                          # sd sqrt(2), over sqrt(2)
    m, se = mean_se([2.0, 4.0, 9.0])
    assert m == 5.0 and se == pytest.approx(math.sqrt(13.0 / 3.0))   # sd^2 = (9 + 1 + 16) / 2 = 13
    assert mean_se([7.0])[0] == 7.0 and math.isnan(mean_se([7.0])[1])
    assert all(math.isnan(x) for x in mean_se([]))


def test_one_style_per_shape_in_every_figure():
    """analysis.plotting.shape_style: each shape of a grid its own (colour, marker), named by
    (D_f, R_r), the same in any figure that draws the same shapes."""
    from analysis.plotting import shape_style
    names = ["sphere", "df2.6_rr0.1_s1", "df2.6_rr0.2_s1", "df2.2_rr0.2_s1"]
    styles = [shape_style(n, names) for n in names]
    assert len({(str(s["color"]), s["marker"]) for s in styles}) == len(names)
    assert [s["label"] for s in styles] == ["sphere", "D_f 2.6, R_r 0.1", "D_f 2.6, R_r 0.2", "D_f 2.2, R_r 0.2"]
    assert shape_style("df2.6_rr0.2_s1", list(reversed(names))) == styles[2]
    assert shape_style("df2.6_rr0.2_s1", ["sphere", "df2.6_rr0.2_s1"]) == styles[2]   # whatever else is drawn
