"""studies.skeleton: every study on it, the shared flags in one meaning, the outputs written and kept
by one rule (no solver)."""
import importlib
import pathlib
import types

import pandas as pd
import pytest
from conftest import ROOT

from studies import HELPERS, skeleton

STUDIES = sorted(f"studies.{p.stem}" for p in pathlib.Path(ROOT, "studies").glob("*.py")
                 if p.stem != "__init__" and f"studies.{p.stem}" not in HELPERS)


@pytest.mark.parametrize("name", STUDIES)
def test_every_study_fills_in_the_skeleton(name):
    m = importlib.import_module(name)
    text = pathlib.Path(m.__file__).read_text()
    assert isinstance(m.NAME, str) and callable(m.run) and set(m.FLAGS) <= set(skeleton.SHARED)
    assert "def main(" not in text and "ArgumentParser" not in text, f"{name}: its own command line"
    assert "skeleton.main(sys.modules[__name__])" in text
    ap = skeleton.parser(m)
    assert ap.format_help().startswith(f"usage: python -m {name}")
    for flag in m.FLAGS:
        assert f"--{flag}" in ap.format_help()


def fake(tmp_path, failed=0, **over):
    kept = []

    def run(a):
        o = skeleton.Outputs(str(tmp_path / "out"), tables={"t.csv": pd.DataFrame({"x": [1, 2]})}, json={"j.json": {"a": 1}},
                             figures={"f.png": lambda p: open(p, "w").write("png")}, reports={"r.md": f"jobs {a.jobs}\n"},
                             failed=failed, keep=kept.append, kept=str(tmp_path / "own"), **over)
        return o
    study = types.SimpleNamespace(__name__="studies.fake", __doc__="a fake study", NAME="fake",
                                  FLAGS=("jobs", "keep", "report-only"), run=run)
    return study, kept


def test_outputs_are_written_and_the_study_kept_where_asked(tmp_path):
    study, kept = fake(tmp_path)
    assert skeleton.main(study, ["--jobs", "3", "--keep"]) == 0
    out = tmp_path / "out"
    assert pd.read_csv(out / "t.csv").x.tolist() == [1, 2] and (out / "j.json").read_text().strip().startswith("{")
    assert (out / "f.png").read_text() == "png" and (out / "r.md").read_text() == "jobs 3\n"
    assert kept == [str(tmp_path / "own")]                       # bare --keep: the study's own folder
    assert skeleton.main(study, ["--keep", str(tmp_path / "there")]) == 0
    assert kept[-1] == str(tmp_path / "there")
    assert skeleton.main(study, []) == 0 and len(kept) == 2      # no --keep: nothing kept


def test_a_failed_run_writes_what_it_can_exits_1_and_keeps_nothing(tmp_path, capsys):
    study, kept = fake(tmp_path, failed=2)
    assert skeleton.main(study, ["--keep"]) == 1
    assert (tmp_path / "out" / "r.md").is_file() and kept == []
    assert "2 fake run(s) failed" in capsys.readouterr().err


@pytest.mark.parametrize("jobs", ["0", "-2"])
def test_jobs_below_one_are_refused_in_every_study(tmp_path, capsys, jobs):
    study, _ = fake(tmp_path)
    with pytest.raises(SystemExit) as e:
        skeleton.main(study, ["--jobs", jobs])
    assert e.value.code != 0 and f"--jobs {jobs} (allowed: integers >= 1)" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_an_unknown_profile_is_refused_naming_it():
    with pytest.raises(SystemExit) as e:
        skeleton.profile("nope")
    assert "nope" in str(e.value)
