"""The intruder contact swept past one still sphere (studies/edgesweep.py): the single contact is
Coulomb's law on a flat plate (a known answer, no solver), LIGGGHTS' mesh contact is the same law
there step by step, and the kept measurement on the sphere's mesh is what the code gives."""
import os

import numpy as np
import pandas as pd
import pytest

from analysis.config import resolve
from studies import edgesweep, skeleton

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KEPT = os.path.join(ROOT, "reference", "edgesweep_ci")


@pytest.fixture(scope="module")
def cfg():
    return resolve("ci", overrides={"drag.settle_damping": 0.0})


def test_the_single_contact_on_a_flat_plate_is_coulombs_law(cfg):
    tris, centre, x0, x1 = edgesweep.case_geometry(cfg, "flat2")
    v, dt = 1.0, cfg["derived"]["dt"]
    F = edgesweep.project_side(cfg, tris, centre, x0, v, 400)
    m = cfg["derived"]["matched"]
    delta = edgesweep.DEPTH_OF_R * cfg["bed"]["d_p"] / 2
    fn = m["kn_wall"] * delta
    assert np.allclose(F[:, 2], -fn, rtol=1e-9)                   # the plate pushed down by kn delta
    cap = cfg["material"]["friction"] * fn
    k = np.arange(1, 401)
    expect = -np.minimum(m["kt_wall"] * v * dt * k, cap)          # the spring grows with the slip, then slides
    assert np.allclose(F[:, 0], expect, rtol=1e-9)
    assert np.isclose(F[:, 0], -cap, rtol=1e-12).sum() > 300


@pytest.mark.liggghts
def test_both_contacts_agree_on_a_plate_and_the_kept_sweep_is_what_the_code_gives(cfg, tmp_path):
    cases = ["flat2", "sphere_0.005r"]
    skeleton.main(edgesweep, ["--profile", "ci", "--out", str(tmp_path), "--cases", *cases])
    t = pd.read_csv(tmp_path / "sweep_flat2.csv")
    for c in "xyz":                                               # the same law on a flat plate, step by step
        assert np.allclose(t[f"F{c}_project"], t[f"F{c}_liggghts"], rtol=1e-5, atol=1e-9)
    s = pd.read_csv(tmp_path / "sweep_sphere_0.005r.csv")
    across = lambda side: np.hypot(s[f"Fy_{side}"], s[f"Fz_{side}"])   # noqa: E731
    on = across("project") > 0
    # on the sphere's mesh LIGGGHTS never counts less than the one contact, and twice it somewhere
    assert (across("liggghts")[on] >= across("project")[on] * (1 - 1e-5)).all()   # 1e-5: the force file's digits
    assert (across("liggghts")[on] / across("project")[on]).max() > 1.9
    got = pd.read_csv(tmp_path / "summary.csv").set_index("case")
    kept = pd.read_csv(os.path.join(KEPT, "summary.csv")).set_index("case")
    for c in cases:
        for k in ("contact_steps_project", "contact_steps_liggghts", "Jx_ratio_minus_1", "Jn_ratio_minus_1"):
            assert got.loc[c, k] == pytest.approx(kept.loc[c, k], rel=1e-4, abs=1e-6), f"reference/edgesweep_ci {c} {k} is stale"


def test_a_bad_velocity_is_refused_with_its_range(tmp_path):
    with pytest.raises(SystemExit, match="allowed 0 < v"):
        skeleton.main(edgesweep, ["--profile", "ci", "--out", str(tmp_path), "--velocity", "-1"])
    assert not any(tmp_path.iterdir())
