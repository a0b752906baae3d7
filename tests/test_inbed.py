"""In the bed: the meshed sphere with the single-surface contact against the same intruder as one
YADE sphere body, over realisations (studies/inbed.py). The check's 24 runs (about 15 min on 2
cores) are kept in reference/inbed_ci with the ci bed they ran on (`make inbed PROFILE=ci
INBED_ARGS="--keep reference/inbed_ci"`). Here the comparison is recomputed from them by this code,
and their first rows (the loading ramp the check compares) are reproduced from the kept bed by
this code's runs: a change to the contact, the law or the start fails there, and the check is then
run and kept again."""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, cut_travel

from analysis.config import resolve, same_run_config
from dragcore.steady import LOADING_D
from studies import inbed

KEPT = os.path.join(ROOT, "reference", "inbed_ci")


def kept_config():
    return json.load(open(os.path.join(KEPT, "config.json")))


@pytest.fixture(scope="module")
def recomputed():
    """The kept runs through this code's collect, summarise and compare."""
    cfg = kept_config()
    df, _ = inbed.collect(cfg, os.path.join(KEPT, "runs"))
    comp = inbed.compare(df, inbed.summarise(df))
    return df, {(c["variant"], c["velocity"]): c for c in comp}


def test_the_kept_check_is_cis_and_whole():
    cfg, ci = kept_config(), resolve("ci")
    assert same_run_config(cfg, ci, stage="runs") and cfg["inbed"] == ci["inbed"], \
        "configs/ci.yaml changed a key the check reads: reference/inbed_ci is stale (rerun and keep it)"
    info = json.load(open(os.path.join(KEPT, "keep.json")))
    assert info["runs"] == info["runs_expected"] == len(inbed.runs(cfg)) == 24
    assert inbed.study_variants(cfg) and not cfg["inbed"]["study_velocities"]   # the control is the study's
    for r in inbed.runs(cfg):
        m = json.load(open(os.path.join(inbed.run_dir(os.path.join(KEPT, "runs"), *r), "meta.json")))
        assert not m["provenance"]["git_dirty"] and m["provenance"]["threads"] == 1, r


def test_the_kept_comparison_is_this_codes(recomputed):
    """comparison.json as kept equals the comparison this code computes from the kept runs."""
    _, comp = recomputed
    kept = {(c["variant"], c["velocity"]): c for c in json.load(open(os.path.join(KEPT, "comparison.json")))}
    assert kept.keys() == comp.keys()
    for k, c in comp.items():
        for key, val in c.items():
            if isinstance(val, float):
                assert kept[k][key] == pytest.approx(val, rel=1e-12, nan_ok=True), (k, key)
            else:
                assert kept[k][key] == val, (k, key)


def test_single_contact_matches_the_sphere_body_over_realisations(recomputed):
    """The check: mean F_d over realisations within 3 % or 2 combined SE (over realisations) of the
    sphere body's; the same rule on the paired loading ramps (dragcore.steady's one definition,
    x <= 0.1 D, before the first slip: the sharp one; on the kept bed: single +0.2 +- 0.2 %).
    Measured with an earlier x <= 0.2 D ramp: single +0.4 +- 0.5 %, twin +1.0 +- 0.6 %, raw facets
    +5.3 +- 0.8 %, flagged; the window cannot see the facets, +1.8 % with 2 SE = 23 %
    (docs/intruder-contact.md). In every realisation the same spheres removed and none missed by
    the neighbour search."""
    _, comp = recomputed
    c = comp[("single", 1.0)]
    assert c["realisations"] == 8
    assert c["same_removed"] and c["missed"] == 0
    assert c["ramp_within"], (c["ramp_mean"], c["ramp_se"], c["ramp_rel"])
    assert c["within"], (c["rel_diff"], c["tolerance"], c["paired_rel"])


def test_the_verdict_by_hand_from_the_kept_files():
    """The check's numbers computed here from the kept files alone (each run's force.csv, its
    window from its meta.json), without the study's code: the window mean of every run, their mean
    and SE over the 8 realisations per variant, and the rule (within 3 % or 2 combined SE)."""
    import glob
    import math

    import numpy as np
    import pandas as pd
    means = {}
    for var in ("single", "sphere"):
        got = []
        for d in sorted(glob.glob(os.path.join(KEPT, "runs", var, "v1_*"))):
            m = json.load(open(os.path.join(d, "meta.json")))
            h = pd.read_csv(os.path.join(d, "force.csv"))
            w = (h.x > m["window"][0]) & (h.x <= m["window"][1] * (1 + 1e-9))
            got.append(float((h.F_d[w] * h.steps[w]).sum() / h.steps[w].sum()))
        assert len(got) == 8, var
        means[var] = (np.mean(got), np.std(got, ddof=1) / math.sqrt(len(got)))
    (a, sa), (b, sb) = means["single"], means["sphere"]
    kept = {(c["variant"], c["velocity"]): c for c in json.load(open(os.path.join(KEPT, "comparison.json")))}
    c = kept[("single", 1.0)]
    # force.csv holds 9 significant digits, meta.json the full means: agreement to 1e-6
    assert c["F_d_mean"] == pytest.approx(a, rel=1e-6) and c["ref_mean"] == pytest.approx(b, rel=1e-6)
    assert c["F_d_se"] == pytest.approx(sa, rel=1e-6) and c["ref_se"] == pytest.approx(sb, rel=1e-6)
    within = abs(a - b) <= max(0.03 * b, 2 * math.hypot(sa, sb))
    assert c["within"] == within and within


