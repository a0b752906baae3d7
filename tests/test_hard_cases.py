"""Stability on hard cases (issue 15, item 6), sized for CI on the ci bed: the fastest velocity of
Table 1 and a time step above the stability limit. The stated bounds: no non-finite force, no
sphere missed by the contact search, no sphere through the intruder (the largest intruder-sphere
overlap below a quarter of d_p, half a radius), and an unstable integration stopped by the
watchdog with a message and no result files.

Measured (docs/convergence.md): at E = 1e8 (quick, ci) and 10 m/s the rough shape's largest overlap
is 0.11 d_p, 3x the head-on impact estimate v sqrt(m/k): the soft profiles are not accurate at
10 m/s (quick stops at 5 m/s). That is a finding about E = 1e8, not a failure of the run."""
import json
import math
import os

import pandas as pd
import pytest

from conftest import run_yade

pytestmark = pytest.mark.yade
MAX_OVERLAP_DP = 0.25   # no sphere through the intruder (r / 2)


@pytest.mark.parametrize("contact", ["single", "sphere"])
def test_ten_metres_per_second(ci_inputs, tmp_path, contact):
    cfg_p, bed, shapes = ci_inputs
    stl = os.path.join(shapes, "sphere.stl" if contact == "sphere" else "df2.6_rr0.2_s1.stl")
    out = tmp_path / "run"
    run_yade(["yade_scripts/drag.py", cfg_p, bed, stl, "10.0", out, "--contact", contact], timeout=1200)
    m = json.load(open(out / "meta.json"))
    h = pd.read_csv(out / "force.csv")
    d_p = m["config"]["bed"]["d_p"]
    assert h[["F_d", "Fx", "Fy", "Fz", "KE_bed"]].notna().all().all()
    assert math.isfinite(m["F_d_mean"]) and m["F_d_mean"] > 0
    assert h.x.iloc[-1] >= m["travel"] * (1 - 1e-9)
    if contact == "single":   # the roughest shape of the ci grid, the fastest velocity
        ic = m["intruder_contact"]
        assert ic["missed"] == 0 and ic["dropped_pairs"] == 0
        assert ic["max_overlap"] < MAX_OVERLAP_DP * d_p, ic["max_overlap"] / d_p


def test_time_step_above_the_stability_limit_is_stopped(ci_inputs, tmp_path):
    cfg_p, bed, shapes = ci_inputs
    cfg = json.load(open(cfg_p))
    # the config refuses dt > 0.3 sqrt(m/k) (analysis/config.py); this writes the JSON by hand, as a
    # user bypassing the loader would, to check the run's own watchdog
    cfg["derived"]["dt"] = 2.5 * cfg["derived"]["t_c"]
    p = tmp_path / "cfg.json"
    p.write_text(json.dumps(cfg))
    out = tmp_path / "run"
    r = run_yade(["yade_scripts/drag.py", p, bed, os.path.join(shapes, "sphere.stl"), "1.0", out, "--contact", "sphere"],
                 check=False, timeout=1200)
    assert r.returncode != 0
    assert "unstable" in r.stdout + r.stderr and "2.5 sqrt(m_min/kn_max)" in r.stdout + r.stderr
    assert not (out / "meta.json").exists() and not (out / "force.csv").exists()
