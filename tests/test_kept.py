"""The kept sweep of the default profile (reference/quick_figure3/) is this code's result: it is still
quick's sweep, it ran on the kept bed, and its first rows reproduce from that bed and a shape
generated now. A change to the physics (law, contact, integration, shape generation) fails here:
then the kept sweep is stale and is recomputed and kept again (`make figure3 keep`), or its README
says what it no longer is."""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, cut_travel, run_yade

from analysis.config import bed_key, resolve, same_run_config
from kept.identity import same_bed

KEPT = os.path.join(ROOT, "reference", "quick_figure3")
RUN = os.path.join("df2.6_rr0.2_s1", "v3", "x0_y0")   # the roughest shape: mesh, single contact, bed
TRAVEL_D = 0.05                                        # five of quick's 0.01 D rows


def test_the_kept_sweep_is_quicks_and_ran_on_the_kept_bed():
    cfg = json.load(open(os.path.join(KEPT, "config.json")))
    assert same_run_config(cfg, resolve("quick"), stage="runs"), \
        "configs/quick.yaml changed a key the runs read: reference/quick_figure3 is not quick's sweep any more"
    kept_bed = os.path.join(ROOT, "reference", "beds", bed_key(cfg))
    assert os.path.isfile(os.path.join(kept_bed, "bed.txt")), f"the kept bed {kept_bed} is missing"
    assert same_bed(json.load(open(os.path.join(KEPT, "bed_summary.json"))),
                    json.load(open(os.path.join(kept_bed, "bed_summary.json"))))
    info = json.load(open(os.path.join(KEPT, "keep.json")))
    assert info["missing"] == [] and len(info["runs_in_folder"]) == len(resolve("quick")["derived"]["shapes"]) * 6


@pytest.mark.yade
def test_the_kept_sweep_reproduces_from_the_kept_bed(tmp_path):
    m = json.load(open(os.path.join(KEPT, "runs", RUN, "meta.json")))
    cfg = m["config"]
    bed = os.path.join(ROOT, "reference", "beds", bed_key(cfg), "bed.txt")
    cfg_p = tmp_path / "config.json"
    cfg_p.write_text(json.dumps(cfg))
    subprocess.run([sys.executable, "-m", "shapegen", "--config", str(cfg_p), "--name", m["shape"]["name"],
                    "--out", str(tmp_path / "shapes")], cwd=ROOT, check=True, capture_output=True)
    shape = json.load(open(tmp_path / "shapes" / (m["shape"]["name"] + ".json")))
    assert shape["faces"] == m["shape"]["faces"] and shape["volume"] == pytest.approx(m["shape"]["volume"], rel=1e-12)
    # the same run cut at TRAVEL_D: its rows up to there do not depend on the travel (test_drag)
    short = cut_travel(cfg, TRAVEL_D, [0.01, TRAVEL_D])
    short_p = tmp_path / "short.json"
    short_p.write_text(json.dumps(short))
    run_yade(["yade_scripts/drag.py", short_p, bed, tmp_path / "shapes" / (m["shape"]["name"] + ".stl"),
              repr(m["velocity"]), tmp_path / "run", "--shift-dp", repr(m["shift_dp"]), "--shift-y-dp",
              repr(m["shift_y_dp"])], timeout=1200, threads=1)
    new = pd.read_csv(tmp_path / "run" / "force.csv")
    old = pd.read_csv(os.path.join(KEPT, "runs", RUN, "force.csv")).iloc[:len(new)]
    assert len(new) == 5 and new.steps.tolist() == old.steps.tolist()
    # force.csv holds 9 significant digits; another CPU of the same kind may round differently
    # in the last bits, which a few hundred steps do not grow to 1e-6
    for col in ("F_d", "Fx", "Fy", "Fz", "contacts", "KE_bed"):
        scale = float(np.abs(old[col]).max())
        np.testing.assert_allclose(new[col], old[col], rtol=1e-6, atol=1e-6 * scale, err_msg=col)