def test_every_realisation_is_the_same_bed_and_start_for_every_variant(recomputed):
    """The check's grid: 3 variants x the 8 bed shifts at 1 m/s, one run each; in each realisation
    every variant lost the same number of spheres to the intruder (the same bed, start and sphere
    of diameter D: the single contact's mesh and the sphere body remove what overlaps it) and kept
    the same number, and the twin (started 4 um further) within one sphere."""
    df, _ = recomputed
    assert sorted(df.variant.unique()) == ["single", "sphere", "twin"] and set(df.velocity) == {1.0}
    assert len(df) == 24 and len(df.drop_duplicates(["variant", "shift_x_dp", "shift_y_dp"])) == 24
    for _, g in df.groupby(["shift_x_dp", "shift_y_dp"]):
        by = g.set_index("variant")
        assert by.removed["single"] == by.removed["sphere"], g
        assert by.particles["single"] == by.particles["sphere"], g
        assert abs(by.removed["twin"] - by.removed["sphere"]) <= 1, g


@pytest.mark.yade
@pytest.mark.parametrize("var", inbed.CORE)
def test_the_kept_runs_reproduce_from_the_kept_bed(var, tmp_path):
    """Each variant's run of the first realisation, cut after the loading ramp, through the check's
    own command on the kept bed with a sphere meshed now: its rows are the kept run's first ones."""
    cfg = kept_config()
    cfg_p = tmp_path / "config.json"
    cfg_p.write_text(json.dumps(cfg))
    subprocess.run([sys.executable, "-m", "shapegen", "--config", str(cfg_p), "--name", "sphere", "--out",
                    str(tmp_path / "shapes")], cwd=ROOT, check=True, capture_output=True)
    r = (var, 1.0) + inbed.realisations(cfg)[0]
    old_dir = inbed.run_dir(os.path.join(KEPT, "runs"), *r)
    m = json.load(open(os.path.join(old_dir, "meta.json")))
    shape = json.load(open(tmp_path / "shapes" / "sphere.json"))
    assert shape["faces"] == m["shape"]["faces"] and shape["volume"] == pytest.approx(m["shape"]["volume"], rel=1e-12)
    short = cut_travel(cfg, LOADING_D, [0.5 * LOADING_D, LOADING_D])   # the same run cut at the ramp's end (test_drag)
    short_p = tmp_path / "short.json"
    short_p.write_text(json.dumps(short))
    cmd = inbed.command(short, str(short_p), os.path.join(KEPT, "bed", "bed.txt"), str(tmp_path / "shapes" / "sphere.stl"),
                        str(tmp_path), *r, str(tmp_path / "run"))
    assert "-j1" in cmd     # as the kept runs: one thread, bit for bit
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    new = pd.read_csv(tmp_path / "run" / "force.csv")
    old = pd.read_csv(os.path.join(old_dir, "force.csv")).iloc[:len(new)]
    assert len(new) == round(LOADING_D / cfg["drag"]["record_interval_D"]) and new.steps.tolist() == old.steps.tolist()
    assert json.load(open(tmp_path / "run" / "meta.json"))["removed"] == m["removed"]
    # force.csv holds 9 significant digits; another CPU of the same kind may round differently in
    # the last bits, which a few hundred steps do not grow to 1e-6
    for col in ("F_d", "Fx", "Fy", "Fz", "contacts", "KE_bed"):
        scale = float(np.abs(old[col]).max())
        np.testing.assert_allclose(new[col], old[col], rtol=1e-6, atol=1e-6 * scale, err_msg=col)


@pytest.mark.parametrize("args, words", [
    (["--velocities", "-1"], ["--velocities", "-1", "0 < v <= 100"]),
    (["--mesh-dp", "0"], ["--mesh-dp", "0.0", "mesh edge"]),
    (["--profile", "nope"], ["nope"]),
])
def test_bad_inputs_fail_clearly(args, words, tmp_path):
    argv = ([] if "--profile" in args else ["--profile", "ci"]) + args
    p = subprocess.run([sys.executable, "-m", "studies.inbed", *argv, "--report-only"], cwd=ROOT,
                       capture_output=True, text=True)
    assert p.returncode != 0
    for w in words:
        assert w in p.stderr, p.stderr
