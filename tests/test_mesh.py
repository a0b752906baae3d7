"""studies/mesh.py: bad study values are refused with the value and the allowed range; the
summary pairs each mesh with the finest on the same realisation (no YADE)."""
import math
import subprocess
import sys

import pandas as pd
import pytest
from conftest import ROOT

from studies import mesh

GOOD = {"shapes": "[sphere]", "meshes_dp": "[0.1, 0.05]", "velocities": "[3.0]", "shifts_x_dp": "[0.0]"}


@pytest.mark.parametrize("key, value, words", [
    ("meshes_dp", "[0.005]", "meshes_dp[0] = 0.005 is out of range: allowed >= 0.01 and <= 1.0"),
    ("velocities", "[0.0]", "velocities[0] = 0.0 is out of range: allowed > 0 and <= 100.0"),
    ("shifts_x_dp", "[14.0]", "shifts_x_dp[0] = 14.0 d_p (allowed: 0 <= shift < the bed's Lx = 14 d_p)"),
    ("shapes", "[cube]", "shape 'cube' (allowed: 'sphere' or df<D_f>_rr<R_r>_s<seed>"),
    ("travle_D", "2.0", "unknown key 'travle_D'"),
    ("travel_D", "0.1", "travel_D = 0.1 is out of range: allowed >= 0.2 and <= 100.0"),
])
def test_bad_study_values_are_refused(tmp_path, key, value, words):
    s = dict(GOOD, **{key: value})
    p = tmp_path / "mesh.yaml"
    p.write_text("".join(f"{k}: {v}\n" for k, v in s.items()))
    r = subprocess.run([sys.executable, "-m", "studies.mesh", "--profile", "ci", "--study", str(p), "--out", str(tmp_path / "o")],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0 and words in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()


def test_changes_are_paired_against_the_finest_mesh_and_the_sphere():
    rows = []
    for sx, scale in ((0.0, 1.0), (7.0, 2.0)):            # realisation 2 reads twice realisation 1
        for m, f in ((0.1, 1.1), (0.05, 1.0)):             # the coarse mesh +10 % on the rough shape, in both
            rows.append({"shape": "sphere", "mesh_dp": m, "v": 3.0, "shift_x_dp": sx, "faces": 1, "F_load": 10 * scale,
                         "F_early": 20 * scale, "F_window": 30 * scale, "max_overlap_dp": 0.01, "missed": 0,
                         "max_jump_rel": 2.0, "multi_patch_steps": 0, "us_per_particle_step": 1.0})
            rows.append({"shape": "df2.6_rr0.2_s1", "mesh_dp": m, "v": 3.0, "shift_x_dp": sx, "faces": 1,
                         "F_load": 15 * scale * f, "F_early": 25 * scale * f, "F_window": 40 * scale * f,
                         "max_overlap_dp": 0.02, "missed": 0, "max_jump_rel": 2.0, "multi_patch_steps": 3,
                         "us_per_particle_step": 1.0})
    s = mesh.summarise(pd.DataFrame(rows), 0.05).set_index(["shape", "mesh_dp"])
    r = s.loc[("df2.6_rr0.2_s1", 0.1)]
    assert r.F_window_vs_finest == pytest.approx(0.1) and r.F_window_vs_finest_se == pytest.approx(0.0, abs=1e-12)
    assert r.F_window == pytest.approx(40 * 1.1 * 1.5) and r.F_window_se == pytest.approx(40 * 1.1 * 0.5 / 1)
    assert r.F_window_minus_sphere == pytest.approx((44 - 30 + 88 - 60) / 2)
    assert s.loc[("sphere", 0.1)].F_window_vs_finest == pytest.approx(0.0)           # the sphere rows: no mesh effect
    assert math.isnan(s.loc[("sphere", 0.1)].get("F_window_minus_sphere", float("nan")))
