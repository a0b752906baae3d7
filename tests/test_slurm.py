"""Issue 13: a two-run sweep of ci through a real single-node SLURM (Debian's slurm-wlm and munge,
started here on localhost by cluster/slurm-localhost.sh and stopped after), driven by the same
Makefile with RUN_PREFIX="srun ...", against the same two runs made locally.

YADE's OpenMP force sums (ci runs 2 threads) are not bitwise reproducible, so two runs of the same
inputs differ by round-off from the first row (measured 3e-7) and then chaotically; the check is
therefore: the same config and bed, the runs really went through SLURM (its job id in the
provenance), the first rows equal to 1e-5, the window means within 2 combined SE."""
import json
import math
import os
import shutil
import subprocess

import pandas as pd
import pytest

from conftest import CI, ROOT, make

pytestmark = [pytest.mark.yade, pytest.mark.slurm]
RUNS = ["sphere/v1/x0_y0", "sphere/v3/x0_y0"]


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    if os.geteuid() != 0:
        pytest.skip("starting munged and the SLURM daemons needs root (CI runs as root)")
    d = tmp_path_factory.mktemp("slurm")
    script = os.path.join(ROOT, "cluster", "slurm-localhost.sh")
    p = subprocess.run([script, "start", str(d)], capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    env = dict(os.environ, SLURM_CONF=str(d / "slurm.conf"))
    try:
        yield env
    finally:
        subprocess.run([script, "stop", str(d)], capture_output=True, timeout=60)


def test_two_runs_through_slurm_equal_the_local_ones(ci_inputs, slurm, tmp_path):
    local = [os.path.join(CI, "runs", r, "meta.json") for r in RUNS]
    make(*[os.path.relpath(m, ROOT) for m in local])
    res = tmp_path / "res"
    (res / "ci").mkdir(parents=True)
    for f in os.listdir(CI):   # the same config, bed and shapes (mtimes kept: make rebuilds none of them)
        if f.startswith("config") or f in ("bed", "shapes"):
            src = os.path.join(CI, f)
            (shutil.copytree if os.path.isdir(src) else shutil.copy2)(src, res / "ci" / f, **({"symlinks": True} if os.path.isdir(src) else {}))
    targets = [str(res / "ci" / "runs" / r / "meta.json") for r in RUNS]
    p = subprocess.run(["make", "--no-print-directory", "-j2", "PROFILE=ci", f"RESULTS={res}",
                        "RUN_PREFIX=srun -N1 -n1 -c2", *targets], cwd=ROOT, env=slurm, capture_output=True, text=True,
                       timeout=3600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "bed.py" not in p.stdout                                   # the copied bed was used, not rebuilt
    for r, loc, sl in zip(RUNS, local, targets):
        a, b = json.load(open(loc)), json.load(open(sl))
        assert a["provenance"]["slurm_job_id"] is None and b["provenance"]["slurm_job_id"], r
        assert a["config"] == b["config"] and a["particles"] == b["particles"] and a["removed"] == b["removed"]
        A = pd.read_csv(os.path.join(os.path.dirname(loc), "force.csv"))
        B = pd.read_csv(os.path.join(os.path.dirname(sl), "force.csv"))
        assert len(A) == len(B) and (A.x == B.x).all()
        assert abs(A.F_d[0] - B.F_d[0]) < 1e-5 * abs(A.F_d[0])
        assert abs(a["F_d_mean"] - b["F_d_mean"]) < 2 * math.hypot(a["F_d_stderr"], b["F_d_stderr"]), (r, a["F_d_mean"], b["F_d_mean"])
