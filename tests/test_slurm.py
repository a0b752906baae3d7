"""A two-run sweep of ci through a real single-node SLURM (Debian's slurm-wlm and munge,
started here on localhost by cluster/slurm-localhost.sh and stopped after), driven by the same
Makefile with RUN_PREFIX="srun ...", against the same two runs made locally.

YADE's OpenMP force sums at 2 threads are not bitwise reproducible (two runs of the same inputs
differ by 3e-7 in the first row, then chaotically, so their window means differ like two
realisations: a first version of this test compared them within 2 block SE and failed at 2.04),
so both sides run at one thread (THREADS=1), where YADE is deterministic: the runs must go through
SLURM (its job id in the provenance) and give the local force.csv bit for bit."""
import json
import os
import shutil
import subprocess

import pytest
from conftest import CI, ROOT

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


def _copy_inputs(res):
    """The ci config, bed and shapes into another RESULTS tree (mtimes kept: make rebuilds none)."""
    (res / "ci").mkdir(parents=True)
    for f in os.listdir(CI):
        if f.startswith("config") or f in ("bed", "shapes"):
            src = os.path.join(CI, f)
            if os.path.isdir(src):
                shutil.copytree(src, res / "ci" / f, symlinks=True)
            else:
                shutil.copy2(src, res / "ci" / f)


def _make_runs(res, env, prefix=None):
    targets = [str(res / "ci" / "runs" / r / "meta.json") for r in RUNS]
    # one OpenMP thread: YADE is then bitwise reproducible (at 2 threads two runs of the same inputs
    # differ by round-off from the first row and then chaotically, measured)
    args = ["make", "--no-print-directory", "-j2", "PROFILE=ci", f"RESULTS={res}", "THREADS=1", *targets]
    if prefix:
        args.insert(4, f"RUN_PREFIX={prefix}")
    p = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "bed.py" not in p.stdout                                   # the copied bed was used, not rebuilt
    return targets


def test_two_runs_through_slurm_equal_the_local_ones(ci_inputs, slurm, tmp_path):
    local, through = tmp_path / "local", tmp_path / "slurm"
    _copy_inputs(local)
    _copy_inputs(through)
    env_local = {k: v for k, v in slurm.items() if not k.startswith("SLURM")}
    loc = _make_runs(local, env_local)
    sl = _make_runs(through, slurm, prefix="srun -N1 -n1 -c1")
    for r, a_p, b_p in zip(RUNS, loc, sl):
        a, b = json.load(open(a_p)), json.load(open(b_p))
        assert a["provenance"]["slurm_job_id"] is None and b["provenance"]["slurm_job_id"], r
        assert a["config"] == b["config"] and a["provenance"]["threads"] == b["provenance"]["threads"] == 1
        A = open(os.path.join(os.path.dirname(a_p), "force.csv")).read()
        B = open(os.path.join(os.path.dirname(b_p), "force.csv")).read()
        assert A == B, r                                               # the same run, bit for bit
        assert a["F_d_mean"] == b["F_d_mean"]
