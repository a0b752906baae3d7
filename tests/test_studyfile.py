"""Study files are checked as profiles are: every shipped one loads through its study's loader, and
a misspelt key, a missing one or a bad value exits naming the file, the key and the allowed range."""
import glob
import os

import pytest
from conftest import ROOT

from analysis.config import resolve
from studies import convergence, mesh, paperbox, studyfile, travel

STUDIES = os.path.join(ROOT, "configs", "studies")


def test_every_shipped_study_file_loads():
    loaders = {"convergence": convergence.load_study, "paperbox": paperbox.load_study, "travel": travel.load_study,
               "mesh": lambda f: mesh.load_study(f, resolve("quick"))}
    files = sorted(glob.glob(os.path.join(STUDIES, "*.yaml")))
    seen = set()
    for f in files:
        kind = os.path.basename(f).split("-")[0].split(".")[0]
        assert kind in loaders, f"{f}: no study reads it"
        loaders[kind](f)
        seen.add(kind)
    assert seen == set(loaders)


@pytest.mark.parametrize("text, words", [
    ("velocities: [1.0]\nrealisations: {shifts_x_dp: [0.0], shifts_y_dp: [0.0]}\nvariant: []\n", "unknown key 'variant'"),
    ("velocities: [1.0]\nrealisations: {shifts_x_dp: [0.0], shifts_y_dp: [0.0]}\n", "missing or empty key 'variants'"),
    ("velocities: [1.0, 200]\nrealisations: {shifts_x_dp: [0.0], shifts_y_dp: [0.0]}\nvariants: [{name: base}]\n",
     "velocities[1] = 200 is out of range: allowed > 0 and <= 100.0"),
    ("velocities: [1.0]\nrealisations: {shifts_x_dp: [], shifts_y_dp: [0.0]}\nvariants: []\n",
     "missing or empty key 'realisations.shifts_x_dp'"),
    ("- 1.0\n", "expected a mapping of keys at top level"),
])
def test_bad_study_files_are_refused_by_key(tmp_path, text, words):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    with pytest.raises(SystemExit) as e:
        studyfile.load(str(p), convergence.SCHEMA, required=("velocities", "realisations.shifts_x_dp", "variants"),
                       free=("variants",))
    assert str(p) in str(e.value) and words in str(e.value), str(e.value)


def test_a_missing_study_file_is_named(tmp_path):
    with pytest.raises(SystemExit) as e:
        studyfile.load(str(tmp_path / "none.yaml"), {})
    assert "none.yaml" in str(e.value) and "does not exist" in str(e.value)
