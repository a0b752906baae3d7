"""Every Python-driven study builds its solver commands in analysis/solver.py, honouring YADE and
RUN_PREFIX as the Makefile's runs do; a YADE run goes through the batch launcher under the
interpreter YADE's executable names."""
import pytest

from analysis import solver
from analysis.config import resolve
from studies import convergence, inbed, paperbox, validate

PY = "/opt/yade-test/bin/python3"


@pytest.fixture()
def env(monkeypatch, tmp_path):
    yade = tmp_path / "yade-test"
    yade.write_text(f"#!{PY}\nprint('a YADE start-up script')\n")
    yade.chmod(0o755)
    monkeypatch.setenv("YADE", str(yade))
    monkeypatch.setenv("RUN_PREFIX", "srun --exclusive -c 4")


def test_prefix_and_executable(env):
    assert solver.yade("yade_scripts/drag.py", ["a", 1.5], 4) == \
        ["srun", "--exclusive", "-c", "4", PY, "yade_scripts/batch.py", "-j4", "yade_scripts/drag.py", "a", "1.5"]
    assert solver.liggghts_run(["c"])[:4] == ["srun", "--exclusive", "-c", "4"]


def test_no_prefix_by_default(monkeypatch):
    monkeypatch.delenv("RUN_PREFIX", raising=False)
    monkeypatch.delenv("YADE", raising=False)
    assert solver.yade("s.py", [], 1)[-3:] == ["yade_scripts/batch.py", "-j1", "s.py"]


def test_an_env_interpreter_line_and_a_missing_yade(monkeypatch, tmp_path):
    yade = tmp_path / "yade-env"
    yade.write_text("#!/usr/bin/env python3\n")
    yade.chmod(0o755)
    monkeypatch.setenv("YADE", str(yade))
    assert solver.yade_python() == ["/usr/bin/env", "python3"]
    monkeypatch.setenv("YADE", str(tmp_path / "no-such-yade"))
    assert solver.yade_python() == ["python3"]   # the launcher then names the missing executable


def test_every_study_uses_it(env, tmp_path):
    cfg = resolve("ci")
    cmds = [validate.command("c.json", "b.txt", "s.stl", "yade", "matched", 1.0, 0.0, "out", 2),
            validate.command("c.json", "b.txt", "s.stl", "liggghts", "matched", 1.0, 0.0, "out", 2),
            inbed.command(cfg, "c.json", "b.txt", "s.stl", str(tmp_path), "sphere", 1.0, 0.0, 0.0, "out")]
    study = {"velocities": [1.0], "realisations": {"shifts_x_dp": [0.0], "shifts_y_dp": [0.0]},
             "variants": [{"name": "base", "knob": "base", "value": "p"}]}
    prepared = convergence.prepare("ci", study, str(tmp_path), str(tmp_path / "beds"))
    cmds += [t[1] for t in convergence.run_tasks(prepared, study, str(tmp_path), "s.stl")]
    ref_study = {"name": "r", "profile": "ci", "tiles": [1, 1], "solver": "liggghts", "law": "matched", "velocities": [1.0],
                 "realisations": {"shifts_x_dp": [0.0]}, "ranks": 1, "bed_threads": 1}
    rcfg, rp = paperbox.prepare(ref_study, str(tmp_path / "ref"), str(tmp_path / "beds"))
    cmds += [t[1] for t in paperbox.tasks(ref_study, rcfg, rp, "s.stl")]
    yade_ref = dict(ref_study, solver="yade", threads=2)
    cmds += [t[1] for t in paperbox.tasks(yade_ref, rcfg, rp, "s.stl")]
    for c in cmds:
        assert c[:4] == ["srun", "--exclusive", "-c", "4"], c
    assert cmds[0][4:6] == [PY, "yade_scripts/batch.py"] and cmds[2][4:6] == [PY, "yade_scripts/batch.py"]
    assert cmds[-1][4:6] == [PY, "yade_scripts/batch.py"]     # the paper box's YADE side
