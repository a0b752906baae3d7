"""In the bed: the meshed sphere with the single-surface contact against the same intruder
as one YADE sphere body, over realisations (studies/inbed.py, `make inbed PROFILE=ci`)."""
import json
import os
import subprocess
import sys

import pytest

from conftest import CI, ROOT, make

pytestmark = pytest.mark.yade


@pytest.fixture(scope="module")
def comparison(ci_inputs):
    """ci: 1 m/s, 8 realisations (bed shifts x 0, 3.5, 7, 10.5 d_p times y 0, 5.5 d_p), variants
    single, sphere body and twin (sphere body started 4 um further). The raw-facet control (what
    the check can see: on this bed, not the 2-5x over-count) and 0.1 m/s cost too much for CI:
    they are the study of docs/intruder-contact.md (`python -m studies.inbed --velocities 1 0.1 ...`)."""
    make("inbed")
    comp = json.load(open(os.path.join(CI, "inbed", "comparison.json")))
    return {(c["variant"], c["velocity"]): c for c in comp}


def test_single_contact_matches_the_sphere_body_over_realisations(comparison):
    """The issue's test: mean F_d over realisations within 3 % or 2 combined SE (over realisations)
    of the sphere body's; the same rule on the paired loading ramps (dragcore.steady's one
    definition, x <= 0.1 D, before the first slip: the sharp one; on a clean clone's bed:
    single +0.3 +- 0.3 %, twin +0.5 +- 0.1 %. Measured with the earlier x <= 0.2 D ramp:
    single +0.4 +- 0.5 %, twin +1.0 +- 0.6 %, raw facets +5.3 +- 0.8 %, flagged;
    the window cannot see the facets, +1.8 % with 2 SE = 23 %);
    in every realisation the same spheres removed and none missed by the neighbour search."""
    c = comparison[("single", 1.0)]
    assert c["realisations"] == 8
    assert c["same_removed"] and c["missed"] == 0
    assert c["ramp_within"], (c["ramp_mean"], c["ramp_se"], c["ramp_rel"])
    assert c["within"], (c["rel_diff"], c["tolerance"], c["paired_rel"])


def test_every_realisation_is_the_same_bed_and_start_for_every_variant(comparison):
    """The study's grid, known before it ran: 3 variants x the 8 bed shifts at 1 m/s, one run each;
    in each realisation every variant lost the same number of spheres to the intruder (the same
    bed, start and sphere of diameter D: the single contact's mesh and the sphere body remove what
    overlaps it) and kept the same number, and the twin (started 4 um further) within one sphere."""
    import pandas as pd
    df = pd.read_csv(os.path.join(CI, "inbed", "inbed.csv"))
    assert sorted(df.variant.unique()) == ["single", "sphere", "twin"] and set(df.velocity) == {1.0}
    assert len(df) == 24 and len(df.drop_duplicates(["variant", "shift_x_dp", "shift_y_dp"])) == 24
    for _, g in df.groupby(["shift_x_dp", "shift_y_dp"]):
        by = g.set_index("variant")
        assert by.removed["single"] == by.removed["sphere"], g
        assert by.particles["single"] == by.particles["sphere"], g
        assert abs(by.removed["twin"] - by.removed["sphere"]) <= 1, g


@pytest.mark.parametrize("args, words", [
    (["--velocities", "-1"], ["--velocities", "-1", "0 < v <= 100"]),
    (["--mesh-dp", "0"], ["--mesh-dp", "0.0", "mesh edge"]),
    (["--profile", "nope"], ["nope"]),
])
def test_bad_inputs_fail_clearly(args, words, tmp_path):
    argv = ([] if "--profile" in args else ["--profile", "ci"]) + args
    p = subprocess.run([sys.executable, "-m", "studies.inbed", *argv, "--report-only"], cwd=ROOT,
                       capture_output=True, text=True)
    assert p.returncode != 0
    for w in words:
        assert w in p.stderr, p.stderr
