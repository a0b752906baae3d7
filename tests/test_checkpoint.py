"""A driven run killed (SIGKILL) after a checkpoint resumes from it when started again: no
result files while killed, the rows up to the checkpoint kept, the continuation the same dynamics
(round-off apart), the checkpoint removed once complete; a checkpoint of another run is discarded."""
import json
import os
import signal
import subprocess
import time

import pandas as pd
import pytest
from conftest import ROOT, run_yade

from analysis import solver

pytestmark = pytest.mark.yade


def _cfg(tmp_path, checkpoint_s):
    from analysis.config import resolve
    p = tmp_path / f"cfg{checkpoint_s:g}.json"
    # half of ci's travel: 15 rows, the first checkpoint a second into the drive (rows 1-3 of them)
    p.write_text(json.dumps(resolve("ci", overrides={"drag.checkpoint_s": checkpoint_s, "drag.threads": 1,
                                                     "drag.travel_D": 0.3, "drag.window_D": [0.15, 0.3]})))
    return str(p)


def _kill_after_checkpoint(args, out):
    p = subprocess.Popen(solver.yade(args[0], args[1:], 1), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    marker = os.path.join(out, "checkpoint", "checkpoint.json")
    t0 = time.time()
    while not os.path.isfile(marker) and p.poll() is None and time.time() - t0 < 600:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    return json.load(open(marker))


def test_killed_run_resumes_from_its_checkpoint(ci_inputs, tmp_path):
    _, bed, shapes = ci_inputs
    stl = os.path.join(shapes, "sphere.stl")
    a_out, b_out = str(tmp_path / "a"), str(tmp_path / "b")
    run_yade(["yade_scripts/drag.py", _cfg(tmp_path, 0.0), bed, stl, "1.0", a_out])
    args = ["yade_scripts/drag.py", _cfg(tmp_path, 1.0), bed, stl, "1.0", b_out]
    ck = _kill_after_checkpoint(args, b_out)
    assert not os.path.exists(os.path.join(b_out, "meta.json")) and not os.path.exists(os.path.join(b_out, "force.csv"))
    p = run_yade(args)
    assert "resumed from" in p.stdout
    meta = json.load(open(os.path.join(b_out, "meta.json")))
    assert meta["resumed_from_checkpoint"] >= 1
    assert not [f for f in os.listdir(b_out) if f.startswith("checkpoint")]
    A, B = pd.read_csv(os.path.join(a_out, "force.csv")), pd.read_csv(os.path.join(b_out, "force.csv"))
    assert len(A) == len(B) and (A.x == B.x).all()
    k = ck["rows"]
    assert 0 < k < len(A) - 3
    assert (A.F_d[:k] == B.F_d[:k]).all()                      # the rows before the kill, kept as written
    scale = A.F_d.abs().max()
    # the continuation: the same state, so the same forces until round-off (collider re-initialised,
    # a neighbour-list rebuild) grows chaotically, as between any two runs (test_drag's twin)
    assert (A.F_d[k:k + 3] - B.F_d[k:k + 3]).abs().max() < 1e-5 * scale


def test_a_checkpoint_of_another_run_is_discarded(ci_inputs, tmp_path):
    _, bed, shapes = ci_inputs
    stl = os.path.join(shapes, "sphere.stl")
    out = str(tmp_path / "c")
    args = ["yade_scripts/drag.py", _cfg(tmp_path, 1.0), bed, stl, "1.0", out]
    _kill_after_checkpoint(args, out)
    marker = os.path.join(out, "checkpoint", "checkpoint.json")
    ck = json.load(open(marker))
    ck["fingerprint"] = "another run"
    json.dump(ck, open(marker, "w"))
    p = run_yade(args)
    assert "discarded" in p.stdout and "resumed from" not in p.stdout
    assert json.load(open(os.path.join(out, "meta.json")))["resumed_from_checkpoint"] == 0
